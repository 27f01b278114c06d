// Inputs and counters the Google Benchmark suites share.
#pragma once

#include <benchmark/benchmark.h>

#include "bumpkit/bumpkit.hpp"

namespace bumpkit::bench_inputs {

/// Unit normals of a size x size noise height map (strength 0.2), made once
/// per size and kept.
inline const Image& noise_normals(int size) {
    static Image cached;
    if (cached.width() != size) {
        SynthOptions s;
        s.pattern = HeightPattern::noise;
        s.width = s.height = size;
        HeightToNormalOptions o;
        o.strength = 0.2;
        if (!height_to_normal(synth_height(s).view(), o, cached)) cached = Image();
    }
    return cached;
}

/// The "Mpix/s" counter of a size x size image per iteration.
inline void set_rate(benchmark::State& state, int size) {
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(size) * size * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace bumpkit::bench_inputs
