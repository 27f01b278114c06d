// Tier 1: polar maps: known angles, the fast path held to the float64
// reference, storage error against the measured figures, extremes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "bumpkit/bumpkit.hpp"

using namespace bumpkit;

namespace {

constexpr double kPi = 3.14159265358979323846;

Image normals_from(const std::vector<std::array<float, 3>>& v) {
    Image img(static_cast<int>(v.size()), 1, 3);
    for (std::size_t i = 0; i < v.size(); ++i)
        for (int c = 0; c < 3; ++c)
            img.at(static_cast<int>(i), 0, c) = v[i][static_cast<std::size_t>(c)];
    return img;
}

// Deterministic normals uniform on the cap within `max_deg` of +Z.
Image cap(int n, double max_deg, std::uint64_t seed = 7) {
    Image img(n, 1, 3);
    std::uint64_t s = seed;
    auto next = [&] {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<double>(s >> 11) / 9007199254740992.0;
    };
    const double zmin = std::cos(max_deg * kPi / 180);
    for (int i = 0; i < n; ++i) {
        const double z = zmin + (1 - zmin) * next(), phi = 2 * kPi * next(),
                     r = std::sqrt(1 - z * z);
        img.at(i, 0, 0) = static_cast<float>(r * std::cos(phi));
        img.at(i, 0, 1) = static_cast<float>(r * std::sin(phi));
        img.at(i, 0, 2) = static_cast<float>(z);
    }
    return img;
}

PolarMap convert(const Image& n, PolarBits bits, BRange range, PolarReport* r = nullptr,
                 SimdMode simd = SimdMode::automatic, int threads = 0) {
    PolarOptions o;
    o.bits = bits;
    o.b_range = range;
    o.exec.simd = simd;
    o.exec.threads = threads;
    PolarMap m;
    EXPECT_TRUE(normals_to_polar(n.view(), o, m, r).ok());
    return m;
}

std::vector<PolarBits> quantized_bits() {
    return {PolarBits::b8, PolarBits::b10, PolarBits::b12, PolarBits::b16};
}

}  // namespace

TEST(Polar, KnownAngles) {
    const Image n = normals_from(
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {-1, 0, 0}, {0, 0, -1}, {0, 0, 2}});
    const PolarMap m = convert(n, PolarBits::f32, BRange::full);
    const double expect[][2] = {{0, 0},        {0, kPi / 2}, {kPi / 2, 0}, {-kPi / 2, 0},
                                {0, -kPi / 2}, {0, kPi},     {0, 0}};
    for (int i = 0; i < n.width(); ++i) {
        EXPECT_NEAR(m.angles.at(i, 0, 0), expect[i][0], 1e-6) << i;
        EXPECT_NEAR(std::abs(m.angles.at(i, 0, 1)), std::abs(expect[i][1]), 1e-6) << i;
    }
    // Quantized: +Z is code 2^(bits-1) for both angles (index 0).
    const PolarMap q = convert(n, PolarBits::b8, BRange::half);
    EXPECT_EQ(q.angles.at(0, 0, 0), 128.0f);
    EXPECT_EQ(q.angles.at(0, 0, 1), 128.0f);
}

TEST(Polar, FastPathWithinOneCodeOfReference) {
    Image n = cap(20000, 89.0);
    // Add the whole sphere too (Nz < 0), for the 360 range.
    Image sphere = cap(20000, 180.0, 11);
    for (PolarBits bits : quantized_bits())
        for (BRange range : {BRange::half, BRange::full}) {
            const Image& in = range == BRange::full ? sphere : n;
            const PolarMap fast = convert(in, bits, range);
            PolarOptions o;
            o.bits = bits;
            o.b_range = range;
            PolarMap ref;
            ASSERT_TRUE(normals_to_polar_reference(in.view(), o, ref).ok());
            const float period = static_cast<float>(1 << fast.layout.code_bits());
            float worst = 0;
            for (std::size_t i = 0; i < fast.angles.sample_count(); ++i) {
                float d = std::abs(fast.angles.data()[i] - ref.angles.data()[i]);
                if (range == BRange::full && i % 2 == 1) d = std::min(d, period - d);  // b wraps
                worst = std::max(worst, d);
            }
            EXPECT_LE(worst, 1.0f) << to_string(bits) << " " << to_string(range);
        }
    const PolarMap f = convert(sphere, PolarBits::f32, BRange::full);
    PolarOptions o;
    o.bits = PolarBits::f32;
    PolarMap ref;
    ASSERT_TRUE(normals_to_polar_reference(sphere.view(), o, ref).ok());
    for (std::size_t i = 0; i < f.angles.sample_count(); ++i) {
        const double d = std::abs(static_cast<double>(f.angles.data()[i]) -
                                  static_cast<double>(ref.angles.data()[i]));
        ASSERT_LT(std::min(d, 2 * kPi - d), 1e-6) << i;
    }
}

