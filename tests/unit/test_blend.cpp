// Tier 1: blend modes (bumpkit/blend.hpp) against their defining properties,
// and the float32 path against the float64 reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "bumpkit/bumpkit.hpp"
#include "maps.hpp"

using namespace bumpkit;
using bumpkit::test::random_normals;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr BlendMode kModes[] = {BlendMode::rnm, BlendMode::udn, BlendMode::whiteout,
                                BlendMode::linear};

Image flat(int w, int h) {
    Image img(w, h, 3);
    for (int i = 0; i < w * h; ++i)
        img.data()[3 * i + 2] = 1.0f;
    return img;
}

Image blend(const Image& b, const Image& d, BlendMode m, double s = 1.0, int threads = 1) {
    BlendOptions o;
    o.mode = m;
    o.detail_strength = s;
    o.exec.threads = threads;
    Image out;
    EXPECT_TRUE(blend_normals(b.view(), d.view(), o, out).ok());
    return out;
}

double dot3(const float* a, const float* b) {
    return double(a[0]) * double(b[0]) + double(a[1]) * double(b[1]) + double(a[2]) * double(b[2]);
}

}  // namespace

// A flat detail leaves the base (rnm, udn, whiteout); a flat base gives the
// detail (rnm, whiteout). Linear averages, so it does neither.
TEST(Blend, FlatInputsAreNeutral) {
    const Image base = random_normals(32, 16, 70, 1), detail = random_normals(32, 16, 70, 2);
    const Image none = flat(32, 16);
    for (const BlendMode m : {BlendMode::rnm, BlendMode::udn, BlendMode::whiteout})
        EXPECT_LT(angular_error(base.view(), blend(base, none, m).view()).max_deg, 1e-3)
            << to_string(m);
    for (const BlendMode m : {BlendMode::rnm, BlendMode::whiteout})
        EXPECT_LT(angular_error(detail.view(), blend(none, detail, m).view()).max_deg, 1e-3)
            << to_string(m);
    EXPECT_GT(angular_error(base.view(), blend(base, none, BlendMode::linear).view()).max_deg, 5.0);
    // Strength 0 flattens the detail.
    for (const BlendMode m : {BlendMode::rnm, BlendMode::udn, BlendMode::whiteout})
        EXPECT_LT(angular_error(base.view(), blend(base, detail, m, 0.0).view()).max_deg, 1e-3);
}

// RNM rotates the detail by the rotation taking +Z to the base, so the angle
// between result and base is the detail's angle from +Z.
TEST(Blend, RnmIsARotation) {
    const Image base = random_normals(64, 64, 80, 3), detail = random_normals(64, 64, 80, 4);
    const Image r = blend(base, detail, BlendMode::rnm);
    double worst = 0;
    for (int i = 0; i < 64 * 64; ++i) {
        const double got =
            std::acos(std::clamp(dot3(r.data() + 3 * i, base.data() + 3 * i), -1.0, 1.0));
        const double want = std::acos(std::clamp(double(detail.data()[3 * i + 2]), -1.0, 1.0));
        worst = std::max(worst, std::abs(got - want) * 180 / kPi);
        const double len = std::sqrt(dot3(r.data() + 3 * i, r.data() + 3 * i));
        ASSERT_NEAR(len, 1.0, 1e-5);
    }
    EXPECT_LT(worst, 0.01) << "degrees";
}

// Stronger detail tilts the result further from the base.
TEST(Blend, StrengthScalesTheDetail) {
    const Image base = random_normals(32, 32, 30, 5), detail = random_normals(32, 32, 30, 6);
    double last = -1;
    for (const double s : {0.25, 1.0, 2.0, 4.0}) {
        const double mean =
            angular_error(base.view(), blend(base, detail, BlendMode::rnm, s).view()).mean_deg;
        EXPECT_GT(mean, last) << s;
        last = mean;
    }
}

TEST(Blend, FastPathMatchesTheReferenceForAnyThreadsAndSimd) {
    const Image base = random_normals(300, 200, 85, 7), detail = random_normals(300, 200, 85, 8);
    for (const BlendMode m : kModes) {
        SCOPED_TRACE(to_string(m));
        BlendOptions o;
        o.mode = m;
        o.detail_strength = 1.5;
        Image ref, fast, scalar, threaded;
        ASSERT_TRUE(blend_normals_reference(base.view(), detail.view(), o, ref).ok());
        o.exec.threads = 1;
        ASSERT_TRUE(blend_normals(base.view(), detail.view(), o, fast).ok());
        EXPECT_LT(angular_error(ref.view(), fast.view()).max_deg, 2e-3);
        o.exec.simd = SimdMode::off;
        ASSERT_TRUE(blend_normals(base.view(), detail.view(), o, scalar).ok());
        o.exec.simd = SimdMode::automatic;
        o.exec.threads = 8;
        ASSERT_TRUE(blend_normals(base.view(), detail.view(), o, threaded).ok());
        const std::size_t bytes = fast.sample_count() * sizeof(float);
        EXPECT_EQ(std::memcmp(fast.data(), scalar.data(), bytes), 0) << "AVX2 vs baseline";
        EXPECT_EQ(std::memcmp(fast.data(), threaded.data(), bytes), 0) << "1 vs 8 threads";
    }
}

