// Tier 1: BCn encoders (bumpkit/bcn.hpp) against brute force: the integer
// error against the float64 palette, the exhaustive optimum against a
// float64 search, each quality's ratio to the optimum on random and real
// blocks, the decoders against the exact palette, threads, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "bcn_internal.hpp"
#include "bumpkit/bumpkit.hpp"
#include "byte_image.hpp"
#include "maps.hpp"
#include "run.hpp"

using namespace bumpkit;
using namespace bumpkit::detail::bcn;

namespace {

using Block16 = std::vector<std::uint8_t>;

using Bytes = test::ByteImage;

Bytes load(const std::string& name) {
    std::string error;
    Bytes b = test::load_bytes(test::testdata(name), &error);
    EXPECT_FALSE(b.data.empty()) << error;
    return b;
}

// Random blocks of three kinds: uniform noise, a smooth ramp with noise,
// and two clusters (one near 0 or 255 half of the time).
std::vector<Block16> random_blocks(int count, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> byte(0, 255), small(-6, 6), kind(0, 2);
    std::vector<Block16> out;
    for (int i = 0; i < count; ++i) {
        Block16 v(16);
        const int k = kind(rng), base = byte(rng), span = byte(rng) / 2;
        const int other = (i % 2) ? (byte(rng) % 16) + 240 : byte(rng);
        for (int t = 0; t < 16; ++t) {
            int x = 0;
            if (k == 0) x = byte(rng);
            if (k == 1) x = base + span * t / 15 + small(rng);
            if (k == 2) x = (byte(rng) % 3 == 0 ? other : base) + small(rng) / 2;
            v[static_cast<std::size_t>(t)] = static_cast<std::uint8_t>(std::clamp(x, 0, 255));
        }
        out.push_back(v);
    }
    return out;
}

// Blocks of one channel of a real map, spread evenly over the image.
std::vector<Block16> real_blocks(const Bytes& im, int channel, int count) {
    std::vector<Block16> out;
    const int bw = im.width / 4, bh = im.height / 4, total = bw * bh;
    for (int i = 0; i < count; ++i) {
        const int b = static_cast<int>(static_cast<long>(i) * total / count);
        const int bx = b % bw, by = b / bw;
        Block16 v(16);
        for (int t = 0; t < 16; ++t)
            v[static_cast<std::size_t>(t)] = im.data[(static_cast<std::size_t>(4 * by + t / 4) *
                                                          static_cast<std::size_t>(im.width) +
                                                      static_cast<std::size_t>(4 * bx + t % 4)) *
                                                         static_cast<std::size_t>(im.channels) +
                                                     static_cast<std::size_t>(channel)];
        out.push_back(v);
    }
    return out;
}

// The float64 brute force: every pair, both modes, each texel's nearest
// value of the exact palette.
double brute_force_bc4(const std::uint8_t v[16]) {
    double best = 1e300;
    for (int r0 = 0; r0 < 256; ++r0)
        for (int r1 = 0; r1 < 256; ++r1) {
            std::uint8_t block[8] = {static_cast<std::uint8_t>(r0), static_cast<std::uint8_t>(r1)};
            double p[8];
            bc4_palette(block, p);
            double e = 0;
            for (int k = 0; k < 16 && e < best; ++k) {
                double d = 1e300;
                for (const double q : p)
                    d = std::min(d, (v[k] - q) * (v[k] - q));
                e += d;
            }
            best = std::min(best, e);
        }
    return best;
}

double mode_error(const Block16& v, BcQuality q) {
    std::uint8_t block[8];
    bc4_pack(bc4_search(v.data(), q), block);
    return bc_block_error(BcFormat::bc4, v.data(), block);
}

struct Ratios {
    double fast = 0, normal = 0, best = 0;
};

Ratios ratios(const std::vector<Block16>& blocks) {
    double opt = 0, f = 0, n = 0, b = 0;
    for (const Block16& v : blocks) {
        std::uint8_t block[8];
        opt += bc4_optimal_error(v.data(), block);
        f += mode_error(v, BcQuality::fast);
        n += mode_error(v, BcQuality::normal);
        b += mode_error(v, BcQuality::best);
    }
    return {f / opt, n / opt, b / opt};
}

}  // namespace

