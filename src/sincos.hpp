// Private: sine and cosine of 8 floats at once, for the exact polar method.
//
// Cody-Waite reduction by pi/2 (pi/2 split in three floats, the first two
// short enough that k * P1 and k * P2 are exact for |k| < 2^13) and the
// minimax polynomials of Cephes' sinf/cosf on [-pi/4, pi/4], selected and
// signed by the quadrant. Every step is a plain IEEE float operation (no
// FMA, no table), so the AVX2 and baseline builds give the same bits.
//
// Accuracy against the float64 sin/cos (tests/unit/test_shade.cpp,
// Shade.VectorSinCosMatchesFloat64): absolute error at most 1.2e-7 for
// |x| <= 8192 (the bound the test holds; the shading kernels pass
// |x| <= 2 pi). Outside that range the reduction loses bits: the result
// stays within [-1, 1] for finite x up to 2^22 but is not accurate; NaN and
// infinity give NaN.
#pragma once

#include "vec8.hpp"

namespace bumpkit::detail::v8 {

BUMPKIT_INLINE void sincos(F x, F& s, F& c) {
    constexpr float kTwoOverPi = 0.636619772367581343076f;
    constexpr float kP1 = 1.5703125f;                // pi/2 = P1 + P2 + P3
    constexpr float kP2 = 4.837512969970703125e-4f;  // 11 significant bits
    constexpr float kP3 = 7.54978995489188216e-8f;   // the rest
    constexpr float kRound = 12582912.0f;            // 1.5 * 2^23: round to nearest
    const F k = (x * kTwoOverPi + kRound) - kRound;  // nearest integer (|x| < 2^22)
    const I q = to_int(k);
    F r = x - k * kP1;
    r = r - k * kP2;
    r = r - k * kP3;  // r in [-pi/4, pi/4] (plus rounding)
    const F z = r * r;
    const F ps = ((-1.9515295891e-4f * z + 8.3321608736e-3f) * z - 1.6666654611e-1f) * z * r + r;
    const F pc =
        ((2.443315711809948e-5f * z - 1.388731625493765e-3f) * z + 4.166664568298827e-2f) * z * z -
        0.5f * z + 1.0f;
    // Quadrant q mod 4: sin = (ps, pc, -ps, -pc), cos = (pc, -ps, -pc, ps).
    const I swap = (q & 1) != 0;
    const U qu = as_u(q);
    const U sign_s = (qu & 2u) << 30;         // bit 31 when q & 2
    const U sign_c = ((qu + 1u) & 2u) << 30;  // bit 31 when (q + 1) & 2
    s = as_f(as_i(select(swap, pc, ps)) ^ as_i(sign_s));
    c = as_f(as_i(select(swap, ps, pc)) ^ as_i(sign_c));
}

BUMPKIT_INLINE F cos(F x) {
    F s, c;
    sincos(x, s, c);
    return c;
}

}  // namespace bumpkit::detail::v8
