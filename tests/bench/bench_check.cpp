// Throughput of the checking subcommands' library calls, in memory:
// compare_images (two 16-bit normal maps as read) and validate_normal_map.
// Single-threaded (neither is parallel yet); compare with BM_Memcpy of the
// from-height suite in the same run. Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <vector>

#include "bench_maps.hpp"
#include "bumpkit/bumpkit.hpp"

namespace {

using namespace bumpkit;

// A 16-bit normal map's samples as read_image returns them (code / 65535).
const Image& stored_normals(int size, double strength) {
    static std::vector<std::pair<std::pair<int, double>, Image>> cache;
    for (auto& [k, img] : cache)
        if (k.first == size && k.second == strength) return img;
    const Image& h = bench::noise_heights(size);
    HeightToNormalOptions o;
    o.strength = strength;
    PixelBuffer px;
    if (!height_to_normal_encoded(h.view(), o, PixelType::u16, px))
        return cache.emplace_back().second;
    Image img(size, size, 3);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < 3 * size; ++x)
            img.view().row(y)[x] = static_cast<float>(px.row<std::uint16_t>(y)[x]) / 65535.0f;
    cache.emplace_back(std::make_pair(size, strength), std::move(img));
    return cache.back().second;
}

void BM_Compare(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const CompareInput a{stored_normals(size, 1.0 / 32).view(), PixelType::u16, {}};
    const CompareInput b{stored_normals(size, 1.0 / 24).view(), PixelType::u16, {}};
    const auto as = state.range(1) ? CompareAs::normals : CompareAs::image;
    for (auto _ : state) {
        auto r = compare_images(a, b, as);
        if (!r) state.SkipWithError("failed");
        benchmark::DoNotOptimize(r);
    }
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(size) * size * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(as == CompareAs::normals ? "normals" : "image");
}

void BM_Validate(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const Image& n = stored_normals(size, 1.0 / 32);
    for (auto _ : state) {
        auto r = validate_normal_map(n.view(), PixelType::u16);
        if (!r) state.SkipWithError("failed");
        benchmark::DoNotOptimize(r);
    }
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(size) * size * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_Compare)->ArgsProduct({{2048}, {1, 0}})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Validate)->Arg(2048)->UseRealTime()->Unit(benchmark::kMillisecond);