TEST(BcnBc4, ScaledIntegerErrorIsTheFloat64PaletteError) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> byte(0, 255);
    for (const Block16& v : random_blocks(100, 1)) {
        for (int trial = 0; trial < 4; ++trial) {
            Channel c;
            c.a = byte(rng);
            c.b = byte(rng);
            c.six = trial % 2 == 1;
            bc4_positions(v.data(), c);
            EXPECT_EQ(c.err, bc4_eval(v.data(), c.a, c.b, c.six));
            std::uint8_t block[8];
            bc4_pack(c, block);
            EXPECT_NEAR(bc_block_error(BcFormat::bc4, v.data(), block),
                        c.err / (kBc4Scale * kBc4Scale), 1e-6)
                << c.a << " " << c.b << " six " << c.six;
        }
    }
}

TEST(BcnBc4, ExhaustiveOptimumIsTheFloat64BruteForce) {
    std::vector<Block16> blocks = random_blocks(3, 2);
    const Bytes nm = load("wooden_planks_nm.png");
    for (const Block16& v : real_blocks(nm, 1, 3))
        blocks.push_back(v);
    for (const Block16& v : blocks) {
        std::uint8_t block[8];
        EXPECT_NEAR(bc4_optimal_error(v.data(), block), brute_force_bc4(v.data()), 1e-6);
    }
}

TEST(BcnBc4, EachQualityAgainstTheExhaustiveOptimumOnRealBlocks) {
    std::vector<Block16> blocks;
    const Bytes nm = load("wooden_planks_nm.png"), hm = load("wooden_planks_hm.png"),
                rock = load("rock_formation_hm.png");
    for (const auto& part : {real_blocks(nm, 0, 60), real_blocks(nm, 1, 60), real_blocks(hm, 0, 60),
                             real_blocks(rock, 0, 60)})
        blocks.insert(blocks.end(), part.begin(), part.end());
    const Ratios r = ratios(blocks);
    RecordProperty("fast", std::to_string(r.fast));
    RecordProperty("default", std::to_string(r.normal));
    RecordProperty("best", std::to_string(r.best));
    // Measured 1.0000, 1.0361 and 1.728 (the targets: best within 1%,
    // default within 5%); asserted with a small margin. (The default search
    // before the nearest-rounding refinement measured 1.0136 on these 240
    // blocks but 1.0437 on all of the maps' blocks, where this one measures
    // 1.0429: docs/accuracy.md.)
    EXPECT_LE(r.best, 1.001);
    EXPECT_LE(r.normal, 1.04);
    EXPECT_LE(r.fast, 1.80);
    EXPECT_GE(r.fast, r.normal);  // the search is worth its time
    std::printf("real blocks: fast %.4f default %.4f best %.4f\n", r.fast, r.normal, r.best);
}

TEST(BcnBc4, EachQualityAgainstTheExhaustiveOptimumOnRandomBlocks) {
    const Ratios r = ratios(random_blocks(150, 3));
    // Measured 1.0007, 1.0431 and 1.593.
    EXPECT_LE(r.best, 1.002);
    EXPECT_LE(r.normal, 1.048);
    EXPECT_LE(r.fast, 1.65);
    std::printf("random blocks: fast %.4f default %.4f best %.4f\n", r.fast, r.normal, r.best);
}

