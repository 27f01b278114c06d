// Shading throughput per method and scene: render() of a PreparedShade (the
// per-image preparation is timed separately by BM_ShadePrepare). Output is
// linear float RGB in memory; no file I/O, no colour conversion.
// Results: docs/performance.md, section shade.
#include <benchmark/benchmark.h>

#include <cstring>
#include <map>
#include <thread>
#include <vector>

#include "bumpkit/bumpkit.hpp"

namespace {

using namespace bumpkit;

const Image& bench_normals(int size) {
    static std::map<int, Image> cache;
    auto it = cache.find(size);
    if (it != cache.end()) return it->second;
    SynthOptions s;
    s.pattern = HeightPattern::noise;
    s.width = s.height = size;
    HeightToNormalOptions o;
    o.strength = 0.2;
    Image n;
    if (!height_to_normal(synth_height(s).view(), o, n)) n = Image();
    return cache.emplace(size, std::move(n)).first->second;
}

// Scene ids: 0 plane + directional, 1 plane + point, 2 sphere + directional,
// 3 sphere + point, 4 plane + directional, diffuse only (ks = 0).
ShadeScene bench_scene(int id, int out_size) {
    ShadeScene s;
    s.geometry = id == 2 || id == 3 ? Geometry::sphere : Geometry::plane;
    s.light_type = id == 1 || id == 3 ? LightType::point : LightType::directional;
    if (s.light_type == LightType::point) s.lights[0].vector = {-1.2, 1.5, 2.0};
    if (s.geometry != Geometry::plane) s.width = s.height = out_size;
    if (id == 4) s.ks = 0;
    return s;
}

const char* scene_name(int id) {
    static const char* names[] = {"plane-dir", "plane-point", "sphere-dir", "sphere-point",
                                  "plane-dir-diffuse"};
    return names[id];
}

// Args: map size, scene id, method, threads, lut size, interp (0 nearest, 1 linear), simd (1 auto).
void BM_Shade(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const int scene = static_cast<int>(state.range(1));
    const Image& n = bench_normals(size);
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    o.method = static_cast<ShadeMethod>(state.range(2));
    o.exec.threads = static_cast<int>(state.range(3));
    o.lut_size = static_cast<int>(state.range(4));
    o.lut_interp = state.range(5) ? LutInterp::linear : LutInterp::nearest;
    o.exec.simd = state.range(6) ? SimdMode::automatic : SimdMode::off;
    auto prepared = prepare_shade(in, bench_scene(scene, size), o);
    if (!prepared) {
        state.SkipWithError(prepared.status().message().c_str());
        return;
    }
    // One render before timing: the output's pages are faulted in (and
    // zeroed by the kernel) once, as in any loop that reuses `out`; with a
    // single timed iteration that first touch would otherwise dominate.
    Image out;
    if (!prepared.value().render(out)) state.SkipWithError("render failed");
    for (auto _ : state) {
        if (!prepared.value().render(out)) state.SkipWithError("render failed");
        benchmark::DoNotOptimize(out.data());
    }
    const auto& p = prepared.value().plan();
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(p.width) * p.height * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
    std::string label = std::string(scene_name(scene)) + " " + std::string(to_string(p.method));
    if (o.method == ShadeMethod::polar_lut)
        label += " K=" + std::to_string(o.lut_size) + " " + std::string(to_string(o.lut_interp));
    state.SetLabel(label + " " + simd_path_name(o.exec.simd));
}

// Per-image preparation (map conversion, geometry buffer, table).
void BM_ShadePrepare(benchmark::State& state) {
    const Image& n = bench_normals(static_cast<int>(state.range(0)));
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    o.method = static_cast<ShadeMethod>(state.range(2));
    const ShadeScene s =
        bench_scene(static_cast<int>(state.range(1)), static_cast<int>(state.range(0)));
    for (auto _ : state) {
        auto p = prepare_shade(in, s, o);
        benchmark::DoNotOptimize(&p);
    }
    state.SetLabel(std::string(scene_name(static_cast<int>(state.range(1)))) + " " +
                   std::string(to_string(o.method)));
}

// The memory yardstick for the renders: memcpy of `bytes` per pixel (12: a
// float RGB image, what tbn reads as normals and writes as output) over
// size^2 pixels, split over `threads` threads, in image memory. GB/s counts
// read + write; a method moving B bytes per pixel (in + out) is capped near
// GB/s / B.
void BM_ShadeMemcpy(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const std::size_t bytes = static_cast<std::size_t>(size) * static_cast<std::size_t>(size) *
                              static_cast<std::size_t>(state.range(1));
    const int threads = static_cast<int>(state.range(2));
    std::vector<char, ImageAllocator<char>> a(bytes, 1), b(bytes, 2);
    for (auto _ : state) {
        std::vector<std::thread> pool;
        const std::size_t part = bytes / static_cast<std::size_t>(threads);
        for (int t = 1; t < threads; ++t)
            pool.emplace_back([&, t] {
                const std::size_t o = part * static_cast<std::size_t>(t);
                std::memcpy(b.data() + o, a.data() + o, t == threads - 1 ? bytes - o : part);
            });
        std::memcpy(b.data(), a.data(), threads == 1 ? bytes : part);
        for (auto& th : pool)
            th.join();
        benchmark::DoNotOptimize(b.data());
    }
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(size) * size * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
    state.counters["GB/s"] = benchmark::Counter(2.0 * static_cast<double>(bytes) * 1e-9,
                                                benchmark::Counter::kIsIterationInvariantRate);
}

constexpr int kRef = static_cast<int>(ShadeMethod::reference);
constexpr int kTbn = static_cast<int>(ShadeMethod::tbn);
constexpr int kPolar = static_cast<int>(ShadeMethod::polar);
constexpr int kLut = static_cast<int>(ShadeMethod::polar_lut);

}  // namespace

