// Private: short non-zero vectors before a normalization.
#pragma once

#include "simd.hpp"

namespace bumpkit::detail {

/// Scales (x, y, z) by 2^100 when its largest component is below 2^-60, so
/// that the squares of a short but non-zero vector (down to float's
/// smallest subnormal) neither underflow to zero nor lose precision: the
/// direction of a vector of length 1e-30 is kept, not replaced by +Z.
/// Exact (a power of two); branch-free; NaN and Inf pass unchanged.
template <class T>
BUMPKIT_INLINE void rescale_short(T& x, T& y, T& z) noexcept {
    const T ax = x < T(0) ? -x : x, ay = y < T(0) ? -y : y, az = z < T(0) ? -z : z;
    const T m = ax > ay ? (ax > az ? ax : az) : (ay > az ? ay : az);
    const T s = m < T(0x1p-60) ? T(0x1p100) : T(1);
    x *= s;
    y *= s;
    z *= s;
}

}  // namespace bumpkit::detail