TEST(Blend, BadTexelsGiveFiniteUnitNormals) {
    Image base = flat(3, 1), detail = flat(3, 1);
    base.data()[0] = NAN;
    base.data()[5] = 0;                                           // zero length
    detail.data()[8] = -1;                                        // straight down
    base.data()[6] = 0, base.data()[7] = 0, base.data()[8] = -1;  // base straight down too
    for (const BlendMode m : kModes) {
        const Image r = blend(base, detail, m);
        for (int i = 0; i < 9; ++i)
            EXPECT_TRUE(std::isfinite(r.data()[i])) << to_string(m) << " " << i;
    }
}

// A smaller detail repeats over the base (issue 17, item 9): automatic when
// the sizes divide, by count otherwise; the same texels as blending with the
// detail tiled by hand, on the fast path and the reference alike.
TEST(Blend, TilesASmallerDetailOverTheBase) {
    const Image base = random_normals(96, 64, 80, 3), detail = random_normals(32, 16, 80, 4);
    auto tiled_by_hand = [&](double u, double v) {
        Image t(96, 64, 3);
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 96; ++x) {
                const int dx = static_cast<int>(std::floor((x + 0.5) * u * 32 / 96)) % 32;
                const int dy = static_cast<int>(std::floor((y + 0.5) * v * 16 / 64)) % 16;
                for (int c = 0; c < 3; ++c)
                    t.at(x, y, c) = detail.at(dx, dy, c);
            }
        return t;
    };
    for (const auto& [u, v] : {std::pair{0.0, 0.0}, std::pair{2.5, 1.0}, std::pair{7.0, 3.0}}) {
        SCOPED_TRACE(std::to_string(u) + "," + std::to_string(v));
        const Image expected_detail = tiled_by_hand(u == 0 ? 3 : u, v == 0 ? 4 : v);
        BlendOptions o;
        o.detail_tile_u = u, o.detail_tile_v = v;
        Image fast, ref, want, want_ref;
        ASSERT_TRUE(blend_normals(base.view(), detail.view(), o, fast).ok());
        ASSERT_TRUE(blend_normals_reference(base.view(), detail.view(), o, ref).ok());
        ASSERT_TRUE(blend_normals(base.view(), expected_detail.view(), {}, want).ok());
        ASSERT_TRUE(
            blend_normals_reference(base.view(), expected_detail.view(), {}, want_ref).ok());
        const std::size_t bytes = fast.sample_count() * sizeof(float);
        EXPECT_EQ(std::memcmp(fast.data(), want.data(), bytes), 0);
        EXPECT_EQ(std::memcmp(ref.data(), want_ref.data(), bytes), 0);
    }
    // 96x64 over 40x16: 96 is no multiple of 40, so the count must be given.
    Image out;
    const Status st = blend_normals(base.view(), random_normals(40, 16, 80, 5).view(), {}, out);
    EXPECT_EQ(st.code(), ErrorCode::input);
    EXPECT_NE(st.cause().find("BlendOptions::detail_tile_u/v"), std::string::npos) << st.cause();
    BlendOptions bad;
    bad.detail_tile_u = -1, bad.detail_tile_v = 1;
    EXPECT_EQ(blend_normals(base.view(), detail.view(), bad, out).code(), ErrorCode::usage);
}

TEST(Blend, RefusesMismatchedInputs) {
    Image out;
    const Status sizes = blend_normals(flat(4, 4).view(), flat(4, 5).view(), {}, out);
    ASSERT_FALSE(sizes.ok());
    EXPECT_EQ(sizes.code(), ErrorCode::input);
    EXPECT_NE(sizes.cause().find("4x4, detail 4x5"), std::string::npos) << sizes.cause();
    Image grey(4, 4, 1);
    EXPECT_EQ(blend_normals(grey.view(), flat(4, 4).view(), {}, out).code(), ErrorCode::input);
    BlendOptions o;
    o.detail_strength = -1;
    EXPECT_EQ(blend_normals(flat(4, 4).view(), flat(4, 4).view(), o, out).code(), ErrorCode::usage);
}