TEST(BcnBc4, ConstantAndTwoValueBlocksAreExact) {
    for (const int value : {0, 1, 128, 254, 255}) {
        const Block16 v(16, static_cast<std::uint8_t>(value));
        for (const BcQuality q : {BcQuality::fast, BcQuality::normal, BcQuality::best})
            EXPECT_EQ(mode_error(v, q), 0.0) << value;
    }
    // Any 8 consecutive values (the default and fast searches' early-out:
    // endpoints 7 apart hold each exactly), here also at the top end.
    for (const int lo : {0, 77, 250}) {
        Block16 run(16);
        for (int k = 0; k < 16; ++k)
            run[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(std::min(255, lo + k % 8));
        for (const BcQuality q : {BcQuality::fast, BcQuality::normal, BcQuality::best})
            EXPECT_EQ(mode_error(run, q), 0.0) << lo << " " << to_string(q);
    }
    Block16 two(16, 10);
    for (int k = 0; k < 16; k += 3)
        two[static_cast<std::size_t>(k)] = 250;
    for (const BcQuality q : {BcQuality::fast, BcQuality::normal, BcQuality::best})
        EXPECT_EQ(mode_error(two, q), 0.0);
}

TEST(BcnGreen, BestIsTheExhaustiveOptimumAndDefaultIsClose) {
    double opt = 0, normal = 0;
    for (const Block16& v : random_blocks(100, 4)) {
        const Channel o = green_optimum(v.data());
        EXPECT_EQ(green_search(v.data(), BcQuality::best).err, o.err);
        opt += o.err;
        normal += green_search(v.data(), BcQuality::normal).err;
    }
    // Measured 1.0399.
    EXPECT_LE(normal / opt, 1.045);
    std::printf("green default / optimum: %.4f\n", normal / opt);
}

// The 8-bit decoders follow OpenImageIO's DDS reader (test_texture.cpp
// compares them with it); each value is within one level of the exact
// palette the encoders' errors use.
TEST(Bcn, DecodersAreWithinOneLevelOfTheExactPalette) {
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int trial = 0; trial < 500; ++trial) {
        std::uint8_t block[8];
        for (auto& b : block)
            b = static_cast<std::uint8_t>(byte(rng));
        double p[8];
        bc4_palette(block, p);
        std::uint64_t bits = 0;
        for (int i = 0; i < 6; ++i)
            bits |= static_cast<std::uint64_t>(block[2 + i]) << (8 * i);
        std::uint8_t out[16];
        bc4_decode_block(block, out, 1);
        for (int k = 0; k < 16; ++k) {
            const int i = static_cast<int>((bits >> (3 * k)) & 7);
            const int r0 = block[0], r1 = block[1];
            const int w = (r0 > r1 ? 7 : 5);
            if (i >= 2 && (r0 > r1 || i <= 5)) {
                const int t = i - 1;
                EXPECT_EQ(out[k], ((w - t) * r0 + t * r1 + 1) / w);
            }
            EXPECT_LE(std::abs(out[k] - p[i]), 1.0);
        }
        for (const bool four : {false, true}) {
            double c[4][3];
            color_palette(block, four, c);
            std::uint8_t rgb[48];
            color_decode_block(block, four, rgb, 3);
            const std::uint32_t idx = block[4] | (block[5] << 8) | (block[6] << 16) |
                                      (static_cast<std::uint32_t>(block[7]) << 24);
            for (int k = 0; k < 16; ++k)
                for (int ch = 0; ch < 3; ++ch)
                    EXPECT_LE(std::abs(rgb[3 * k + ch] - c[(idx >> (2 * k)) & 3][ch]), 1.5);
        }
    }
}

