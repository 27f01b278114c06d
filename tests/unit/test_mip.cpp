// Tier 1: normal-aware MIP chains (bumpkit/mip.hpp) against hand-computed
// values, the Toksvig formula and the float64 reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "bumpkit/bumpkit.hpp"

using namespace bumpkit;

namespace {

constexpr double kPi = 3.14159265358979323846;

Image constant(int w, int h, float x, float y, float z) {
    Image img(w, h, 3);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            img.at(i, j, 0) = x;
            img.at(i, j, 1) = y;
            img.at(i, j, 2) = z;
        }
    return img;
}

// Normals of a noise height field (a realistic map with every direction).
Image noise_normals(int w, int h) {
    SynthOptions s;
    s.pattern = HeightPattern::noise;
    s.width = w;
    s.height = h;
    HeightToNormalOptions o;
    o.strength = 0.3;
    Image n;
    EXPECT_TRUE(height_to_normal(synth_height(s).view(), o, n).ok());
    return n;
}

MipChain chain_of(const Image& in, const MipOptions& o) {
    MipChain c;
    EXPECT_TRUE(mip_chain(in.view(), o, c).ok());
    return c;
}

// atan2(|a x b|, a . b): accurate at tiny angles, where acos of a float dot is not.
double angle_deg(const float* a, const float* b) {
    const double ax = a[0], ay = a[1], az = a[2], bx = b[0], by = b[1], bz = b[2];
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
    return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) * 180.0 /
           kPi;
}

}  // namespace

TEST(Mip, LevelSizesFollowTheFloorConvention) {
    EXPECT_EQ(mip_level_count(256, 128), 9);
    EXPECT_EQ(mip_level_count(1, 1), 1);
    EXPECT_EQ(mip_level_count(5, 3), 3);  // 5x3, 2x1, 1x1
    EXPECT_EQ(mip_level_size(600, 3), 75);
    EXPECT_EQ(mip_level_size(600, 4), 37);
    EXPECT_EQ(mip_level_size(128, 8), 1);
    EXPECT_EQ(mip_level_size(128, 40), 1);
    const Image in = constant(256, 128, 0, 0, 1);
    const MipChain c = chain_of(in, {});
    ASSERT_EQ(c.levels.size(), 9u);
    for (int k = 0; k < 9; ++k) {
        EXPECT_EQ(c.levels[static_cast<std::size_t>(k)].normals.width(), std::max(1, 256 >> k));
        EXPECT_EQ(c.levels[static_cast<std::size_t>(k)].normals.height(), std::max(1, 128 >> k));
        EXPECT_EQ(c.levels[static_cast<std::size_t>(k)].length.width(), mip_level_size(256, k));
    }
    MipOptions three;
    three.levels = 3;
    EXPECT_EQ(chain_of(in, three).levels.size(), 3u);
    MipOptions too_many;
    too_many.levels = 10;
    MipChain c2;
    EXPECT_EQ(mip_chain(in.view(), too_many, c2).code(), ErrorCode::usage);
}

TEST(Mip, ConstantMapStaysConstantAtEveryLevel) {
    const float n[3] = {0.36f, -0.48f, 0.8f};  // unit
    for (MipFilter f : {MipFilter::box, MipFilter::kaiser})
        for (EdgeMode e : {EdgeMode::wrap, EdgeMode::clamp, EdgeMode::mirror}) {
            MipOptions o;
            o.filter = f;
            o.edge = e;
            const MipChain c = chain_of(constant(37, 20, n[0], n[1], n[2]), o);
            for (const MipLevel& l : c.levels) {
                for (int y = 0; y < l.normals.height(); ++y)
                    for (int x = 0; x < l.normals.width(); ++x) {
                        for (int k = 0; k < 3; ++k)
                            EXPECT_NEAR(l.normals.at(x, y, k), n[k], 1e-5);
                        EXPECT_NEAR(l.length.at(x, y, 0), 1.0, 1e-5);
                    }
                EXPECT_NEAR(l.min_length, 1.0, 1e-5);
            }
        }
}