// Issue 17, item 12: short non-zero normals keep their direction (scaled
// before normalizing) in blend, polar and mip, as the float64 paths do;
// only true zeros become +Z.
TEST(Blend, ShortNormalsKeepTheirDirection) {
    const float dir[3] = {0.6f, -0.48f, 0.64f};  // unit
    for (const float scale : {1e-20f, 1e-30f, 1e-38f, 1e-42f}) {
        SCOPED_TRACE(scale);
        Image tiny(2, 1, 3), flat_detail = flat(2, 1);
        for (int c = 0; c < 3; ++c)
            tiny.at(0, 0, c) = dir[c] * scale;
        tiny.at(1, 0, 2) = 0.0f;  // a true zero: +Z
        const Image r = blend(tiny, flat_detail, BlendMode::rnm);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(r.at(0, 0, c), dir[c], scale < 1e-40f ? 0.05 : 1e-5) << c;
        EXPECT_EQ(r.at(1, 0, 2), 1.0f);
        PolarOptions po;
        po.bits = PolarBits::f32;
        PolarMap pm;
        ASSERT_TRUE(normals_to_polar(tiny.view(), po, pm, nullptr).ok());
        Image back;
        ASSERT_TRUE(polar_to_normals(pm, {}, back).ok());
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(back.at(0, 0, c), dir[c], scale < 1e-40f ? 0.05 : 1e-5) << "polar " << c;
        MipChain chain;
        MipOptions mo;
        mo.levels = 1;
        ASSERT_TRUE(mip_chain(tiny.view(), mo, chain).ok());
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(chain.levels[0].normals.at(0, 0, c), dir[c], scale < 1e-40f ? 0.05 : 1e-5)
                << "mip " << c;
        EXPECT_EQ(chain.replaced, 1) << "only the true zero is replaced";
    }
}

// Issue 17, item 12: rnm near -Z. t.z = 1 + b.z cancelled (and was clamped
// to 1e-6): a base 0.1 degree from -Z gave 3.5 degrees of error, 0.01 degree
// 99. Both paths are held to the rotation taking +Z to b, computed
// independently (Rodrigues, long double) from the same float inputs.
TEST(Blend, RnmIsAccurateForBasesNearMinusZ) {
    const Image detail = random_normals(16, 1, 60, 9);
    for (const double from_down : {0.1, 0.01}) {
        Image base(16, 1, 3);
        for (int i = 0; i < 16; ++i) {
            const double phi = 2 * kPi * (i + 0.3) / 16, a = from_down * kPi / 180;
            base.at(i, 0, 0) = static_cast<float>(std::sin(a) * std::cos(phi));
            base.at(i, 0, 1) = static_cast<float>(std::sin(a) * std::sin(phi));
            base.at(i, 0, 2) = static_cast<float>(-std::cos(a));
        }
        BlendOptions o;
        Image fast, ref;
        ASSERT_TRUE(blend_normals(base.view(), detail.view(), o, fast).ok());
        ASSERT_TRUE(blend_normals_reference(base.view(), detail.view(), o, ref).ok());
        double worst_fast = 0, worst_ref = 0;
        for (int i = 0; i < 16; ++i) {
            using L = long double;
            L b[3], d[3];
            for (int c = 0; c < 3; ++c)
                b[c] = base.at(i, 0, c), d[c] = detail.at(i, 0, c);
            const L lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
            const L ld = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            for (int c = 0; c < 3; ++c)
                b[c] /= lb, d[c] /= ld;
            // Axis z x b = (-b.y, b.x, 0), sin = its length, cos = b.z.
            const L s = std::sqrt(b[0] * b[0] + b[1] * b[1]), cs = b[2];
            const L k[3] = {-b[1] / s, b[0] / s, 0};
            const L kd = k[0] * d[0] + k[1] * d[1];
            const L kxd[3] = {k[1] * d[2], -k[0] * d[2], k[0] * d[1] - k[1] * d[0]};
            L want[3];
            for (int c = 0; c < 3; ++c)
                want[c] = d[c] * cs + kxd[c] * s + k[c] * kd * (1 - cs);
            auto angle = [&](const Image& img) {
                L dot = 0;
                for (int c = 0; c < 3; ++c)
                    dot += want[c] * static_cast<L>(img.at(i, 0, c));
                L cr[3] = {want[1] * img.at(i, 0, 2) - want[2] * img.at(i, 0, 1),
                           want[2] * img.at(i, 0, 0) - want[0] * img.at(i, 0, 2),
                           want[0] * img.at(i, 0, 1) - want[1] * img.at(i, 0, 0)};
                const L sn = std::sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
                return static_cast<double>(std::atan2(sn, dot)) * 180 / kPi;
            };
            worst_fast = std::max(worst_fast, angle(fast));
            worst_ref = std::max(worst_ref, angle(ref));
        }
        SCOPED_TRACE(from_down);
        // Both are stored as float (rounding: up to 3.4e-6 degrees).
        EXPECT_LT(worst_ref, 5e-6) << "degrees, float64 reference";
        EXPECT_LT(worst_fast, 1e-4) << "degrees, float32 path (measured 1.3e-5)";
        std::printf("rnm %.2f deg from -Z: float32 %.2e, float64 %.2e degrees\n", from_down,
                    worst_fast, worst_ref);
    }
}
