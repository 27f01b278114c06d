// Benchmark inputs the suites share: noise height maps, made once per size.
#pragma once

#include <utility>
#include <vector>

#include "bumpkit/bumpkit.hpp"

namespace bumpkit::bench {

/// A size x size noise height map (synth_height), cached.
inline const Image& noise_heights(int size) {
    static std::vector<std::pair<int, Image>> cache;
    for (auto& [s, img] : cache)
        if (s == size) return img;
    SynthOptions o;
    o.pattern = HeightPattern::noise;
    o.width = o.height = size;
    cache.emplace_back(size, synth_height(o));
    return cache.back().second;
}

}  // namespace bumpkit::bench
