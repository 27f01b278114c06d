// Test support: synthetic normal maps the unit suites share.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "bumpkit/image.hpp"

namespace bumpkit::test {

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
