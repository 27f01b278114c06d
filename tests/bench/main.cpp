// One main for every benchmark file of bumpkit_bench.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
