// Test support: synthetic normal maps the unit suites share.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "bumpkit/image.hpp"

namespace bumpkit::test {

/// The unit normal a shader rebuilds from stored X and Y ((n + 1) / 2 codes
/// in [0, 1]): z = sqrt(max(0, 1 - x^2 - y^2)), then normalized.
inline void rebuilt_normal(double sx, double sy, double n[3]) {
    const double x = 2 * sx - 1, y = 2 * sy - 1;
    const double z = std::sqrt(std::max(0.0, 1 - x * x - y * y));
    const double l = std::sqrt(x * x + y * y + z * z);
    n[0] = x / l;
    n[1] = y / l;
    n[2] = z / l;
}

/// The angle between two unit vectors in degrees (atan2 of |a x b| and a.b:
/// exact near 0 too).
inline double angle_deg(const double a[3], const double b[3]) {
    const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2],
                 cz = a[0] * b[1] - a[1] * b[0];
    return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz),
                      a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) *
           180 / 3.14159265358979323846;
}

/// Unit normals (3 channels, float) spread uniformly over the cap within
/// `max_deg` of +Z, from a fixed seed.
inline Image random_normals(int w, int h, double max_deg, unsigned seed) {
    constexpr double kPi = 3.14159265358979323846;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double cmin = std::cos(max_deg * kPi / 180.0);
    Image img(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double z = cmin + (1.0 - cmin) * u(rng), phi = 2 * kPi * u(rng);
            const double r = std::sqrt(std::max(0.0, 1 - z * z));
            float* p = img.view().row(y) + 3 * x;
            p[0] = static_cast<float>(r * std::cos(phi));
            p[1] = static_cast<float>(r * std::sin(phi));
            p[2] = static_cast<float>(z);
        }
    return img;
}

}  // namespace bumpkit::test