TEST(Polar, StorageErrorMeetsTheMeasuredFigures) {
    // Max angular error for normals within 60 degrees of +Z. The numpy study
    // measured 0.5 / 0.8 (8 bits, b over 180 / 360), 0.03 / 0.05 (12),
    // 0.002 / 0.003 (16); the cell half-diagonals are 0.497 / 0.786,
    // 0.0311 / 0.0491, 0.00194 / 0.00307.
    const Image n = cap(100000, 60.0);
    struct Case {
        PolarBits bits;
        double half, full;
    } cases[] = {{PolarBits::b8, 0.4972, 0.7861},
                 {PolarBits::b10, 0.1243, 0.1966},
                 {PolarBits::b12, 0.0311, 0.0492},
                 {PolarBits::b16, 0.00195, 0.00308},
                 {PolarBits::f32, 1e-4, 1e-4}};
    for (const Case& c : cases) {
        PolarReport half, full;
        convert(n, c.bits, BRange::half, &half);
        convert(n, c.bits, BRange::full, &full);
        RecordProperty(std::string("max_deg_") + std::string(to_string(c.bits)),
                       std::to_string(half.max_deg) + " / " + std::to_string(full.max_deg));
        EXPECT_LE(half.max_deg, c.half) << to_string(c.bits);
        EXPECT_LE(full.max_deg, c.full) << to_string(c.bits);
        EXPECT_LE(half.mean_deg, half.p99_deg);
        EXPECT_LE(half.p99_deg, half.max_deg);
    }
}

TEST(Polar, PolarBeatsOctahedralAndRgbAtEightBits) {
    // Same bits, same normals: octahedral 8+8 about 0.95 deg, RGB8 0.38 deg.
    const Image n = cap(100000, 60.0);
    double octa = 0, rgb = 0;
    for (int i = 0; i < n.width(); ++i) {
        const double v[3] = {n.at(i, 0, 0), n.at(i, 0, 1), n.at(i, 0, 2)};
        double u, w, d[3];
        octahedral_encode(v, u, w);
        auto q = [](double x) { return decode_unorm(encode_unorm_reference(x, 255), 255); };
        octahedral_decode(q(u), q(w), d);
        octa = std::max(octa, angle_between_deg(v, d));
        const double r[3] = {q(v[0]), q(v[1]), q(v[2])};
        rgb = std::max(rgb, angle_between_deg(v, r));
    }
    PolarReport p;
    convert(n, PolarBits::b8, BRange::half, &p);
    EXPECT_GT(octa, 0.9);
    EXPECT_LT(octa, 1.0);
    EXPECT_GT(rgb, 0.35);
    EXPECT_LT(rgb, 0.4);
    EXPECT_LT(p.max_deg, octa);  // polar 8+8 beats octahedral 8+8
}

