// Polar conversion throughput: float normals in, 16-bit angle codes out, in
// memory. Baselines in the same run: memcpy of the same bytes (12 in + 8 out
// per texel) and the plain loop over libm atan2 a technical artist would
// write. Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "bench_inputs.hpp"
#include "bumpkit/bumpkit.hpp"

namespace {

using namespace bumpkit;

using bench_inputs::set_rate;

const Image& normals(int size) {
    return bench_inputs::noise_normals(size);
}

// Args: size, threads, simd (1 auto / 0 off), bits (index into PolarBits).
void BM_Polar(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    PolarOptions o;
    o.exec.threads = static_cast<int>(state.range(1));
    o.exec.simd = state.range(2) ? SimdMode::automatic : SimdMode::off;
    o.bits = static_cast<PolarBits>(state.range(3));
    o.b_range = BRange::half;
    const Image& n = normals(size);
    PolarMap m;
    for (auto _ : state) {
        if (!normals_to_polar(n.view(), o, m, nullptr)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(m.angles.data());
    }
    set_rate(state, size);
    state.SetLabel(std::string(to_string(o.bits)) + "-bit " + simd_path_name(o.exec.simd));
}

// The scalar libm loop: a = atan2(y, hypot(x, z)), b = atan2(x, z), 16-bit codes.
void BM_PolarLibmScalar(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const Image& n = normals(size);
    std::vector<float> out(static_cast<std::size_t>(size) * static_cast<std::size_t>(size) * 2);
    const float* p = n.data();
    for (auto _ : state) {
        for (std::size_t i = 0; i < out.size() / 2; ++i) {
            const float a = std::atan2(p[3 * i + 1], std::hypot(p[3 * i], p[3 * i + 2]));
            const float b = std::atan2(p[3 * i], p[3 * i + 2]);
            out[2 * i] = std::floor(a * (65536.0f / 3.14159265f) + 32768.5f);
            out[2 * i + 1] = std::floor(b * (65536.0f / 3.14159265f) + 32768.5f);
        }
        benchmark::DoNotOptimize(out.data());
    }
    set_rate(state, size);
}

void BM_PolarMemcpy(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const std::size_t bytes = static_cast<std::size_t>(size) * static_cast<std::size_t>(size) * 20;
    std::vector<char, ImageAllocator<char>> a(bytes, 1), b(bytes, 2);
    for (auto _ : state) {
        std::memcpy(b.data(), a.data(), bytes);
        benchmark::DoNotOptimize(b.data());
    }
    set_rate(state, size);
}

// Table decode back to normals.
void BM_PolarInverse(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    PolarOptions o;
    o.b_range = BRange::half;
    PolarMap m;
    if (!normals_to_polar(normals(size).view(), o, m, nullptr)) state.SkipWithError("failed");
    Image back;
    Execution exec;
    exec.threads = static_cast<int>(state.range(1));
    for (auto _ : state) {
        if (!polar_to_normals(m, exec, back)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(back.data());
    }
    set_rate(state, size);
}

constexpr int k16 = static_cast<int>(PolarBits::b16);
constexpr int k8 = static_cast<int>(PolarBits::b8);
constexpr int kFloat = static_cast<int>(PolarBits::f32);

}  // namespace

BENCHMARK(BM_PolarMemcpy)
    ->Arg(4096)
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Polar)
    ->ArgsProduct({{4096}, {1, 2}, {1, 0}, {k16}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Polar)
    ->Args({4096, 2, 1, k8})
    ->Args({4096, 2, 1, kFloat})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PolarLibmScalar)->Arg(4096)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PolarInverse)
    ->Args({4096, 2})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
