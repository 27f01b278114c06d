// bumpkit's own PNG codec (src/png_codec.hpp) against OpenImageIO's PNG in
// the same process. Input: the PNG named by BUMPKIT_BENCH_PNG (docs: a
// 4096^2 16-bit `bumpkit from-height` output of `bumpkit synth --size 4096
// --depth 16`), else a synthetic 2048^2 16-bit RGB normal map of the same
// kind (bumps). Encode: every level, 1 and 2 threads, and OIIO's level 6
// (libpng + zlib 6), into memory. Decode: whole-image and row paths, OIIO's
// read_image, and a memcpy of the float output's bytes. Results:
// docs/performance.md.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "png_codec.hpp"

namespace {

using namespace bumpkit;
using namespace bumpkit::detail;

struct Input {
    std::vector<unsigned char> png;  // the file's bytes
    PixelBuffer samples;             // its 16-bit samples
};

const Input& input() {
    static const Input in = [] {
        Input r;
        if (const char* path = std::getenv("BUMPKIT_BENCH_PNG"); path != nullptr && *path) {
            std::FILE* f = std::fopen(path, "rb");
            if (f == nullptr) return r;
            unsigned char buf[1 << 16];
            for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;)
                r.png.insert(r.png.end(), buf, buf + n);
            std::fclose(f);
        } else {
            SynthOptions s;
            s.width = s.height = 2048;
            Image normals;
            if (!height_to_normal(synth_height(s).view(), HeightToNormalOptions{}, normals))
                return r;
            const PixelBuffer px = encode_normals(normals.view(), PixelType::u16, YConvention::up);
            if (!png_encode(px, PngWriteOptions{}, r.png)) return r;
        }
        PngDecoder d;
        if (!d.open(r.png.data(), r.png.size()) || !d.supported_fast()) return r;
        const PngHeader& h = d.header();
        r.samples = PixelBuffer(h.bit_depth == 16 ? PixelType::u16 : PixelType::u8, h.width,
                                h.height, h.channels);
        if (!d.read_rows_raw(h.height, r.samples.bytes())) r.samples = PixelBuffer();
        return r;
    }();
    return in;
}

std::size_t float_count(const PixelBuffer& px) {
    return static_cast<std::size_t>(px.width()) * static_cast<std::size_t>(px.height()) *
           static_cast<std::size_t>(px.channels());
}

void set_rate(benchmark::State& state, const PixelBuffer& px) {
    state.counters["Mpix/s"] =
        benchmark::Counter(static_cast<double>(px.width()) * px.height() * 1e-6,
                           benchmark::Counter::kIsIterationInvariantRate);
}

// Args: level, threads.
void BM_PngEncode(benchmark::State& state) {
    const Input& in = input();
    if (in.samples.width() == 0) return state.SkipWithError("no input");
    PngWriteOptions o;
    o.level = static_cast<int>(state.range(0));
    o.exec.threads = static_cast<int>(state.range(1));
    std::vector<unsigned char> out;
    for (auto _ : state) {
        out.clear();
        out.reserve(in.png.size() * 2);
        if (!png_encode(in.samples, o, out)) state.SkipWithError("encode failed");
        benchmark::DoNotOptimize(out.data());
    }
    state.counters["bytes"] = static_cast<double>(out.size());
    set_rate(state, in.samples);
}

void BM_PngEncodeOiio(benchmark::State& state) {
    const Input& in = input();
    if (in.samples.width() == 0) return state.SkipWithError("no input");
    std::vector<unsigned char> out;
    for (auto _ : state) {
        out.clear();
        OIIO::Filesystem::IOVecOutput proxy(out);
        auto o = OIIO::ImageOutput::create("png");
        OIIO::ImageSpec spec(in.samples.width(), in.samples.height(), in.samples.channels(),
                             OIIO::TypeDesc::UINT16);
        spec.attribute("png:compressionLevel", 6);
        if (!o || !o->set_ioproxy(&proxy) || !o->open("mem.png", spec) ||
            !o->write_image(OIIO::TypeDesc::UINT16, in.samples.bytes()) || !o->close())
            state.SkipWithError("OIIO write failed");
        benchmark::DoNotOptimize(out.data());
    }
    state.counters["bytes"] = static_cast<double>(out.size());
    set_rate(state, in.samples);
}

// Args: threads.
void BM_PngDecode(benchmark::State& state) {
    const Input& in = input();
    if (in.samples.width() == 0) return state.SkipWithError("no input");
    std::vector<float> dst(float_count(in.samples));
    for (auto _ : state) {
        PngDecoder d;
        if (!d.open(in.png.data(), in.png.size()) ||
            !d.read_all(dst.data(), Execution{static_cast<int>(state.range(0))}))
            state.SkipWithError("decode failed");
        benchmark::DoNotOptimize(dst.data());
    }
    set_rate(state, in.samples);
}

void BM_PngDecodeRows(benchmark::State& state) {
    const Input& in = input();
    if (in.samples.width() == 0) return state.SkipWithError("no input");
    std::vector<float> dst(float_count(in.samples));
    for (auto _ : state) {
        PngDecoder d;
        if (!d.open(in.png.data(), in.png.size()) || !d.read_rows(in.samples.height(), dst.data()))
            state.SkipWithError("decode failed");
        benchmark::DoNotOptimize(dst.data());
    }
    set_rate(state, in.samples);
}

void BM_PngDecodeOiio(benchmark::State& state) {
    const Input& in = input();
    if (in.samples.width() == 0) return state.SkipWithError("no input");
    std::vector<float> dst(float_count(in.samples));
    for (auto _ : state) {
        OIIO::Filesystem::IOMemReader proxy(const_cast<unsigned char*>(in.png.data()),
                                            in.png.size());
        OIIO::ImageSpec config;
        auto i = OIIO::ImageInput::create("png", false, &config, &proxy);
        OIIO::ImageSpec spec;
        if (!i || !i->set_ioproxy(&proxy) || !i->open("mem.png", spec, config) ||
            !i->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, dst.data()))
            state.SkipWithError("OIIO read failed");
        benchmark::DoNotOptimize(dst.data());
    }
    set_rate(state, in.samples);
}

void BM_PngMemcpy(benchmark::State& state) {
    const Input& in = input();
    const std::size_t n = float_count(in.samples);
    std::vector<float> a(n, 1.0f), b(n, 2.0f);
    for (auto _ : state) {
        std::memcpy(b.data(), a.data(), n * sizeof(float));
        benchmark::DoNotOptimize(b.data());
    }
    set_rate(state, in.samples);
}

BENCHMARK(BM_PngEncode)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_PngEncodeOiio)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PngDecode)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PngDecodeRows)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PngDecodeOiio)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PngMemcpy)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
