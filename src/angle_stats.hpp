// Private: angle statistics between two normal images, shared by
// angular_error (convert's and polar's storage error) and compare.
#pragma once

#include "bumpkit/execution.hpp"
#include "bumpkit/normal_codec.hpp"

namespace bumpkit::detail {

/// Angles between a and b (3+ channels each, any length) over the smaller of
/// their sizes: max, mean, rms and p99 over texels where both are finite
/// and non-zero. With `heat` (w x h floats, rows contiguous) it receives the
/// angle in degrees per texel, 0 where both are skipped and 180 where only
/// one is. Rows in parallel, AVX2 dispatch; per-row sums in double combined
/// in row order and an exact p99, so the result is the same for every
/// Execution setting. The float64 reference is angular_error_reference.
AngularError angle_stats(ConstImageView a, ConstImageView b, float* heat, const Execution& exec);

}  // namespace bumpkit::detail