TEST(Bcn, EncodeDecodeEveryFormatAndQuality) {
    // 61x37: partial blocks on both edges.
    Bytes im;
    im.width = 61;
    im.height = 37;
    im.channels = 3;
    im.data.assign(61 * 37 * 3, 0);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            for (int c = 0; c < 3; ++c)
                im.data[static_cast<std::size_t>((y * im.width + x) * 3 + c)] =
                    static_cast<std::uint8_t>(128 + 100 * std::sin(0.1 * x * (c + 1) + 0.07 * y));
    for (const BcFormat f : {BcFormat::bc1, BcFormat::bc3n, BcFormat::bc4, BcFormat::bc5})
        for (const BcQuality q : {BcQuality::fast, BcQuality::normal, BcQuality::best})
            for (const bool aware : {false, true}) {
                if (aware && (f == BcFormat::bc1 || f == BcFormat::bc4)) continue;
                BcOptions o;
                o.format = f;
                o.quality = q;
                o.normal_aware = aware;
                o.exec.threads = 1;
                std::vector<std::uint8_t> one, three, back;
                ASSERT_TRUE(bc_encode(im.view(), o, one).ok());
                EXPECT_EQ(one.size(), static_cast<std::size_t>(16 * 10 * bc_block_bytes(f)));
                o.exec.threads = 3;
                ASSERT_TRUE(bc_encode(im.view(), o, three).ok());
                EXPECT_EQ(one, three) << "thread count changed the bytes";
                ASSERT_TRUE(bc_decode(f, one.data(), one.size(), im.width, im.height, back).ok());
                const int n = bc_channels(f);
                double worst = 0;
                for (int i = 0; i < im.width * im.height; ++i)
                    for (int c = 0; c < n; ++c)
                        worst = std::max(worst,
                                         std::abs(static_cast<double>(
                                                      back[static_cast<std::size_t>(i * n + c)]) -
                                                  im.data[static_cast<std::size_t>(i * 3 + c)]));
                // A smooth image: every texel within 24 levels in every format
                // (normal-aware trades a channel's error for the angle's).
                EXPECT_LE(worst, aware ? 48 : 24)
                    << to_string(f) << " " << to_string(q) << " " << aware;
            }
}

// The AVX2 and baseline builds of the row encoder, and any thread count,
// give the same bytes (bc_encode's determinism promise), on a real map's
// crop with noise and flat, near-0 and near-255 patches (every early-out and
// both bc4 modes).
TEST(Bcn, Avx2BaselineAndThreadCountsGiveTheSameBytes) {
    const Bytes nm = load("wooden_planks_nm.png");
    Bytes im;
    im.width = 64;
    im.height = 60;
    im.channels = 3;
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            for (int c = 0; c < 3; ++c) {
                int v = nm.data[(static_cast<std::size_t>(y + 100) *
                                     static_cast<std::size_t>(nm.width) +
                                 static_cast<std::size_t>(x + 100)) *
                                    static_cast<std::size_t>(nm.channels) +
                                static_cast<std::size_t>(std::min(c, nm.channels - 1))];
                if (x >= 48 && y < 16) v = byte(rng);                      // noise
                if (x < 16 && y >= 48) v = 128;                            // flat
                if (x >= 16 && x < 32 && y >= 48) v = (x * y) % 40;        // near 0
                if (x >= 32 && x < 48 && y >= 48) v = 255 - (x + y) % 37;  // near 255
                im.data.push_back(static_cast<std::uint8_t>(v));
            }
    std::printf("SIMD path here: %s\n", simd_path_name(SimdMode::automatic));
    for (const BcFormat f : {BcFormat::bc1, BcFormat::bc3n, BcFormat::bc4, BcFormat::bc5})
        for (const BcQuality q : {BcQuality::fast, BcQuality::normal}) {
            BcOptions o;
            o.format = f;
            o.quality = q;
            std::vector<std::uint8_t> automatic, baseline, threaded;
            o.exec.threads = 1;
            ASSERT_TRUE(bc_encode(im.view(), o, automatic).ok());
            o.exec.simd = SimdMode::off;
            ASSERT_TRUE(bc_encode(im.view(), o, baseline).ok());
            o.exec.threads = 4;
            ASSERT_TRUE(bc_encode(im.view(), o, threaded).ok());
            EXPECT_EQ(automatic, baseline)
                << "AVX2 vs baseline: " << to_string(f) << " " << to_string(q);
            EXPECT_EQ(baseline, threaded)
                << "1 vs 4 threads: " << to_string(f) << " " << to_string(q);
            // And every block is the block-level search's (the one the ratio
            // tests measure) packed by bc4_pack and green_pack.
            if (f == BcFormat::bc1) continue;
            const int bw = im.width / 4, bytes = bc_block_bytes(f);
            for (int b = 0; b < bw * (im.height / 4); ++b) {
                std::uint8_t vx[16], vy[16], block[16];
                for (int k = 0; k < 16; ++k) {
                    const auto at = static_cast<std::size_t>(
                        ((4 * (b / bw) + k / 4) * im.width + 4 * (b % bw) + k % 4) * 3);
                    vx[k] = im.data[at];
                    vy[k] = im.data[at + 1];
                }
                bc4_pack(bc4_search(vx, q), block);
                if (f == BcFormat::bc5) bc4_pack(bc4_search(vy, q), block + 8);
                if (f == BcFormat::bc3n) green_pack(green_search(vy, q), block + 8);
                ASSERT_TRUE(std::equal(block, block + bytes,
                                       baseline.begin() + static_cast<std::ptrdiff_t>(b * bytes)))
                    << to_string(f) << " " << to_string(q) << " block " << b;
            }
        }
}

