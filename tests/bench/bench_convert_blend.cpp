// Throughput of convert (encode + storage-error check, per texel in double
// precision, one thread) and blend (float32 kernel, AVX2 dispatch, rows in
// parallel) on 2048^2 float normals in memory. Compare with BM_Memcpy of the
// from-height suite in the same run. Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <vector>

#include "bench_maps.hpp"
#include "bumpkit/bumpkit.hpp"

namespace {

using namespace bumpkit;

// Float normals of a noise height field (strength s), made once per size.
const Image& normals(int size, double strength) {
    static std::vector<std::pair<std::pair<int, double>, Image>> cache;
    for (auto& [k, img] : cache)
        if (k.first == size && k.second == strength) return img;
    HeightToNormalOptions o;
    o.strength = strength;
    Image n;
    if (!height_to_normal(bench::noise_heights(size).view(), o, n)) n = Image(size, size, 3);
    cache.emplace_back(std::make_pair(size, strength), std::move(n));
    return cache.back().second;
}

void rate(benchmark::State& state, int size) {
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(size) * size * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Convert(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const auto encoding = static_cast<NormalEncoding>(state.range(1));
    const Image& n = normals(size, 1.0 / 32);
    ConvertOptions o;
    o.to.encoding = encoding;
    o.type = PixelType::u16;
    for (auto _ : state) {
        auto r = convert_normals(n.view(), {}, o, nullptr);
        if (!r) state.SkipWithError("failed");
        benchmark::DoNotOptimize(r);
    }
    rate(state, size);
    state.SetLabel(std::string(to_string(encoding)) + " 16-bit");
}

void BM_Blend(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    BlendOptions o;
    o.mode = static_cast<BlendMode>(state.range(1));
    o.exec.threads = static_cast<int>(state.range(2));
    o.exec.simd = state.range(3) ? SimdMode::automatic : SimdMode::off;
    const Image& base = normals(size, 1.0 / 32);
    const Image& detail = normals(size, 1.0 / 8);
    Image out;
    for (auto _ : state) {
        if (!blend_normals(base.view(), detail.view(), o, out)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(out.data());
    }
    rate(state, size);
    state.SetLabel(std::string(to_string(o.mode)) + " threads " + std::to_string(o.exec.threads) +
                   (state.range(3) ? " auto" : " baseline"));
}

void BM_BlendReference(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const Image& base = normals(size, 1.0 / 32);
    const Image& detail = normals(size, 1.0 / 8);
    Image out;
    for (auto _ : state) {
        if (!blend_normals_reference(base.view(), detail.view(), {}, out))
            state.SkipWithError("failed");
        benchmark::DoNotOptimize(out.data());
    }
    rate(state, size);
    state.SetLabel("rnm float64 reference");
}

}  // namespace

BENCHMARK(BM_Convert)
    ->ArgsProduct({{2048}, {0, 1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Blend)
    ->ArgsProduct({{2048}, {0, 1, 2, 3}, {1}, {1}})
    ->Args({2048, 0, 1, 0})
    ->Args({2048, 0, 2, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BlendReference)->Arg(2048)->UseRealTime()->Unit(benchmark::kMillisecond);
