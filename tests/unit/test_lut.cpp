// Tier 1: sin/cos tables against direct evaluation over the whole domain.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "bumpkit/bumpkit.hpp"

using namespace bumpkit;

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
}

TEST(Lut, SizesMustBePowersOfTwoInRange) {
    for (int bad : {0, 1, 2, 3, 1000, 4097, kMaxLutSize * 2}) {
        auto t = SinCosTable::make(bad);
        EXPECT_FALSE(t.ok()) << bad;
        EXPECT_EQ(t.status().code(), ErrorCode::usage);
    }
    for (int good : {4, 256, 4096, 65536, kMaxLutSize})
        EXPECT_TRUE(SinCosTable::make(good).ok()) << good;
}

TEST(Lut, QuadrantPointsAreExactAndGuardRepeatsEntryZero) {
    const SinCosTable t = SinCosTable::make(1024).value();
    const float* s = t.sin_data();
    const float* c = t.cos_data();
    EXPECT_EQ(s[0], 0.0f);
    EXPECT_EQ(c[0], 1.0f);
    EXPECT_EQ(s[256], 1.0f);
    EXPECT_EQ(c[256], -0.0f);
    EXPECT_EQ(s[512], 0.0f);
    EXPECT_EQ(c[512], -1.0f);
    EXPECT_EQ(s[768], -1.0f);
    EXPECT_EQ(c[768], 0.0f);
    EXPECT_EQ(s[1024], s[0]);
    EXPECT_EQ(c[1024], c[0]);
    // Every entry is within half a float ulp (of 1) of the exact value.
    for (int i = 0; i < 1024; ++i) {
        EXPECT_NEAR(s[i], std::sin(kTwoPi * i / 1024), 6e-8) << i;
        EXPECT_NEAR(c[i], std::cos(kTwoPi * i / 1024), 6e-8) << i;
    }
}

TEST(Lut, ErrorWithinStatedBoundOverTheWholeDomain) {
    // Dense sweep: 64 samples per table cell, plus both ends of every cell.
    for (int size : {16, 256, 4096}) {
        const SinCosTable t = SinCosTable::make(size).value();
        for (LutInterp interp : {LutInterp::nearest, LutInterp::linear}) {
            double worst = 0;
            const Turn cell = Turn{1} << (32 - t.log2_size());
            for (std::uint64_t k = 0; k < std::uint64_t{64} * static_cast<std::uint64_t>(size);
                 ++k) {
                const auto turn = static_cast<Turn>(k * (cell / 64) + (k % 3));
                float s, c;
                t.sincos(turn, interp, s, c);
                const double a = radians_from_turn(turn);
                worst = std::max({worst, std::abs(static_cast<double>(s) - std::sin(a)),
                                  std::abs(static_cast<double>(c) - std::cos(a))});
            }
            EXPECT_LE(worst, t.error_bound(interp)) << size << " " << to_string(interp);
            EXPECT_GE(worst, 0.5 * t.error_bound(interp))
                << "bound is loose: " << size;  // it is tight
        }
    }
}

TEST(Lut, NearestKeepsUnitLengthLinearDoesNot) {
    const SinCosTable t = SinCosTable::make(64).value();
    double nearest = 0, linear = 0;
    for (Turn turn = 0; turn < 0xfff00000u; turn += 0x00100003u) {
        float s, c;
        auto length_error = [](float fs, float fc) {
            const double ds = fs, dc = fc;
            return std::abs(ds * ds + dc * dc - 1);
        };
        t.sincos(turn, LutInterp::nearest, s, c);
        nearest = std::max(nearest, length_error(s, c));
        t.sincos(turn, LutInterp::linear, s, c);
        linear = std::max(linear, length_error(s, c));
    }
    EXPECT_LT(nearest, 2e-7);
    EXPECT_GT(linear, 1e-3);  // chords are shorter than the arc
}

