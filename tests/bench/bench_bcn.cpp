// BCn encoder throughput on two 2048^2 8-bit RGB inputs: a noise normal map
// ((n + 1) / 2; per-texel noise, the hardest case: most blocks span much of
// the range and come near 0 or 255) and testdata's wooden_planks_nm tiled
// (a real map). Every format and quality on 1 and 2 threads; bc5 and bc3n
// also normal-aware (noise only). Baseline in the same run: memcpy of the
// input's bytes (3 per texel). Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "bench_inputs.hpp"
#include "bumpkit/bumpkit.hpp"
#include "byte_image.hpp"

namespace {

using namespace bumpkit;

constexpr int kNoise = 0, kReal = 1;

const std::vector<std::uint8_t>& rgb8(int size, int input) {
    static std::vector<std::uint8_t> cached[2];
    std::vector<std::uint8_t>& c = cached[input];
    if (c.empty()) {
        c.assign(static_cast<std::size_t>(size) * static_cast<std::size_t>(size) * 3, 0);
        if (input == kNoise) {
            const Image& n = bench_inputs::noise_normals(size);
            for (std::size_t i = 0; i < c.size(); ++i)
                c[i] = static_cast<std::uint8_t>(std::lround((n.data()[i] + 1.0f) * 127.5f));
        } else {
            const test::ByteImage m =
                test::load_bytes(std::string(BUMPKIT_TESTDATA) + "/wooden_planks_nm.png");
            for (int y = 0; y < size && m.width > 0; ++y)
                for (int x = 0; x < size; ++x)
                    for (int ch = 0; ch < 3; ++ch)
                        c[(static_cast<std::size_t>(y) * static_cast<std::size_t>(size) +
                           static_cast<std::size_t>(x)) *
                              3 +
                          static_cast<std::size_t>(ch)] =
                            m.data[(static_cast<std::size_t>(y % m.height) *
                                        static_cast<std::size_t>(m.width) +
                                    static_cast<std::size_t>(x % m.width)) *
                                       static_cast<std::size_t>(m.channels) +
                                   static_cast<std::size_t>(std::min(ch, m.channels - 1))];
        }
    }
    return c;
}

// Args: size, threads, format, quality, normal-aware, input.
void BM_Bcn(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    BcOptions o;
    o.exec.threads = static_cast<int>(state.range(1));
    o.format = static_cast<BcFormat>(state.range(2));
    o.quality = static_cast<BcQuality>(state.range(3));
    o.normal_aware = state.range(4) != 0;
    const int input = static_cast<int>(state.range(5));
    const std::vector<std::uint8_t>& in = rgb8(size, input);
    const ByteImageView view{in.data(), size, size, 3, static_cast<std::ptrdiff_t>(size) * 3};
    std::vector<std::uint8_t> out;
    for (auto _ : state) {
        if (!bc_encode(view, o, out)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(out.data());
    }
    bench_inputs::set_rate(state, size);
    state.SetLabel(std::string(to_string(o.format)) + " " + std::string(to_string(o.quality)) +
                   (o.normal_aware ? " normal-aware" : "") + (input == kReal ? " real" : " noise") +
                   " " + simd_path_name(o.exec.simd));
}

void BM_BcnMemcpy(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const std::size_t bytes = static_cast<std::size_t>(size) * static_cast<std::size_t>(size) * 3;
    std::vector<char, ImageAllocator<char>> a(bytes, 1), b(bytes, 2);
    for (auto _ : state) {
        std::memcpy(b.data(), a.data(), bytes);
        benchmark::DoNotOptimize(b.data());
    }
    bench_inputs::set_rate(state, size);
}

constexpr int kBc1 = static_cast<int>(BcFormat::bc1);
constexpr int kBc3n = static_cast<int>(BcFormat::bc3n);
constexpr int kBc4 = static_cast<int>(BcFormat::bc4);
constexpr int kBc5 = static_cast<int>(BcFormat::bc5);

}  // namespace

BENCHMARK(BM_BcnMemcpy)
    ->Arg(2048)
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bcn)
    ->ArgsProduct({{2048}, {1, 2}, {kBc1, kBc3n, kBc4, kBc5}, {0, 1, 2}, {0}, {kNoise, kReal}})
    ->ArgsProduct({{2048}, {1, 2}, {kBc3n, kBc5}, {0, 1, 2}, {1}, {kNoise}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
