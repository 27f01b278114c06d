// bumpkit_astc_accuracy: the ASTC rows of docs/accuracy.md and
// docs/performance.md on testdata's real normal map (wooden_planks_nm,
// 600x600, level 0), measured as bumpkit_bcn_accuracy measures BCn: the
// rebuilt normal (z from x, y, normalized) against the input's own x, y
// rebuilt the same way; mean, p99, max in degrees, bytes per texel; and the
// encoder's throughput in memory on 2 threads (median of 3 runs, Mpx/s of
// wall time), and per CPU-second (process CPU time of the same run: what
// one free core does, much less sensitive to other load on the machine).
// The angles are deterministic; the times depend on the machine's load.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "maps.hpp"

using namespace bumpkit;
using bumpkit::test::angle_deg;
using bumpkit::test::rebuilt_normal;

int main(int argc, char** argv) {
    const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
    auto r = read_image(std::string(BUMPKIT_TESTDATA) + "/wooden_planks_nm.png");
    if (!r) {
        std::fprintf(stderr, "%s\n", r.status().message().c_str());
        return 1;
    }
    // The 8-bit codes as stored samples (code / 255), as the BCn table reads them.
    const Image& im = r.value().pixels;
    const int w = im.width(), h = im.height();
    const auto count = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    const auto nc = static_cast<std::size_t>(im.channels());
    std::printf("## ASTC, wooden_planks_nm (%dx%d), encode on 2 threads, median of %d\n\n", w, h,
                runs);
    std::printf(
        "| format | mode | bytes/texel | mean deg | p99 deg | max deg | Mpx/s | Mpx/CPU-s |\n"
        "|---|---|---|---|---|---|---|---|\n");
    for (const AstcBlock b : {AstcBlock::b4x4, AstcBlock::b5x5, AstcBlock::b6x6})
        for (const BcQuality q : {BcQuality::fast, BcQuality::normal, BcQuality::best}) {
            AstcOptions o;
            o.block = b;
            o.quality = q;
            o.exec.threads = 2;
            std::vector<std::uint8_t> blocks;
            std::vector<double> seconds, cpu;
            for (int i = 0; i < runs; ++i) {
                const auto t0 = std::chrono::steady_clock::now();
                const std::clock_t c0 = std::clock();
                if (!astc_encode_normals(im.view(), o, blocks)) return 1;
                cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
                seconds.push_back(
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            }
            std::sort(seconds.begin(), seconds.end());
            std::sort(cpu.begin(), cpu.end());
            Image back;
            if (!astc_decode_normals(b, blocks.data(), blocks.size(), w, h, back)) return 1;
            std::vector<double> angles(count);
            double sum = 0;
            for (std::size_t i = 0; i < count; ++i) {
                double p[3], q3[3];
                rebuilt_normal(im.data()[i * nc], im.data()[i * nc + 1], p);
                rebuilt_normal(back.data()[2 * i], back.data()[2 * i + 1], q3);
                angles[i] = angle_deg(p, q3);
                sum += angles[i];
            }
            std::sort(angles.begin(), angles.end());
            const auto p99 =
                static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(count))) - 1;
            const int d = astc_block_dim(b);
            const double median = seconds[seconds.size() / 2], cpu_median = cpu[cpu.size() / 2],
                         mpx = static_cast<double>(count) / 1e6, worst = angles[count - 1],
                         p99_deg = angles[p99];
            const std::string block(to_string(b)), quality(to_string(q));
            std::printf("| astc%s | %s | %.3g | %.3f | %.3f | %.3f | %.2f | %.2f |\n",
                        block.c_str(), quality.c_str(), 16.0 / (d * d),
                        sum / static_cast<double>(count), p99_deg, worst, mpx / median,
                        mpx / cpu_median);
        }
    return 0;
}