TEST(Mip, BoxLevelOneIsTheNormalizedAverage) {
    // Four known unit normals in a 2x2 map.
    const float v[4][3] = {{0.6f, 0, 0.8f}, {0, 0.6f, 0.8f}, {0, 0, 1}, {-0.8f, 0, 0.6f}};
    Image in(2, 2, 3);
    for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 3; ++k)
            in.at(i % 2, i / 2, k) = v[i][k];
    const double sx = (0.6 + 0 + 0 - 0.8) / 4, sy = 0.6 / 4, sz = (0.8 + 0.8 + 1 + 0.6) / 4;
    const double len = std::sqrt(sx * sx + sy * sy + sz * sz);
    const MipChain c = chain_of(in, {});
    ASSERT_EQ(c.levels.size(), 2u);
    const MipLevel& l = c.levels[1];
    EXPECT_NEAR(l.normals.at(0, 0, 0), sx / len, 1e-6);
    EXPECT_NEAR(l.normals.at(0, 0, 1), sy / len, 1e-6);
    EXPECT_NEAR(l.normals.at(0, 0, 2), sz / len, 1e-6);
    EXPECT_NEAR(l.length.at(0, 0, 0), len, 1e-6);
    EXPECT_NEAR(l.mean_length, len, 1e-6);
}

TEST(Mip, CheckerboardOfTiltsAveragesToZWithToksvigLength) {
    const double tilt = 25.0 * kPi / 180.0;
    const float s = static_cast<float>(std::sin(tilt)), z = static_cast<float>(std::cos(tilt));
    Image in(64, 64, 3);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            in.at(x, y, 0) = (x + y) % 2 ? s : -s;
            in.at(x, y, 2) = z;
        }
    const MipChain c = chain_of(in, {});
    for (std::size_t k = 1; k < c.levels.size(); ++k) {
        const MipLevel& l = c.levels[k];
        EXPECT_NEAR(l.normals.at(0, 0, 0), 0.0, 1e-6) << k;
        EXPECT_NEAR(l.normals.at(0, 0, 2), 1.0, 1e-6) << k;
        EXPECT_NEAR(l.mean_length, std::cos(tilt), 1e-6) << k;
        EXPECT_NEAR(l.min_length, std::cos(tilt), 1e-6) << k;
    }
    // Toksvig: ft = |Na| / (|Na| + s (1 - |Na|)).
    const double len = std::cos(tilt), shin = 32;
    const double ft = len / (len + shin * (1 - len));
    EXPECT_NEAR(toksvig_factor(len, shin), ft, 1e-12);
    EXPECT_LT(ft, 0.5);  // 25 degrees of spread takes most of the highlight
    const Image t = toksvig_map(c.levels[1].length.view(), shin);
    EXPECT_NEAR(t.at(3, 5, 0), ft, 1e-5);
    EXPECT_EQ(toksvig_factor(1.0, shin), 1.0);
    EXPECT_EQ(toksvig_factor(0.0, shin), 0.0);
}

TEST(Mip, KaiserWeightsSumToOneAndFollowTheWindow) {
    for (EdgeMode e : {EdgeMode::wrap, EdgeMode::clamp, EdgeMode::mirror})
        for (int src : {2, 5, 16, 255}) {
            const int dst = std::max(1, src / 2);
            for (int i = 0; i < dst; ++i) {
                const auto taps = mip_taps(MipFilter::kaiser, e, src, dst, i);
                double sum = 0;
                for (const MipTap& t : taps) {
                    EXPECT_GE(t.index, 0);
                    EXPECT_LT(t.index, src);
                    sum += t.weight;
                }
                EXPECT_NEAR(sum, 1.0, 1e-12);
            }
        }
    // Interior taps of a 2:1 shrink: symmetric, the two nearest largest, a
    // negative lobe at t = 1.25 output texels (the sinc's first lobe).
    const auto taps = mip_taps(MipFilter::kaiser, EdgeMode::clamp, 64, 32, 16);
    ASSERT_EQ(taps.size(), 12u);  // |t| < 3 output texels = 6 source texels each side
    auto weight_of = [&](int index) {
        for (const MipTap& t : taps)
            if (t.index == index) return t.weight;
        return -99.0;
    };
    EXPECT_NEAR(weight_of(32), weight_of(33), 1e-15);
    EXPECT_NEAR(weight_of(29), weight_of(36), 1e-15);
    EXPECT_GT(weight_of(32), weight_of(31));
    EXPECT_GT(weight_of(34), 0.0);  // t = 0.75
    EXPECT_LT(weight_of(35), 0.0);  // t = 1.25
    // Box: the overlap of the source interval; 5 -> 2 covers 2.5 texels.
    const auto box = mip_taps(MipFilter::box, EdgeMode::wrap, 5, 2, 0);
    ASSERT_EQ(box.size(), 3u);
    EXPECT_NEAR(box[0].weight, 0.4, 1e-15);
    EXPECT_NEAR(box[2].weight, 0.2, 1e-15);
    EXPECT_EQ(box[2].index, 2);
}

