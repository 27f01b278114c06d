// Test support: comparing two fields up to an offset and a scale (the
// round-trip error of to-height, whose heights are known only up to both).
#pragma once

#include <vector>

namespace bumpkit::test {

struct Fit {
    double scale = 0;  ///< a of the least-squares got ~ a * want + b
    double error = 0;  ///< rms of got - (a * want + b), divided by want's range
};

/// Same-size fields, at least two distinct values in `want`.
Fit fit_offset_scale(const std::vector<double>& want, const std::vector<double>& got);

}  // namespace bumpkit::test