TEST(Polar, Extremes) {
    const float nan = std::nanf(""), inf = INFINITY;
    const Image n = normals_from({{0, 1, 0},            // north pole
                                  {0, -1, 0},           // south pole
                                  {1, 0, 0},            // horizon, Nz = 0
                                  {-1, 0, -0.0f},       // horizon, Nz = -0
                                  {0.3f, 0.2f, -0.9f},  // below the horizon
                                  {0, 0, 0.5f},         // short
                                  {0, 0, 2},            // long
                                  {0, 0, 0},            // zero
                                  {nan, 0, 1},          // NaN
                                  {inf, 0, 1},          // Inf
                                  {-1e-7f, 0, -1},      // b just below +pi (the seam)
                                  {1e-7f, 0, -1}});     // b just above -pi
    for (PolarBits bits : {PolarBits::b8, PolarBits::b12, PolarBits::b16, PolarBits::f32})
        for (BRange range : {BRange::half, BRange::full}) {
            PolarReport r;
            const PolarMap m = convert(n, bits, range, &r);
            const float limit =
                bits == PolarBits::f32 ? 4.0f : static_cast<float>((1 << m.layout.code_bits()) - 1);
            for (std::size_t i = 0; i < m.angles.sample_count(); ++i) {
                const float v = m.angles.data()[i];
                ASSERT_TRUE(std::isfinite(v)) << i;
                if (bits != PolarBits::f32) {
                    ASSERT_GE(v, 0.0f);
                    ASSERT_LE(v, limit);  // a valid table code, never outside the table
                    ASSERT_EQ(v, std::floor(v));
                }
            }
            EXPECT_EQ(r.zero, 1);
            EXPECT_EQ(r.nonfinite, 2);
            EXPECT_EQ(r.below_horizon, 3);
            // Fallback +Z for zero and NaN/Inf texels.
            Image back;
            ASSERT_TRUE(polar_to_normals(m, {}, back).ok());
            for (int i : {7, 8, 9})
                EXPECT_NEAR(back.at(i, 0, 2), 1.0f, 1e-6f) << i;
            // Decoded normals are unit length and finite everywhere.
            for (int i = 0; i < back.width(); ++i) {
                const double l = std::hypot(back.at(i, 0, 0), back.at(i, 0, 1), back.at(i, 0, 2));
                ASSERT_NEAR(l, 1.0, 1e-6) << i;
            }
            if (m.layout.b_range == BRange::full) {
                // The seam: both sides decode next to -Z.
                EXPECT_LT(back.at(10, 0, 2), -0.9999f);
                EXPECT_LT(back.at(11, 0, 2), -0.9999f);
                EXPECT_EQ(r.clamped, 0);
            } else {
                EXPECT_EQ(r.clamped, 3);  // moved to the horizon, not mirrored
                // At the horizon, within the one step the code range stops short of +pi/2.
                const double step = kPi / std::ldexp(1.0, m.layout.code_bits());
                EXPECT_GE(back.at(4, 0, 2), 0.0f);
                EXPECT_LE(back.at(4, 0, 2), step + 1e-6);
                EXPECT_GT(back.at(4, 0, 0), 0.0f);  // the side it leaned to
            }
            // Poles keep their latitude within a step.
            EXPECT_GT(back.at(0, 0, 1), 0.999f);
            EXPECT_LT(back.at(1, 0, 1), -0.999f);
        }
}

TEST(Polar, AutomaticRangeFollowsTheMap) {
    PolarReport r;
    EXPECT_EQ(convert(cap(100, 80.0), PolarBits::b8, BRange::automatic, &r).layout.b_range,
              BRange::half);
    EXPECT_EQ(r.b_range, BRange::half);
    EXPECT_EQ(convert(cap(100, 150.0), PolarBits::b8, BRange::automatic, &r).layout.b_range,
              BRange::full);
    EXPECT_EQ(r.b_range, BRange::full);
}

TEST(Polar, RoundTripThroughTheTableIsExactForStoredCodes) {
    const Image n = cap(5000, 85.0);
    for (PolarBits bits : quantized_bits())
        for (BRange range : {BRange::half, BRange::full}) {
            PolarReport r;
            const PolarMap m = convert(n, bits, range, &r);
            Image back;
            ASSERT_TRUE(polar_to_normals(m, {}, back).ok());
            const AngularError e = angular_error(n.view(), back.view());
            // The table decode agrees with the report's float64 decode.
            EXPECT_NEAR(e.max_deg, r.max_deg, 1e-4 + r.max_deg * 1e-3) << to_string(bits);
        }
}