TEST(Mip, WrapAndClampDifferOnlyAtEdges) {
    const Image in = noise_normals(128, 128);
    MipOptions wrap, clamp;
    wrap.filter = clamp.filter = MipFilter::kaiser;
    wrap.levels = clamp.levels = 2;
    clamp.edge = EdgeMode::clamp;
    const MipLevel a = chain_of(in, wrap).levels[1], b = chain_of(in, clamp).levels[1];
    int edge_diffs = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            // Kaiser radius 3 output texels: only the 3 outermost rings read outside.
            const bool interior = x >= 3 && x < 61 && y >= 3 && y < 61;
            const float* pa = &a.normals.view().row(y)[3 * x];
            const float* pb = &b.normals.view().row(y)[3 * x];
            if (interior)
                EXPECT_TRUE(pa[0] == pb[0] && pa[1] == pb[1] && pa[2] == pb[2]) << x << "," << y;
            else if (angle_deg(pa, pb) > 1e-3)
                ++edge_diffs;
        }
    EXPECT_GT(edge_diffs, 100);
}

TEST(Mip, FastPathMatchesTheFloat64Reference) {
    const Image in = noise_normals(96, 40);  // non-power-of-two, non-square
    for (MipFilter f : {MipFilter::box, MipFilter::kaiser, MipFilter::kaiser}) {
        static int run = 0;
        MipOptions o;
        o.filter = f;
        o.edge = f == MipFilter::box ? EdgeModes(EdgeMode::wrap)
                 : run == 1          ? EdgeModes(EdgeMode::mirror)
                                     : EdgeModes(EdgeMode::wrap, EdgeMode::clamp);  // per axis
        ++run;
        MipChain fast, ref;
        ASSERT_TRUE(mip_chain(in.view(), o, fast).ok());
        ASSERT_TRUE(mip_chain_reference(in.view(), o, ref).ok());
        ASSERT_EQ(fast.levels.size(), ref.levels.size());
        double worst_deg = 0, worst_len = 0;
        for (std::size_t k = 0; k < fast.levels.size(); ++k) {
            const MipLevel &a = fast.levels[k], &b = ref.levels[k];
            ASSERT_EQ(a.normals.width(), b.normals.width());
            ASSERT_EQ(a.normals.height(), b.normals.height());
            for (int y = 0; y < a.normals.height(); ++y)
                for (int x = 0; x < a.normals.width(); ++x) {
                    worst_deg = std::max(worst_deg, angle_deg(&a.normals.view().row(y)[3 * x],
                                                              &b.normals.view().row(y)[3 * x]));
                    worst_len = std::max<double>(
                        worst_len, std::abs(a.length.at(x, y, 0) - b.length.at(x, y, 0)));
                }
            EXPECT_NEAR(a.mean_length, b.mean_length, 1e-5);
        }
        EXPECT_LT(worst_deg, 1e-3) << to_string(f);
        EXPECT_LT(worst_len, 1e-5) << to_string(f);
        EXPECT_LT(fast.levels.back().mean_length, 0.99) << "the noise map loses length";
    }
}

