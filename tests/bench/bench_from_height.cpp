// Kernel throughput of from-height: decoded float heights in, encoded normals
// out, in memory (no file I/O). Compare against BM_Memcpy of the same bytes,
// measured in the same run. Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include <cstring>
#include <vector>

#include "bench_maps.hpp"
#include "bumpkit/bumpkit.hpp"

namespace {

using namespace bumpkit;

const Image& heights(int size) {
    return bench::noise_heights(size);
}

// Args: size, threads, simd (1 = auto, 0 = off), output type, kernel.
void BM_FromHeight(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    HeightToNormalOptions o;
    o.exec.threads = static_cast<int>(state.range(1));
    o.exec.simd = state.range(2) ? SimdMode::automatic : SimdMode::off;
    const auto type = static_cast<PixelType>(state.range(3));
    o.kernel = static_cast<GradientKernel>(state.range(4));
    const Image& h = heights(size);
    PixelBuffer out;
    for (auto _ : state) {
        if (!height_to_normal_encoded(h.view(), o, type, out)) state.SkipWithError("failed");
        benchmark::DoNotOptimize(out.bytes());
    }
    const double pixels = static_cast<double>(size) * size;
    state.counters["Mpix/s"] =
        benchmark::Counter(pixels * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
    state.SetLabel(std::string(to_string(o.kernel)) + " " + std::string(to_string(type)) + "-bit " +
                   simd_path_name(o.exec.simd));
}

// memcpy of the kernel's input + output bytes (4 + 6 bytes per pixel for
// 16-bit RGB output), in the same kind of memory (huge pages): the
// memory-speed yardstick.
void BM_Memcpy(benchmark::State& state) {
    const int size = static_cast<int>(state.range(0));
    const std::size_t bytes = static_cast<std::size_t>(size) * static_cast<std::size_t>(size) * 10;
    std::vector<char, ImageAllocator<char>> a(bytes, 1), b(bytes, 2);  // same memory as images
    for (auto _ : state) {
        std::memcpy(b.data(), a.data(), bytes);
        benchmark::DoNotOptimize(b.data());
    }
    const double pixels = static_cast<double>(size) * size;
    state.counters["Mpix/s"] =
        benchmark::Counter(pixels * 1e-6, benchmark::Counter::kIsIterationInvariantRate);
}

constexpr int kU16 = static_cast<int>(PixelType::u16);
constexpr int kU8 = static_cast<int>(PixelType::u8);
constexpr int kSobel = static_cast<int>(GradientKernel::sobel);

}  // namespace

BENCHMARK(BM_Memcpy)->Arg(4096)->UseRealTime()->MinWarmUpTime(0.2)->Unit(benchmark::kMillisecond);
// Default path at 4K: 1 and 2 threads, SIMD on and off.
BENCHMARK(BM_FromHeight)
    ->ArgsProduct({{4096}, {1, 2}, {1, 0}, {kU16}, {kSobel}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
// Every kernel, 2 threads, 16-bit out.
BENCHMARK(BM_FromHeight)
    ->ArgsProduct({{4096}, {2}, {1}, {kU16}, {0, 2, 3, 4, 5}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
// 8-bit out; size sweep for flat time per pixel.
BENCHMARK(BM_FromHeight)
    ->Args({4096, 2, 1, kU8, kSobel})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FromHeight)
    ->ArgsProduct({{1024, 2048, 8192}, {2}, {1}, {kU16}, {kSobel}})
    ->UseRealTime()
    ->MinWarmUpTime(0.2)
    ->Unit(benchmark::kMillisecond);
