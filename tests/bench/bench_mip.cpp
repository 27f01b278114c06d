// MIP chain throughput: 2048^2 float normals in, the full chain out (unit
// normals and lengths per level), box and Kaiser. Baseline in the same run:
// memcpy of the input's bytes (12 per texel). Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cstring>
#include <vector>

#include "bench_inputs.hpp"
#include "bumpkit/bumpkit.hpp"

namespace {

using namespace bumpkit;

// Args: size, threads, filter (index into MipFilter).
void BM_Mip(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    MipOptions o;
    o.exec.threads = static_cast<int>(state.range(1));
    o.filter = static_cast<MipFilter>(state.range(2));
    const Image& n = bench_inputs::noise_normals(size);
    MipChain chain;
    for (auto _ : state) {
        if (!mip_chain(n.view(), o, chain)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(chain.levels.back().normals.data());
    }
    bench_inputs::set_rate(state, size);
    state.SetLabel(std::string(to_string(o.filter)));
}

void BM_MipMemcpy(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const std::size_t bytes = static_cast<std::size_t>(size) * static_cast<std::size_t>(size) * 12;
    std::vector<char, ImageAllocator<char>> a(bytes, 1), b(bytes, 2);
    for (auto _ : state) {
        std::memcpy(b.data(), a.data(), bytes);
        benchmark::DoNotOptimize(b.data());
    }
    bench_inputs::set_rate(state, size);
}

constexpr int kBox = static_cast<int>(MipFilter::box);
constexpr int kKaiser = static_cast<int>(MipFilter::kaiser);

}  // namespace

BENCHMARK(BM_MipMemcpy)
    ->Arg(2048)
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Mip)
    ->ArgsProduct({{2048}, {1, 2}, {kBox, kKaiser}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