TEST(Polar, IdenticalForEveryThreadCountAndSimdSetting) {
    const Image n = cap(70000, 170.0);
    for (PolarBits bits : {PolarBits::b8, PolarBits::b16, PolarBits::f32}) {
        const PolarMap base = convert(n, bits, BRange::full, nullptr, SimdMode::off, 1);
        for (SimdMode simd : {SimdMode::automatic, SimdMode::off})
            for (int threads : {1, 2, 5}) {
                const PolarMap m = convert(n, bits, BRange::full, nullptr, simd, threads);
                EXPECT_EQ(std::memcmp(m.angles.data(), base.angles.data(),
                                      base.angles.sample_count() * 4),
                          0)
                    << to_string(bits) << " " << threads;
            }
    }
}

TEST(Polar, MetadataRoundTripAndRefusals) {
    for (PolarBits bits :
         {PolarBits::b8, PolarBits::b10, PolarBits::b12, PolarBits::b16, PolarBits::f32}) {
        PolarLayout l;
        l.bits = bits;
        l.b_range = bits == PolarBits::f32 ? BRange::full : BRange::half;
        l.source_y = YConvention::down;
        auto back = PolarLayout::from_metadata(l.metadata());
        ASSERT_TRUE(back.ok()) << back.status().message();
        EXPECT_EQ(back.value().bits, bits);
        EXPECT_EQ(back.value().b_range, l.b_range);
        EXPECT_EQ(back.value().source_y, YConvention::down);
    }
    auto with = [](const std::string& key, const std::string& value) {
        PolarLayout l;
        auto md = l.metadata();
        for (auto& [k, v] : md)
            if (k == key) v = value;
        return PolarLayout::from_metadata(md);
    };
    EXPECT_FALSE(with("bumpkit:polar:bits", "9").ok());
    EXPECT_FALSE(with("bumpkit:polar:table_size", "1000").ok());
    EXPECT_FALSE(with("bumpkit:polar:version", "2").ok());
    EXPECT_FALSE(with("bumpkit:polar:b_range", "auto").ok());
    EXPECT_FALSE(with("bumpkit:polar:parameterization", "a=asin(Ny) b=atan(Nx/Nz)").ok());
    EXPECT_FALSE(with("bumpkit:polar:frame", "y-down").ok());
    EXPECT_FALSE(with("bumpkit:polar:source_y", "").ok());
    EXPECT_FALSE(PolarLayout::from_metadata({}).ok());
    EXPECT_EQ((PolarLayout{PolarBits::b8, BRange::half, YConvention::up}.table_size()), 512);
    EXPECT_EQ((PolarLayout{PolarBits::b16, BRange::full, YConvention::up}.table_size()), 131072);
}

TEST(Polar, StoredCodesAreCheckedOnRead) {
    PolarLayout l;
    l.bits = PolarBits::b10;
    Image stored(4, 1, 2, 0.0f);
    stored.at(3, 0, 1) = 2000.0f / 65535.0f;  // code 2000 > 1023
    EXPECT_FALSE(polar_from_stored(stored, PixelType::u16, l.metadata()).ok());
    stored.at(3, 0, 1) = 1000.0f / 65535.0f;
    auto ok = polar_from_stored(stored, PixelType::u16, l.metadata());
    ASSERT_TRUE(ok.ok());
    EXPECT_EQ(ok.value().angles.at(3, 0, 1), 1000.0f);
    EXPECT_FALSE(
        polar_from_stored(stored, PixelType::u8, l.metadata()).ok());  // 8-bit cannot hold 10
    EXPECT_FALSE(polar_from_stored(Image(4, 1, 3), PixelType::u16, l.metadata()).ok());
}

