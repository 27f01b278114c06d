// bumpkit_bcn_accuracy: the BCn tables of docs/accuracy.md on testdata's real
// maps (deterministic; rerun after any change to the encoders).
//
// 1. Ratio to the optimum: each bc4 quality's summed squared error over every
//    block of every real channel (the normal map's X and Y, the height maps)
//    divided by the exhaustive per-block optimum's (bc4_optimal_error).
// 2. Angular error of the rebuilt normal (z from x, y, normalized) against
//    the input's own x, y rebuilt the same way, per format and mode:
//    mean, p99, max in degrees, and bytes per texel.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "byte_image.hpp"
#include "maps.hpp"

using namespace bumpkit;

namespace {

using Bytes = test::ByteImage;

Bytes load(const std::string& name) {
    std::string error;
    Bytes b = test::load_bytes(std::string(BUMPKIT_TESTDATA) + "/" + name, &error);
    if (b.data.empty()) {
        std::fprintf(stderr, "%s\n", error.c_str());
        std::exit(1);
    }
    return b;
}

// The angle between the normals rebuilt from two 8-bit X, Y code pairs.
double angle_deg(double x0, double y0, double x1, double y1) {
    double a[3], b[3];
    test::rebuilt_normal(x0 / 255, y0 / 255, a);
    test::rebuilt_normal(x1 / 255, y1 / 255, b);
    return test::angle_deg(a, b);
}

}  // namespace

int main() {
    Execution exec;
    exec.threads = 2;
    const Bytes nm = load("wooden_planks_nm.png");
    const Bytes hm = load("wooden_planks_hm.png");
    const Bytes rock = load("rock_formation_hm.png");
    struct Channel {
        const Bytes* image;
        int channel;
        const char* name;
    };
    const Channel channels[] = {{&nm, 0, "wooden_planks_nm X"},
                                {&nm, 1, "wooden_planks_nm Y"},
                                {&hm, 0, "wooden_planks_hm"},
                                {&rock, 0, "rock_formation_hm"}};
    std::printf("## bc4 squared error / exhaustive optimum\n\n");
    std::printf(
        "| channel | blocks | optimum | fast | default | best |\n|---|---|---|---|---|---|\n");
    double total[4] = {};
    for (const Channel& c : channels) {
        const double opt =
            bc4_channel_error(c.image->view(), c.channel, BcQuality::best, true, exec);
        double e[3];
        for (int q = 0; q < 3; ++q)
            e[q] = bc4_channel_error(c.image->view(), c.channel, static_cast<BcQuality>(q), false,
                                     exec);
        total[0] += opt;
        for (int q = 0; q < 3; ++q)
            total[q + 1] += e[q];
        std::printf("| %s | %d | %.0f | %.4f | %.4f | %.4f |\n", c.name,
                    ((c.image->width + 3) / 4) * ((c.image->height + 3) / 4), opt, e[0] / opt,
                    e[1] / opt, e[2] / opt);
    }
    std::printf("| **all** | | %.0f | %.4f | %.4f | %.4f |\n\n", total[0], total[1] / total[0],
                total[2] / total[0], total[3] / total[0]);

    std::printf("## angular error of the rebuilt normal, wooden_planks_nm (600x600)\n\n");
    std::printf(
        "| format | mode | bytes/texel | mean deg | p99 deg | max deg "
        "|\n|---|---|---|---|---|---|\n");
    struct Row {
        BcFormat format;
        BcQuality quality;
        bool aware;
    };
    std::vector<Row> rows;
    rows.reserve(16);
    for (BcFormat f : {BcFormat::bc5, BcFormat::bc3n})
        for (int q = 0; q < 3; ++q)
            for (bool aware : {false, true})
                rows.push_back({f, static_cast<BcQuality>(q), aware});
    rows.push_back({BcFormat::bc1, BcQuality::fast, false});
    rows.push_back({BcFormat::bc1, BcQuality::normal, false});
    rows.push_back({BcFormat::bc1, BcQuality::best, false});
    for (const Row& r : rows) {
        BcOptions o;
        o.format = r.format;
        o.quality = r.quality;
        o.normal_aware = r.aware;
        o.exec = exec;
        std::vector<std::uint8_t> blocks, back;
        if (!bc_encode(nm.view(), o, blocks) ||
            !bc_decode(o.format, blocks.data(), blocks.size(), nm.width, nm.height, back))
            return 1;
        const auto n = static_cast<std::size_t>(bc_channels(o.format));
        const auto nc = static_cast<std::size_t>(nm.channels);
        const std::size_t count =
            static_cast<std::size_t>(nm.width) * static_cast<std::size_t>(nm.height);
        std::vector<double> angles(count);
        double sum = 0;
        for (std::size_t i = 0; i < count; ++i) {
            angles[i] =
                angle_deg(nm.data[i * nc], nm.data[i * nc + 1], back[i * n], back[i * n + 1]);
            sum += angles[i];
        }
        std::sort(angles.begin(), angles.end());
        const auto p99 = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(count))) - 1;
        const std::string format(to_string(o.format)), quality(to_string(o.quality));
        std::printf("| %s | %s%s | %g | %.3f | %.3f | %.3f |\n", format.c_str(), quality.c_str(),
                    r.aware ? " normal-aware" : "", bc_block_bytes(o.format) / 16.0,
                    sum / static_cast<double>(count), angles[p99], angles.back());
    }
    return 0;
}
