// Tier 1: the shared conventions (conventions.hpp, enum_names.hpp, status.hpp).
#include <gtest/gtest.h>

#include "bumpkit/bumpkit.hpp"

using namespace bumpkit;

TEST(Conventions, UnormEncodingRoundsHalvesUp) {
    EXPECT_EQ(encode_unorm_reference(-1.0, 255), 0u);
    EXPECT_EQ(encode_unorm_reference(1.0, 255), 255u);
    EXPECT_EQ(encode_unorm_reference(0.0, 255), 128u);  // 127.5 rounds up
    EXPECT_EQ(encode_unorm_reference(0.0, 65535), 32768u);
    EXPECT_EQ(encode_unorm_reference(1.0, 65535), 65535u);
    // Rounded, not truncated: 0.9 -> (0.95 * 255 = 242.25) -> 242; 0.91 -> 243.525 -> 244.
    EXPECT_EQ(encode_unorm_reference(0.9, 255), 242u);
    EXPECT_EQ(encode_unorm_reference(0.91, 255), 244u);
    EXPECT_EQ(encode_unorm_reference(2.0, 255), 255u);  // clamped
    EXPECT_EQ(encode_unorm_reference(-2.0, 255), 0u);
}

TEST(Conventions, DecodeInvertsEncodeWithinHalfACode) {
    for (int max : {255, 65535})
        for (double n = -1.0; n <= 1.0; n += 0.001) {
            const double back = decode_unorm(encode_unorm_reference(n, max), max);
            EXPECT_LE(std::abs(back - n), 1.0 / max + 1e-12) << n;
        }
}

TEST(Conventions, AngleBetweenIsAccurateForTinyAngles) {
    const double a[3] = {0, 0, 1};
    const double b[3] = {1e-9, 0, 1};
    EXPECT_NEAR(angle_between_deg(a, b), 1e-9 * 180 / 3.14159265358979323846, 1e-18);
    const double c[3] = {0, 2, 0};  // length does not matter
    EXPECT_NEAR(angle_between_deg(a, c), 90.0, 1e-12);
    const double d[3] = {0, 0, -3};
    EXPECT_NEAR(angle_between_deg(a, d), 180.0, 1e-12);
}

template <class E>
void expect_round_trip() {
    for (const auto& [value, name] : EnumNames<E>::table) {
        EXPECT_EQ(to_string(value), name);
        ASSERT_TRUE(parse_enum<E>(name).has_value()) << name;
        EXPECT_EQ(*parse_enum<E>(name), value);
    }
    EXPECT_FALSE(parse_enum<E>("no-such-name").has_value());
    EXPECT_FALSE(parse_enum<E>("").has_value());
}

TEST(Conventions, EveryEnumParsesWhatItPrints) {
    expect_round_trip<GradientKernel>();
    expect_round_trip<EdgeMode>();
    expect_round_trip<HeightChannel>();
    expect_round_trip<YConvention>();
    expect_round_trip<PixelType>();
    expect_round_trip<SimdMode>();
    expect_round_trip<HeightPattern>();
    EXPECT_EQ(enum_choices<EdgeMode>(), "wrap|clamp|mirror");
}

TEST(Status, MessageJoinsNonEmptyParts) {
    EXPECT_TRUE(Status{}.ok());
    const Status s = Status::error(ErrorCode::input, "read", "a.png", "no such file");
    EXPECT_FALSE(s.ok());
    EXPECT_EQ(s.code(), ErrorCode::input);
    EXPECT_EQ(s.message(), "read: a.png: no such file");
    EXPECT_EQ(Status::error(ErrorCode::usage, "x", "", "y").message(), "x: y");
    EXPECT_EQ(s.with_what("from-height").message(), "from-height: a.png: no such file");
    // An error is never reported as success, even if asked with code ok.
    EXPECT_FALSE(Status::error(ErrorCode::ok, "", "", "oops").ok());
}

TEST(Status, ResultCarriesValueOrError) {
    Result<int> good = 7;
    ASSERT_TRUE(good.ok());
    EXPECT_EQ(good.value(), 7);
    EXPECT_TRUE(good.status().ok());
    Result<int> bad = Status::error(ErrorCode::output, "write", "b", "c");
    EXPECT_FALSE(bad.ok());
    EXPECT_EQ(bad.status().code(), ErrorCode::output);
}
