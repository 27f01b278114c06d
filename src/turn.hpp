// Private: radians to Turns, inline so kernels compile it with their target.
#pragma once

#include <cmath>
#include <cstdint>

#include "bumpkit/lut.hpp"
#include "simd.hpp"

namespace bumpkit::detail {

/// turn_from_radians (lut.hpp), written so a loop of it vectorizes: the
/// rounded scale lies in [0, 2^32], reduced mod 2^32 without a 64-bit
/// conversion. Identical results.
BUMPKIT_INLINE Turn turn_from_radians_inline(double radians) noexcept {
    constexpr double kTwoPi = 6.283185307179586476925286766559;
    double t = radians / kTwoPi;
    t -= std::floor(t);                                      // [0, 1)
    const double scaled = std::nearbyint(t * 4294967296.0);  // [0, 2^32]
    const double m = scaled >= 4294967296.0 ? 0.0 : scaled;
    return static_cast<Turn>(
        static_cast<std::uint32_t>(static_cast<std::int32_t>(m - 2147483648.0)) ^ 0x80000000u);
}

}  // namespace bumpkit::detail
