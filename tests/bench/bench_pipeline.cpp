// The compute of each subcommand at 4096^2, in memory, at 1 and 2 threads:
// what a subcommand spends between reading its inputs and writing its
// outputs (issue 14: each within 1.3x of its own I/O). Inputs are the
// samples as read_image returns them for 16-bit PNGs (code / 65535) or
// float normals, made once. Results: docs/performance.md, section pipeline.
#include <benchmark/benchmark.h>

#include <vector>

#include "bench_maps.hpp"
#include "bumpkit/bumpkit.hpp"
#include "bumpkit/io.hpp"

namespace {

using namespace bumpkit;

constexpr int kSize = 4096;

// Float normals of a noise height field (strength s), made once per strength.
const Image& float_normals(double strength) {
    static std::vector<std::pair<double, Image>> cache;
    for (auto& [k, img] : cache)
        if (k == strength) return img;
    HeightToNormalOptions o;
    o.strength = strength;
    Image n;
    if (!height_to_normal(bench::noise_heights(kSize).view(), o, n)) n = Image(kSize, kSize, 3);
    cache.emplace_back(strength, std::move(n));
    return cache.back().second;
}

// A 16-bit normal map's samples as read (code / 65535).
const Image& stored(double strength) {
    static std::vector<std::pair<double, Image>> cache;
    for (auto& [k, img] : cache)
        if (k == strength) return img;
    cache.emplace_back(strength, stored_samples(encode_normals(float_normals(strength).view(),
                                                               PixelType::u16, YConvention::up)));
    return cache.back().second;
}

Execution exec_of(const benchmark::State& state) {
    Execution e;
    e.threads = static_cast<int>(state.range(0));
    return e;
}

void rate(benchmark::State& state) {
    state.counters["Mpix/s"] = benchmark::Counter(static_cast<double>(kSize) * kSize * 1e-6,
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

// Times step() (false = failed) per iteration and sets the rate.
template <class Step>
void loop(benchmark::State& state, const Step& step) {
    for (auto _ : state)
        if (!step()) state.SkipWithError("failed");
    rate(state);
}

// Every normal-map subcommand's first step: stored samples to signed normals.
void BM_PipeDecode(benchmark::State& state) {
    const Image& s = stored(1.0 / 32);
    Image out;
    for (auto _ : state) {
        if (!decode_normals(s.view(), PixelType::u16, {}, out, exec_of(state)))
            state.SkipWithError("failed");
        benchmark::DoNotOptimize(out.data());
    }
    rate(state);
}

// The last step of polar --inverse, mip, blend: normals to 16-bit codes.
void BM_PipeEncode(benchmark::State& state) {
    const Image& n = float_normals(1.0 / 32);
    for (auto _ : state) {
        PixelBuffer px = encode_normals(n.view(), PixelType::u16, YConvention::up, exec_of(state));
        benchmark::DoNotOptimize(px.row<std::uint16_t>(0));
    }
    rate(state);
}

// Quantizing float samples to 16-bit (every integer write).
void BM_PipeQuantize(benchmark::State& state) {
    const Image& n = stored(1.0 / 32);
    for (auto _ : state) {
        PixelBuffer px = quantize(n.view(), PixelType::u16, exec_of(state));
        benchmark::DoNotOptimize(px.row<std::uint16_t>(0));
    }
    rate(state);
}

// shade: per-image preparation (range(1): method) and one render.
void BM_PipeShadePrepare(benchmark::State& state) {
    const Image& n = float_normals(0.2);
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    o.exec = exec_of(state);
    o.method = static_cast<ShadeMethod>(state.range(1));
    for (auto _ : state) {
        auto p = prepare_shade(in, ShadeScene{}, o);
        if (!p) state.SkipWithError("failed");
        benchmark::DoNotOptimize(&p);
    }
    rate(state);
    state.SetLabel(std::string(to_string(o.method)));
}

void BM_PipeShadeRender(benchmark::State& state) {
    const Image& n = float_normals(0.2);
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    o.exec = exec_of(state);
    o.method = static_cast<ShadeMethod>(state.range(1));
    auto p = prepare_shade(in, ShadeScene{}, o);
    if (!p) {
        state.SkipWithError("failed");
        return;
    }
    Image out;
    for (auto _ : state) {
        if (!p.value().render(out)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(out.data());
    }
    rate(state);
    state.SetLabel(std::string(to_string(o.method)));
}

void BM_PipeConvert(benchmark::State& state) {
    const Image& n = float_normals(1.0 / 32);
    ConvertOptions o;
    o.type = PixelType::u16;
    o.exec = exec_of(state);
    ConvertReport r;
    for (auto _ : state) {
        auto px = convert_normals(n.view(), {}, o, &r);
        if (!px) state.SkipWithError("failed");
        benchmark::DoNotOptimize(px);
    }
    rate(state);
}

void BM_PipeCompare(benchmark::State& state) {
    const CompareInput a{stored(1.0 / 32).view(), PixelType::u16, {}};
    const CompareInput b{stored(1.0 / 24).view(), PixelType::u16, {}};
    for (auto _ : state) {
        auto r = compare_images(a, b, CompareAs::normals, exec_of(state));
        if (!r) state.SkipWithError("failed");
        benchmark::DoNotOptimize(r);
    }
    rate(state);
}

void BM_PipeValidate(benchmark::State& state) {
    const Image& s = stored(1.0 / 32);
    for (auto _ : state) {
        auto r = validate_normal_map(s.view(), PixelType::u16, exec_of(state));
        if (!r) state.SkipWithError("failed");
        benchmark::DoNotOptimize(r);
    }
    rate(state);
}

void BM_PipeBlend(benchmark::State& state) {
    BlendOptions o;
    o.exec = exec_of(state);
    Image out;
    loop(state, [&] {
        return bool(
            blend_normals(float_normals(1.0 / 32).view(), float_normals(1.0 / 8).view(), o, out));
    });
}

void BM_PipeMip(benchmark::State& state) {
    MipOptions o;
    o.exec = exec_of(state);
    MipChain chain;
    loop(state, [&] { return bool(mip_chain(float_normals(1.0 / 32).view(), o, chain)); });
}

void BM_PipePolar(benchmark::State& state) {
    PolarOptions o;
    o.exec = exec_of(state);
    PolarMap pm;
    loop(state,
         [&] { return bool(normals_to_polar(float_normals(1.0 / 32).view(), o, pm, nullptr)); });
}

void BM_PipePolarInverse(benchmark::State& state) {
    PolarMap pm;
    if (!normals_to_polar(float_normals(1.0 / 32).view(), {}, pm, nullptr)) {
        state.SkipWithError("failed");
        return;
    }
    Image out;
    loop(state, [&] { return bool(polar_to_normals(pm, exec_of(state), out)); });
}

void BM_PipeToHeight(benchmark::State& state) {
    Image out;
    loop(state, [&] { return bool(normals_to_height(float_normals(1.0 / 32).view(), {}, out)); });
}

constexpr int kTbn = static_cast<int>(ShadeMethod::tbn);
constexpr int kLut = static_cast<int>(ShadeMethod::polar_lut);

}  // namespace

#define BUMPKIT_PIPE(name) \
    BENCHMARK(name)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond)
BUMPKIT_PIPE(BM_PipeDecode);
BUMPKIT_PIPE(BM_PipeEncode);
BUMPKIT_PIPE(BM_PipeQuantize);
BENCHMARK(BM_PipeShadePrepare)
    ->ArgsProduct({{1, 2}, {kTbn, kLut}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PipeShadeRender)
    ->ArgsProduct({{1, 2}, {kTbn, kLut}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BUMPKIT_PIPE(BM_PipeConvert);
BUMPKIT_PIPE(BM_PipeCompare);
BUMPKIT_PIPE(BM_PipeValidate);
BUMPKIT_PIPE(BM_PipeBlend);
BUMPKIT_PIPE(BM_PipeMip);
BUMPKIT_PIPE(BM_PipePolar);
BUMPKIT_PIPE(BM_PipePolarInverse);
BENCHMARK(BM_PipeToHeight)->Arg(0)->UseRealTime()->Unit(benchmark::kMillisecond);