TEST(Mip, OutputIsIdenticalForAnyThreadCount) {
    const Image in = noise_normals(512, 256);
    for (MipFilter f : {MipFilter::box, MipFilter::kaiser}) {
        std::vector<MipChain> runs;
        for (int t : {1, 2, 8}) {
            MipOptions o;
            o.filter = f;
            o.exec.threads = t;
            runs.push_back(chain_of(in, o));
        }
        for (std::size_t r = 1; r < runs.size(); ++r)
            for (std::size_t k = 0; k < runs[0].levels.size(); ++k) {
                const MipLevel &a = runs[0].levels[k], &b = runs[r].levels[k];
                ASSERT_EQ(a.normals.sample_count(), b.normals.sample_count());
                EXPECT_EQ(std::memcmp(a.normals.data(), b.normals.data(),
                                      a.normals.sample_count() * sizeof(float)),
                          0);
                EXPECT_EQ(std::memcmp(a.length.data(), b.length.data(),
                                      a.length.sample_count() * sizeof(float)),
                          0);
            }
    }
}

TEST(Mip, ZeroAndNonFiniteTexelsBecomePlusZ) {
    Image in = constant(4, 4, 0, 0, 1);
    in.at(1, 1, 0) = std::nanf("");
    in.at(2, 2, 2) = 0;  // (0, 0, 0)
    MipChain c;
    ASSERT_TRUE(mip_chain(in.view(), {}, c).ok());
    EXPECT_EQ(c.replaced, 2);
    for (const MipLevel& l : c.levels)
        EXPECT_NEAR(l.min_length, 1.0, 1e-6);
    Image one(4, 4, 1);
    EXPECT_EQ(mip_chain(one.view(), {}, c).code(), ErrorCode::input);
}

TEST(Mip, ReusedChainGivesTheSameResultAsAFreshOne) {
    const Image a = noise_normals(64, 64), b = constant(64, 64, 0.6f, 0, 0.8f);
    MipChain reused;
    ASSERT_TRUE(mip_chain(a.view(), {}, reused).ok());
    ASSERT_TRUE(mip_chain(b.view(), {}, reused).ok());  // same size: buffers kept
    const MipChain fresh = chain_of(b, {});
    ASSERT_EQ(reused.levels.size(), fresh.levels.size());
    for (std::size_t k = 0; k < fresh.levels.size(); ++k) {
        EXPECT_EQ(std::memcmp(reused.levels[k].normals.data(), fresh.levels[k].normals.data(),
                              fresh.levels[k].normals.sample_count() * sizeof(float)),
                  0);
        EXPECT_EQ(reused.levels[k].mean_length, fresh.levels[k].mean_length);
    }
    EXPECT_NEAR(reused.levels.back().mean_length, 1.0, 1e-6);
}

// The linear chain (heights of BC4/r8/r16 textures): box levels are exact
// 2x2 means (float64 sums); every filter keeps a constant; non-finite
// samples are an input error; the thread count changes nothing.
TEST(MipLinear, BoxIsTheExactMeanAndFiltersKeepConstants) {
    Image h(16, 8, 1);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x)
            h.at(x, y, 0) = static_cast<float>((x * 37 + y * 11) % 17) / 16.0F;
    MipOptions o;
    std::vector<Image> levels;
    ASSERT_TRUE(mip_chain_linear(h.view(), o, levels).ok());
    ASSERT_EQ(levels.size(), 5u);  // 16x8 .. 1x1
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 8; ++x) {
            const double want = (static_cast<double>(h.at(2 * x, 2 * y, 0)) +
                                 static_cast<double>(h.at(2 * x + 1, 2 * y, 0)) +
                                 static_cast<double>(h.at(2 * x, 2 * y + 1, 0)) +
                                 static_cast<double>(h.at(2 * x + 1, 2 * y + 1, 0))) /
                                4;
            EXPECT_NEAR(levels[1].at(x, y, 0), want, 1e-7) << x << "," << y;
        }
    double sum = 0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x)
            sum += static_cast<double>(h.at(x, y, 0));
    EXPECT_NEAR(levels[4].at(0, 0, 0), sum / 128, 1e-6);
    // Constants stay constant through Kaiser (odd sizes, every edge).
    Image c(13, 7, 2);
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 13; ++x) {
            c.at(x, y, 0) = 0.25F;
            c.at(x, y, 1) = 0.75F;
        }
    for (EdgeMode e : {EdgeMode::wrap, EdgeMode::clamp, EdgeMode::mirror}) {
        o.filter = MipFilter::kaiser;
        o.edge = e;
        ASSERT_TRUE(mip_chain_linear(c.view(), o, levels).ok());
        for (const Image& l : levels)
            for (int y = 0; y < l.height(); ++y)
                for (int x = 0; x < l.width(); ++x) {
                    EXPECT_NEAR(l.at(x, y, 0), 0.25, 1e-6);
                    EXPECT_NEAR(l.at(x, y, 1), 0.75, 1e-6);
                }
    }
    // Threads: identical levels.
    Image big(300, 200, 1);
    for (int y = 0; y < 200; ++y)
        for (int x = 0; x < 300; ++x)
            big.at(x, y, 0) = static_cast<float>((x * x + 3 * y) % 101) / 100.0F;
    std::vector<Image> one, two;
    o.exec.threads = 1;
    ASSERT_TRUE(mip_chain_linear(big.view(), o, one).ok());
    o.exec.threads = 2;
    ASSERT_TRUE(mip_chain_linear(big.view(), o, two).ok());
    ASSERT_EQ(one.size(), two.size());
    for (std::size_t k = 0; k < one.size(); ++k)
        EXPECT_EQ(std::memcmp(one[k].data(), two[k].data(), one[k].sample_count() * sizeof(float)),
                  0)
            << k;
    big.at(5, 5, 0) = std::numeric_limits<float>::quiet_NaN();
    const Status s = mip_chain_linear(big.view(), o, one);
    EXPECT_EQ(s.code(), ErrorCode::input);
}

