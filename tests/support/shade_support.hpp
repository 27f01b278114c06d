// Test support: pieces the shading suites share.
#pragma once

#include <algorithm>
#include <cmath>

#include "bumpkit/bumpkit.hpp"

namespace bumpkit::test {

/// Normals of a synthetic height map (synth_height's `pattern`, size x size).
inline Image synth_normals(HeightPattern pattern, int size, double strength) {
    SynthOptions s;
    s.pattern = pattern;
    s.width = s.height = size;
    HeightToNormalOptions o;
    o.strength = strength;
    Image n;
    if (!height_to_normal(synth_height(s).view(), o, n)) return Image();
    return n;
}

/// Largest difference of two images' samples in levels of linear x255
/// (infinity when their sizes differ).
inline double max_linear_levels(const Image& a, const Image& b) {
    if (a.sample_count() != b.sample_count()) return HUGE_VAL;
    double worst = 0;
    for (std::size_t i = 0; i < a.sample_count(); ++i)
        worst = std::max(worst, 255.0 * std::abs(static_cast<double>(a.data()[i]) -
                                                 static_cast<double>(b.data()[i])));
    return worst;
}

}  // namespace bumpkit::test
