#include "fit.hpp"

#include <algorithm>
#include <cmath>

namespace bumpkit::test {

Fit fit_offset_scale(const std::vector<double>& want, const std::vector<double>& got) {
    const std::size_t n = std::min(want.size(), got.size());
    if (n == 0) return {0, 1};
    double mw = 0, mg = 0;
    for (std::size_t i = 0; i < n; ++i) {
        mw += want[i];
        mg += got[i];
    }
    mw /= static_cast<double>(n);
    mg /= static_cast<double>(n);
    double sww = 0, swg = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sww += (want[i] - mw) * (want[i] - mw);
        swg += (want[i] - mw) * (got[i] - mg);
    }
    Fit f;
    f.scale = sww > 0 ? swg / sww : 0.0;
    double e2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double d = (got[i] - mg) - f.scale * (want[i] - mw);
        e2 += d * d;
    }
    const auto [lo, hi] =
        std::minmax_element(want.begin(), want.begin() + static_cast<std::ptrdiff_t>(n));
    f.error = *hi > *lo ? std::sqrt(e2 / static_cast<double>(n)) / (*hi - *lo) : 1.0;
    return f;
}

}  // namespace bumpkit::test
