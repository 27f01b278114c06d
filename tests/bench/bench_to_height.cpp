// to-height in memory: float normals in, float heights out (slopes, the
// FFT/DCT Poisson solve, the residual). Baseline in the same run: from-height
// (float normals out) on the same size, 1 thread, since the solve is
// single-threaded. Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <vector>

#include "bumpkit/bumpkit.hpp"

namespace {

using namespace bumpkit;

struct Inputs {
    int size;
    Image heights, normals;
};

const Inputs& inputs(int size) {
    static std::vector<Inputs> cache;
    for (const Inputs& in : cache)
        if (in.size == size) return in;
    SynthOptions o;
    o.pattern = HeightPattern::noise;
    o.width = o.height = size;
    Inputs in{size, synth_height(o), {}};
    if (!height_to_normal(in.heights.view(), {}, in.normals)) return cache.emplace_back(Inputs{});
    return cache.emplace_back(std::move(in));
}

void set_rate(benchmark::State& state, int size) {
    const double pixels = static_cast<double>(size) * size;
    state.counters["Mpix/s"] =
        benchmark::Counter(pixels * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

// Args: size, edge (0 = wrap: FFT, 1 = clamp: DCT).
void BM_ToHeight(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    NormalToHeightOptions o;
    o.edge = state.range(1) ? EdgeMode::clamp : EdgeMode::wrap;
    const Image& n = inputs(size).normals;
    Image out;
    NormalToHeightReport report;
    for (auto _ : state) {
        if (!normals_to_height(n.view(), o, out, &report)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(out.data());
    }
    set_rate(state, size);
    state.SetLabel(report.solver);
}

// from-height to float normals on the same size, 1 thread: the yardstick.
void BM_FromHeightBaseline(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    HeightToNormalOptions o;
    o.exec.threads = 1;
    const Image& h = inputs(size).heights;
    Image out;
    for (auto _ : state) {
        if (!height_to_normal(h.view(), o, out)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(out.data());
    }
    set_rate(state, size);
}

}  // namespace

BENCHMARK(BM_FromHeightBaseline)
    ->Arg(1024)
    ->Arg(2048)
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ToHeight)
    ->ArgsProduct({{1024, 2048}, {0, 1}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