TEST(Polar, DecodeNormalsReconstructsZ) {
    Image xy(2, 1, 2);
    xy.at(0, 0, 0) = 0.5f;  // unorm 0.5 -> x = 0
    xy.at(0, 0, 1) = 0.5f;
    xy.at(1, 0, 0) = 1.0f;  // x = 1, y = 1: outside the disc -> z = 0, not NaN
    xy.at(1, 0, 1) = 1.0f;
    Image out;
    // Two channels rebuild Z with or without the option (issue 17, item 1);
    // one channel is a height map, not a normal map.
    EXPECT_EQ(decode_normals(Image(2, 1, 1).view(), PixelType::u8, {}, out).code(),
              ErrorCode::usage);
    Image plain;
    ASSERT_TRUE(decode_normals(xy.view(), PixelType::u8, {}, plain).ok());
    NormalDecodeOptions o;
    o.reconstruct_z = true;
    ASSERT_TRUE(decode_normals(xy.view(), PixelType::u8, o, out).ok());
    EXPECT_EQ(plain.at(1, 0, 2), out.at(1, 0, 2));
    EXPECT_FLOAT_EQ(out.at(0, 0, 2), 1.0f);
    EXPECT_EQ(out.at(1, 0, 2), 0.0f);
    o.y = YConvention::down;
    ASSERT_TRUE(decode_normals(xy.view(), PixelType::u8, o, out).ok());
    EXPECT_EQ(out.at(1, 0, 1), -1.0f);
}

// Issue 17, item 12: the edges of the code range (docs/accuracy.md). With b
// over 180 degrees the largest b index is one step short of +pi/2, so a
// normal at the +X horizon is stored one step off in b, and its a rounds by
// up to half a step: sqrt(1 + 1/4) = 1.118 steps, not "at most one" (the
// north pole: a one step short, b's rounding shrinks with cos a). Measured
// on a fine grid around both edges, in steps.
TEST(Polar, EdgesOfTheCodeRangeCostAtMostSqrt5Over2Steps) {
    for (const PolarBits bits : {PolarBits::b8, PolarBits::b12, PolarBits::b16}) {
        SCOPED_TRACE(to_string(bits));
        const int code_bits = bits == PolarBits::b8 ? 8 : bits == PolarBits::b12 ? 12 : 16;
        const double step = kPi / std::ldexp(1.0, code_bits);
        std::vector<std::array<float, 3>> v;
        const int n = 48;
        for (int i = 0; i <= n; ++i)
            for (int j = 0; j <= n; ++j) {
                // Around the +X horizon: b in [pi/2 - 1.5 step, pi/2], a in +-1.5 steps.
                const double b = kPi / 2 - 1.5 * step * i / n, a = 1.5 * step * (2.0 * j / n - 1);
                v.push_back({static_cast<float>(std::cos(a) * std::sin(b)),
                             static_cast<float>(std::sin(a)),
                             static_cast<float>(std::max(0.0, std::cos(a) * std::cos(b)))});
                // Around the north pole: a in [pi/2 - 1.5 step, pi/2], b over the range.
                const double a2 = kPi / 2 - 1.5 * step * i / n, b2 = kPi * (j / double(n) - 0.5);
                v.push_back({static_cast<float>(std::cos(a2) * std::sin(b2)),
                             static_cast<float>(std::sin(a2)),
                             static_cast<float>(std::cos(a2) * std::cos(b2))});
            }
        const Image in = normals_from(v);
        const PolarMap m = convert(in, bits, BRange::half, nullptr);
        Image back;
        ASSERT_TRUE(polar_to_normals(m, {}, back).ok());
        double worst[2] = {0, 0};
        for (int i = 0; i < in.width(); ++i) {
            double d = 0, l1 = 0, l2 = 0;
            for (int c = 0; c < 3; ++c) {
                const double p = in.at(i, 0, c), q = back.at(i, 0, c);
                d += p * q;
                l1 += p * p;
                l2 += q * q;
            }
            const double angle = std::acos(std::clamp(d / std::sqrt(l1 * l2), -1.0, 1.0)) / step;
            worst[i % 2] = std::max(worst[i % 2], angle);
        }
        std::printf("%s: horizon edge %.4f steps, north pole %.4f steps\n", to_string(bits).data(),
                    worst[0], worst[1]);
        const double bound = std::sqrt(5.0) / 2 * 1.002;  // + float decode rounding
        EXPECT_LE(worst[0], bound);
        EXPECT_LE(worst[1], bound);
        EXPECT_GT(worst[0], 1.1) << "the bound is reached (more than one step)";
    }
}
