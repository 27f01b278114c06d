// polar-table against tbn, in memory: render() of a PreparedShade (the table
// build is part of every polar-table render; the map's preparation is not,
// as for tbn). Float RGB output, or 8-bit sRGB display samples (tbn: render
// then ColorConfig::convert_to_buffer; polar-table: render_display, straight
// from the table). Compare with BM_TableMemcpy of the method's own bytes:
// 2 B of codes in + 12 B out (float), + 3 B out (8-bit).
#include <benchmark/benchmark.h>

#include <cstring>
#include <map>
#include <tuple>

#include "bench_maps.hpp"
#include "bumpkit/bumpkit.hpp"

namespace {

using namespace bumpkit;

// The noise normals bench_shade.cpp shades (strength 0.2), made once per size.
const Image& noise_normals(int size) {
    static std::map<int, Image> cache;
    auto it = cache.find(size);
    if (it != cache.end()) return it->second;
    HeightToNormalOptions o;
    o.strength = 0.2;
    Image n;
    if (!height_to_normal(bench::noise_heights(size).view(), o, n)) n = Image();
    return cache.emplace(size, std::move(n)).first->second;
}

const PolarMap& polar8(int size) {
    static std::map<int, PolarMap> cache;
    auto it = cache.find(size);
    if (it != cache.end()) return it->second;
    PolarOptions o;
    o.bits = PolarBits::b8;
    PolarMap p;
    if (!normals_to_polar(noise_normals(size).view(), o, p, nullptr)) p = PolarMap();
    return cache.emplace(size, std::move(p)).first->second;
}

ShadeScene scene_of(int lights, int shininess_tenths) {
    ShadeScene s;
    s.shininess = shininess_tenths / 10.0;
    if (lights == 4)
        s.lights = {Light{{-0.4, 0.5, 1.0}, {1, 0.9, 0.8}, 1.0},
                    Light{{0.6, -0.2, 0.7}, {0.2, 0.3, 0.5}, 0.7},
                    Light{{0.1, 0.9, 0.3}, {0.9, 0.2, 0.1}, 0.5},
                    Light{{-0.7, -0.6, 0.4}, {0.3, 0.9, 0.4}, 0.6}};
    return s;
}

// memcpy of `bytes` per pixel, in image memory: the memory-speed yardstick.
void BM_TableMemcpy(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const std::size_t bytes = static_cast<std::size_t>(size) * static_cast<std::size_t>(size) *
                              static_cast<std::size_t>(state.range(1));
    std::vector<char, ImageAllocator<char>> a(bytes, 1), b(bytes, 2);
    for (auto _ : state) {
        std::memcpy(b.data(), a.data(), bytes);
        benchmark::DoNotOptimize(b.data());
    }
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(size) * size * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(std::to_string(state.range(1)) + " B/px");
}

// Args: map size, method (1 tbn, 5 polar-table), output (0 float, 1 8-bit
// sRGB), lights (1 or 4), shininess x10, output size (0: the map's; 1: one
// pixel, which times the table build alone).
void BM_TableShade(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const auto method = static_cast<ShadeMethod>(state.range(1));
    const bool display = state.range(2) != 0;
    ShadeScene scene = scene_of(static_cast<int>(state.range(3)), static_cast<int>(state.range(4)));
    if (state.range(5) == 1) scene.width = scene.height = 1;
    ShadeInputs in;
    if (method == ShadeMethod::polar_table)
        in.polar = &polar8(size);
    else
        in.normals = &noise_normals(size);
    ShadeOptions o;
    o.method = method;
    auto prepared = prepare_shade(in, scene, o);
    auto color = ColorConfig::builtin();
    if (!prepared || !color) {
        state.SkipWithError("prepare failed");
        return;
    }
    Image out;
    PixelBuffer bytes;
    for (auto _ : state) {
        if (display) {
            if (!prepared.value().render_display(color.value(), "sRGB texture", PixelType::u8,
                                                 bytes))
                state.SkipWithError("render failed");
            benchmark::DoNotOptimize(bytes.bytes());
        } else {
            if (!prepared.value().render(out)) state.SkipWithError("render failed");
            benchmark::DoNotOptimize(out.data());
        }
    }
    const auto& p = prepared.value().plan();
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(p.width) * p.height * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(std::string(to_string(p.method)) + (display ? " 8-bit" : " float") + " " +
                   std::to_string(p.lights) + "L n=" + std::to_string(scene.shininess) +
                   (state.range(5) == 1 ? " build only" : ""));
}

constexpr int kTbn = static_cast<int>(ShadeMethod::tbn);
constexpr int kTable = static_cast<int>(ShadeMethod::polar_table);

}  // namespace

BENCHMARK(BM_TableMemcpy)
    ->ArgsProduct({{512, 1024, 2048, 4096}, {14, 5}})
    ->UseRealTime()
    ->MinWarmUpTime(0.1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TableShade)
    ->ArgsProduct({{512, 1024, 2048, 4096}, {kTbn, kTable}, {0, 1}, {1, 4}, {640, 100000}, {0}})
    ->UseRealTime()
    ->MinWarmUpTime(0.1)
    ->Unit(benchmark::kMillisecond);
// The costlier power: a non-integer shininess (pow per pixel for tbn).
BENCHMARK(BM_TableShade)
    ->ArgsProduct({{1024, 4096}, {kTbn, kTable}, {0, 1}, {1}, {100005}, {0}})
    ->UseRealTime()
    ->MinWarmUpTime(0.1)
    ->Unit(benchmark::kMillisecond);
// Where the table stops paying: small maps, and the table build alone.
BENCHMARK(BM_TableShade)
    ->ArgsProduct({{64, 128, 256}, {kTbn, kTable}, {0, 1}, {1, 4}, {640}, {0}})
    ->UseRealTime()
    ->MinWarmUpTime(0.1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TableShade)
    ->ArgsProduct({{4096}, {kTable}, {0, 1}, {1, 4}, {640, 100000}, {1}})
    ->UseRealTime()
    ->MinWarmUpTime(0.1)
    ->Unit(benchmark::kMillisecond);
