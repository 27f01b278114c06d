// bumpkit: the polar-coordinate tangent-space transform (docs/polar-transform.md).
//
// Based on: A.N. Romaniuk, O.V. Romaniuk, D.L. Blagodyr, "The method of
// accelerated bump simulation on virtual object surface images using polar
// coordinates", eq. 5. A unit vector is (cos a sin b, sin a, cos a cos b)
// with a = atan2(y, hypot(x, z)) (latitude) and b = atan2(x, z) (longitude).
// Rotating L by b_N about Y and by a_N about X brings it into the tangent
// frame of N = (a_N, b_N):
//
//     Lk  = cos(bL - bN) cos aL
//     L'x = cos aL sin(bL - bN)
//     L'y = sin aL cos aN - Lk sin aN
//     L'z = sin aL sin aN + Lk cos aN        (= L . N)
//
// 6 multiplications, 3 additions; the result is unit length when the sines
// and cosines are. The implied tangent frame is T = (cos bN, 0, -sin bN),
// B = (-sin aN sin bN, cos aN, -sin aN cos bN): the latitude/longitude
// frame with poles on +-Y.
#pragma once

#include <cmath>

namespace bumpkit {

/// Eq. 5 from the six sines and cosines (any float type: tables or exact).
template <class T>
inline void polar_transform(T sin_al, T cos_al, T sin_an, T cos_an, T sin_db, T cos_db,
                            T out[3]) noexcept {
    const T lk = cos_db * cos_al;
    out[0] = cos_al * sin_db;
    out[1] = sin_al * cos_an - lk * sin_an;
    out[2] = sin_al * sin_an + lk * cos_an;
}

/// Polar angles (a, b) of a vector (need not be unit length); the zero vector
/// gives (0, 0), i.e. +Z.
inline void polar_angles(double x, double y, double z, double& a, double& b) noexcept {
    a = std::atan2(y, std::hypot(x, z));
    b = std::atan2(x, z);
}

}  // namespace bumpkit
