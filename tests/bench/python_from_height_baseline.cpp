// The C++ side of the Python binding benchmark (tests/python/bench_from_height.py):
// the library call bumpkit.from_height makes (height_to_normal_encoded, float
// output, default options) on a synthetic float32 height map, timed here
// without Python. Prints one line: "cpp_ms_median <ms> runs <n> size <n>".
//   bumpkit_py_baseline [size=4096] [runs=9] [threads=0 (all)]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bumpkit/bumpkit.hpp"

int main(int argc, char** argv) {
    const int size = argc > 1 ? std::atoi(argv[1]) : 4096;
    const int runs = argc > 2 ? std::atoi(argv[2]) : 9;
    const int threads = argc > 3 ? std::atoi(argv[3]) : 0;
    if (size < 16 || size > 65536 || runs < 1 || runs > 1000 || threads < 0 || threads > 1024) {
        std::fprintf(stderr,
                     "usage: bumpkit_py_baseline [size 16..65536] [runs 1..1000] [threads]\n");
        return 2;
    }
    bumpkit::SynthOptions s;
    s.width = s.height = size;
    const bumpkit::Image heights = bumpkit::synth_height(s);
    bumpkit::HeightToNormalOptions options;
    options.exec.threads = threads;
    std::vector<double> ms;
    for (int i = 0; i < runs + 1; ++i) {  // the first run warms up (page faults, module)
        bumpkit::PixelBuffer out;
        const auto t0 = std::chrono::steady_clock::now();
        const bumpkit::Status st = bumpkit::height_to_normal_encoded(heights.view(), options,
                                                                     bumpkit::PixelType::f32, out);
        const auto t1 = std::chrono::steady_clock::now();
        if (!st) {
            std::fprintf(stderr, "bumpkit_py_baseline: %s\n", st.message().c_str());
            return 5;
        }
        if (i > 0) ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    std::printf("cpp_ms_median %.3f runs %d size %d\n", ms[ms.size() / 2], runs, size);
    return 0;
}
