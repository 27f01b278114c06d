// BCn encoder throughput: a 2048^2 noise normal map stored as 8-bit RGB
// ((n + 1) / 2), every format and quality on 1 and 2 threads; bc5 and bc3n
// also normal-aware. Baseline in the same run: memcpy of the input's bytes
// (3 per texel). Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "bench_inputs.hpp"
#include "bumpkit/bumpkit.hpp"

namespace {

using namespace bumpkit;

const std::vector<std::uint8_t>& rgb8(int size) {
    static std::vector<std::uint8_t> cached;
    if (cached.empty()) {
        const Image& n = bench_inputs::noise_normals(size);
        cached.assign(n.sample_count(), 0);
        for (std::size_t i = 0; i < cached.size(); ++i)
            cached[i] = static_cast<std::uint8_t>(std::lround((n.data()[i] + 1.0f) * 127.5f));
    }
    return cached;
}

// Args: size, threads, format, quality, normal-aware.
void BM_Bcn(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    BcOptions o;
    o.exec.threads = static_cast<int>(state.range(1));
    o.format = static_cast<BcFormat>(state.range(2));
    o.quality = static_cast<BcQuality>(state.range(3));
    o.normal_aware = state.range(4) != 0;
    const std::vector<std::uint8_t>& in = rgb8(size);
    const ByteImageView view{in.data(), size, size, 3, static_cast<std::ptrdiff_t>(size) * 3};
    std::vector<std::uint8_t> out;
    for (auto _ : state) {
        if (!bc_encode(view, o, out)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(out.data());
    }
    bench_inputs::set_rate(state, size);
    state.SetLabel(std::string(to_string(o.format)) + " " + std::string(to_string(o.quality)) +
                   (o.normal_aware ? " normal-aware" : ""));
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
    ->ArgsProduct({{2048}, {2}, {kBc1, kBc3n, kBc4, kBc5}, {0, 1, 2}, {0}})
    ->ArgsProduct({{2048}, {2}, {kBc3n, kBc5}, {0, 1, 2}, {1}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