TEST(Bcn, NormalAwareLowersTheRebuiltNormalsAngularError) {
    const Bytes nm = load("wooden_planks_nm.png");
    // A 128x128 crop.
    Bytes crop;
    crop.width = crop.height = 128;
    crop.channels = nm.channels;
    for (int y = 0; y < 128; ++y)
        crop.data.insert(
            crop.data.end(),
            nm.data.begin() + (static_cast<std::ptrdiff_t>(y) + 200) * nm.width * nm.channels +
                200 * nm.channels,
            nm.data.begin() + (static_cast<std::ptrdiff_t>(y) + 200) * nm.width * nm.channels +
                328 * nm.channels);
    auto mean_angle = [&](BcFormat f, bool aware) {
        BcOptions o;
        o.format = f;
        o.normal_aware = aware;
        std::vector<std::uint8_t> blocks, back;
        EXPECT_TRUE(bc_encode(crop.view(), o, blocks).ok());
        EXPECT_TRUE(bc_decode(f, blocks.data(), blocks.size(), 128, 128, back).ok());
        double sum = 0;
        for (int i = 0; i < 128 * 128; ++i) {
            // The normals rebuilt from the 8-bit X, Y codes.
            const auto unit = [](double cx, double cy, double n[3]) {
                test::rebuilt_normal(cx / 255, cy / 255, n);
            };
            double a[3], b[3];
            const auto k = static_cast<std::size_t>(i);
            unit(crop.data[k * static_cast<std::size_t>(crop.channels)],
                 crop.data[k * static_cast<std::size_t>(crop.channels) + 1], a);
            unit(back[2 * k], back[2 * k + 1], b);
            sum += std::acos(std::clamp(a[0] * b[0] + a[1] * b[1] + a[2] * b[2], -1.0, 1.0));
        }
        return sum / (128 * 128);
    };
    for (const BcFormat f : {BcFormat::bc5, BcFormat::bc3n}) {
        const double plain = mean_angle(f, false), aware = mean_angle(f, true);
        EXPECT_LT(aware, plain) << to_string(f);
        std::printf("%s mean angle: per-channel %.4f deg, normal-aware %.4f deg\n",
                    std::string(to_string(f)).c_str(), plain * 57.29578, aware * 57.29578);
    }
}

TEST(Bcn, BadInputsAreRefused) {
    std::vector<std::uint8_t> out;
    BcOptions o;
    EXPECT_EQ(bc_encode({}, o, out).code(), ErrorCode::usage);
    const std::uint8_t one[16] = {};
    o.format = BcFormat::bc5;
    EXPECT_EQ(bc_encode({one, 4, 4, 1, 4}, o, out).code(), ErrorCode::usage);
    o.format = BcFormat::bc4;
    EXPECT_TRUE(bc_encode({one, 4, 4, 1, 4}, o, out).ok());
    std::vector<std::uint8_t> back;
    EXPECT_EQ(bc_decode(BcFormat::bc4, out.data(), out.size() - 1, 4, 4, back).code(),
              ErrorCode::input);
    EXPECT_EQ(bc_decode(BcFormat::bc4, out.data(), out.size(), 0, 4, back).code(),
              ErrorCode::input);
}