// The headline: 4096^2 map, plane, directional light, 2 threads, every method.
BENCHMARK(BM_Shade)
    ->ArgsProduct({{4096}, {0}, {kTbn, kPolar, kLut}, {2}, {4096}, {1}, {1}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Shade)
    ->Args({4096, 0, kRef, 2, 4096, 1, 1})
    ->UseRealTime()
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
// Table sizes and lookups, plane + directional.
BENCHMARK(BM_Shade)
    ->ArgsProduct({{4096}, {0}, {kLut}, {2}, {256, 65536}, {0, 1}, {1}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
// SIMD off, 1 thread.
BENCHMARK(BM_Shade)
    ->ArgsProduct({{4096}, {0}, {kTbn, kLut}, {1}, {4096}, {1}, {0, 1}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
// Other scenes at 2048: point light, sphere, diffuse only.
BENCHMARK(BM_Shade)
    ->ArgsProduct({{2048}, {1, 2, 3, 4}, {kTbn, kPolar, kLut}, {2}, {4096}, {1}, {1}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
// 1 thread against 2, every fast method (the 2-thread rows are above).
BENCHMARK(BM_Shade)
    ->ArgsProduct({{4096}, {0}, {kPolar}, {1}, {4096}, {1}, {1}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Shade)
    ->ArgsProduct({{2048}, {1, 2, 3}, {kTbn}, {1}, {4096}, {1}, {1}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
// The memory yardstick: 12 bytes per pixel (tbn's normals or output), 1 and
// 2 threads, at the sizes of the rows above.
BENCHMARK(BM_ShadeMemcpy)
    ->ArgsProduct({{4096, 2048}, {12}, {1, 2}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
// Preparation, every scene and fast method (compare with one render above).
BENCHMARK(BM_ShadePrepare)
    ->ArgsProduct({{2048}, {0, 1, 2, 3, 4}, {kTbn, kPolar, kLut}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShadePrepare)
    ->ArgsProduct({{4096}, {0}, {kTbn, kPolar, kLut}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