// Issue 17, item 10: --edge wrap,clamp. Output rows whose vertical taps read
// no outside texel are wrap's rows; output columns whose horizontal taps
// read none are clamp's columns (Kaiser, odd sizes; level 1, since deeper
// levels filter level 1's edges inward).
TEST(Mip, PerAxisEdgesAreEachAxisSingleMode) {
    const Image in = noise_normals(75, 53);
    MipOptions o;
    o.filter = MipFilter::kaiser;
    o.levels = 2;
    o.edge = EdgeModes(EdgeMode::wrap, EdgeMode::clamp);
    const MipChain both = chain_of(in, o);
    o.edge = EdgeMode::wrap;
    const MipChain wrap = chain_of(in, o);
    o.edge = EdgeMode::clamp;
    const MipChain clamp = chain_of(in, o);
    auto inside = [&](int src, int dst, int i) {
        return mip_taps(o.filter, EdgeMode::wrap, src, dst, i, o.kaiser_width, o.kaiser_alpha) ==
               mip_taps(o.filter, EdgeMode::clamp, src, dst, i, o.kaiser_width, o.kaiser_alpha);
    };
    const int sw = 75, sh = 53;
    for (std::size_t k = 1; k < both.levels.size(); ++k) {
        const Image& b = both.levels[k].normals;
        const int dw = b.width(), dh = b.height();
        long rows_checked = 0, cols_checked = 0, differ_wrap = 0, differ_clamp = 0;
        for (int y = 0; y < dh; ++y)
            for (int x = 0; x < dw; ++x)
                for (int c = 0; c < 3; ++c) {
                    const float v = b.at(x, y, c);
                    const float vw = wrap.levels[k].normals.at(x, y, c);
                    const float vc = clamp.levels[k].normals.at(x, y, c);
                    if (inside(sh, dh, y)) {
                        ASSERT_EQ(v, vw) << k << " " << x << "," << y;
                    }
                    if (inside(sw, dw, x)) {
                        ASSERT_EQ(v, vc) << k << " " << x << "," << y;
                    }
                    rows_checked += inside(sh, dh, y);
                    cols_checked += inside(sw, dw, x);
                    differ_wrap += v != vw;
                    differ_clamp += v != vc;
                }
        EXPECT_GT(rows_checked, 0) << k;
        EXPECT_GT(cols_checked, 0) << k;
        EXPECT_GT(differ_wrap, 0) << k << ": the top and bottom rows clamp";
        EXPECT_GT(differ_clamp, 0) << k << ": the left and right columns wrap";
    }
}