TEST(Lut, AngleDifferencesWrapAsIntegerSubtraction) {
    // b_L - b_N across the seam: 170 deg - (-170 deg) = 340 deg = -20 deg.
    const Turn a = turn_from_radians(170 * kTwoPi / 360),
               b = turn_from_radians(-170 * kTwoPi / 360);
    EXPECT_NEAR(radians_from_turn(static_cast<Turn>(a - b)), 340 * kTwoPi / 360, 1e-9);
    EXPECT_EQ(turn_from_radians(kTwoPi), Turn{0});
    EXPECT_EQ(turn_from_radians(-kTwoPi / 4), Turn{3} << 30);
}

TEST(Lut, BinSerializationIsBitExact) {
    for (int size : {4, 256, 65536}) {
        const SinCosTable t = SinCosTable::make(size).value();
        const std::string bytes = serialize_lut(t, LutInterp::linear, LutFormat::bin);
        EXPECT_EQ(bytes.size(), 20 + 8 * (static_cast<std::size_t>(size) + 1));
        auto back = parse_lut_bin(bytes);
        ASSERT_TRUE(back.ok()) << back.status().message();
        EXPECT_EQ(std::memcmp(back.value().sin_data(), t.sin_data(),
                              4 * (static_cast<std::size_t>(size) + 1)),
                  0);
        std::string tampered = bytes;
        tampered[30] = static_cast<char>(tampered[30] ^ 1);
        EXPECT_FALSE(parse_lut_bin(tampered).ok());
        EXPECT_FALSE(parse_lut_bin(bytes.substr(0, bytes.size() - 1)).ok());
    }
    EXPECT_FALSE(parse_lut_bin("not a table").ok());
}

TEST(Lut, TextFormatsHoldTheSameBits) {
    const SinCosTable t = SinCosTable::make(64).value();
    for (LutFormat f : {LutFormat::c, LutFormat::json}) {
        const std::string text = serialize_lut(t, LutInterp::nearest, f);
        // Collect every number after the first '[' or '{' of an array body.
        std::vector<float> values;
        for (std::size_t pos = text.find(f == LutFormat::c ? "] = {" : "\"sin\": [");
             pos != std::string::npos;) {
            pos = text.find_first_of("{[", pos) + 1;
            const std::size_t end = text.find_first_of("}]", pos);
            const char* p = text.c_str() + pos;
            char* q = nullptr;
            for (float v = std::strtof(p, &q);
                 q != p && static_cast<std::size_t>(q - text.c_str()) <= end;
                 v = std::strtof(p, &q)) {
                values.push_back(v);
                p = q;
                while (*p == ',' || *p == ' ' || *p == '\n')
                    ++p;
            }
            pos = text.find(f == LutFormat::c ? "] = {" : "\"cos\": [", end);
        }
        ASSERT_EQ(values.size(), 2u * 65) << to_string(f);
        EXPECT_EQ(std::memcmp(values.data(), t.sin_data(), 65 * 4), 0) << to_string(f);
        EXPECT_EQ(std::memcmp(values.data() + 65, t.cos_data(), 65 * 4), 0) << to_string(f);
    }
}

TEST(Lut, ShadingErrorStudyMatchesTheNumpyFigures) {
    // The numpy study: nearest K=256 about 6 8-bit levels (diffuse),
    // linear K=4096 within 0.13 levels even for n = 512.
    const auto n256 =
        measure_lut_shading_error(SinCosTable::make(256).value(), LutInterp::nearest, 512.0, 50000);
    RecordProperty("nearest256_diffuse", std::to_string(n256.diffuse_levels));
    EXPECT_GT(n256.diffuse_levels, 4.0);
    EXPECT_LT(n256.diffuse_levels, 8.0);
    const auto l4096 =
        measure_lut_shading_error(SinCosTable::make(4096).value(), LutInterp::linear, 512.0, 50000);
    RecordProperty("linear4096_spec512", std::to_string(l4096.specular_levels));
    EXPECT_LT(l4096.specular_levels, 0.13);
    EXPECT_LT(n256.unit_length_error, 2e-7);  // nearest: one index for sin and cos
}
