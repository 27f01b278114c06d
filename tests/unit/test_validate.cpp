// Tier 1: bumpkit::validate_normal_map on maps with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bumpkit/bumpkit.hpp"

using namespace bumpkit;

namespace {

// Normals of h = 3 sin(2 pi x / 32) sin(2 pi row / 24) (texel units), in the
// Y-up frame (y = -row), stored for convention `y` (down negates green).
Image analytic_normals(int w, int h, YConvention y) {
    const double kPi = 3.14159265358979323846, a = 2 * kPi / 32, b = 2 * kPi / 24;
    Image img(w, h, 3);
    for (int row = 0; row < h; ++row)
        for (int x = 0; x < w; ++x) {
            const double hx = 3 * a * std::cos(a * x) * std::sin(b * row);
            const double hrow = 3 * b * std::sin(a * x) * std::cos(b * row);
            const double hy_up = -hrow;
            double n[3] = {-hx, -hy_up, 1.0};
            const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            float* p = img.view().row(row) + 3 * x;
            p[0] = static_cast<float>(n[0] / len);
            p[1] = static_cast<float>((y == YConvention::up ? 1 : -1) * n[1] / len);
            p[2] = static_cast<float>(n[2] / len);
        }
    return img;
}

}  // namespace

TEST(Validate, GuessesTheConventionOfAHeightDerivedMap) {
    for (const YConvention y : {YConvention::up, YConvention::down}) {
        const Image n = analytic_normals(96, 72, y);
        auto r = validate_normal_map(n.view(), PixelType::f32);
        ASSERT_TRUE(r.ok()) << r.status().message();
        EXPECT_EQ(r.value().kind, MapKind::unit_normals);
        EXPECT_EQ(r.value().y_guess, y);
        EXPECT_GT(r.value().y_confidence, 0.9)
            << "curl up " << r.value().curl_up << ", down " << r.value().curl_down;
        EXPECT_EQ(r.value().problems(), 0);
    }
}

TEST(Validate, FlatMapGivesNoConfidence) {
    const Image flat(16, 16, 3, 0.0f);
    Image n = flat;
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x)
            n.view().row(y)[3 * x + 2] = 1.0f;
    auto r = validate_normal_map(n.view(), PixelType::f32);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value().y_confidence, 0.0);
}

TEST(Validate, CountsEveryKindOfBadTexel) {
    Image n = analytic_normals(8, 8, YConvention::up);
    auto set = [&](int x, int y, float a, float b, float c) {
        float* p = n.view().row(y) + 3 * x;
        p[0] = a, p[1] = b, p[2] = c;
    };
    set(0, 0, 0, 0, 0);                                        // zero
    set(1, 0, std::numeric_limits<float>::quiet_NaN(), 0, 1);  // non-finite
    set(2, 0, 0, 0.6f, -0.8f);                                 // Z < 0 (unit)
    set(3, 0, 0, 0, 0.5f);                                     // non-unit
    set(4, 0, 0, 0, -2.0f);                                    // Z < 0 and non-unit
    auto r = validate_normal_map(n.view(), PixelType::f32);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value().zero, 1);
    EXPECT_EQ(r.value().nonfinite, 1);
    EXPECT_EQ(r.value().negative_z, 2);
    EXPECT_EQ(r.value().non_unit, 2);
    const ConstImageView f = r.value().findings.view();
    EXPECT_EQ(f.row(0)[0], 1.0f);
    EXPECT_EQ(f.row(0)[1], 2.0f);
    EXPECT_EQ(f.row(0)[2], 4.0f);
    EXPECT_EQ(f.row(0)[3], 8.0f);
    EXPECT_EQ(f.row(0)[4], 12.0f);
    EXPECT_EQ(f.row(0)[5], 0.0f);
}

TEST(Validate, ClassifiesTheKindOfMap) {
    const Image grey(8, 8, 3, 0.4f), one(8, 8, 1, 0.4f);
    EXPECT_EQ(validate_normal_map(grey.view(), PixelType::u8).value().kind, MapKind::height_map);
    EXPECT_EQ(validate_normal_map(one.view(), PixelType::u16).value().kind, MapKind::height_map);
    Image half = analytic_normals(8, 8, YConvention::up);
    for (int y = 0; y < 8; ++y)
        for (int k = 0; k < 24; ++k)
            half.view().row(y)[k] *= 0.5f;
    EXPECT_EQ(validate_normal_map(half.view(), PixelType::f32).value().kind, MapKind::unnormalized);
    // Two channels (X, Y stored as unorm: 0.5 is 0): Z is reconstructed.
    const Image xy(8, 8, 2, 0.5f);
    auto r = validate_normal_map(xy.view(), PixelType::u8);
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value().kind, MapKind::two_channel);
    EXPECT_EQ(r.value().problems(), 0);
}

TEST(Validate, UnitToleranceFollowsTheStorage) {
    const Image n = analytic_normals(4, 4, YConvention::up);
    EXPECT_GT(validate_normal_map(n.view(), PixelType::u8).value().unit_tolerance,
              validate_normal_map(n.view(), PixelType::u16).value().unit_tolerance);
}

// from-height's warning (issue 17, item 5): encoded normals look like a
// normal map; grey heights, colour and stored-signed normals do not.
TEST(Validate, TellsANormalMapFromAHeightMap) {
    Image encoded = analytic_normals(64, 48, YConvention::up);
    for (int i = 0; i < 64 * 48 * 3; ++i)
        encoded.data()[i] = encoded.data()[i] * 0.5f + 0.5f;  // as read from an 8-bit PNG
    EXPECT_TRUE(looks_like_normal_map(encoded.view()));
    EXPECT_FALSE(looks_like_normal_map(analytic_normals(64, 48, YConvention::up).view()))
        << "signed values are no encoded map";
    Image grey(64, 48, 3), colour(64, 48, 3), one(64, 48, 1);
    for (int i = 0; i < 64 * 48; ++i) {
        const float h = 0.5f + 0.3f * std::sin(0.1f * static_cast<float>(i));
        for (int c = 0; c < 3; ++c)
            grey.data()[3 * i + c] = h;
        colour.data()[3 * i] = 0.8f, colour.data()[3 * i + 1] = 0.5f,
                          colour.data()[3 * i + 2] = 0.2f;
        one.data()[i] = h;
    }
    EXPECT_FALSE(looks_like_normal_map(grey.view()));
    EXPECT_FALSE(looks_like_normal_map(colour.view()));
    EXPECT_FALSE(looks_like_normal_map(one.view()));
    // 20% flat grey texels (0.5, 0.5, 0.5: length 0) leave fewer than 90% unit.
    for (int i = 0; i < 64 * 48; i += 5)
        for (int c = 0; c < 3; ++c)
            encoded.data()[3 * i + c] = 0.5f;
    EXPECT_FALSE(looks_like_normal_map(encoded.view()));
}

// Issue 17, item 1: two-channel and DXT5nm maps decode to the same normals
// as the RGB map they were made from (Z rebuilt), with no option.
TEST(Validate, TwoChannelAndDxt5nmMapsDecodeWithoutOptions) {
    const Image n = analytic_normals(64, 48, YConvention::up);
    Image rgb(64, 48, 3), rg(64, 48, 2), d5(64, 48, 4);
    for (int i = 0; i < 64 * 48; ++i) {
        const float* p = n.data() + 3 * i;
        for (int c = 0; c < 3; ++c)
            rgb.data()[3 * i + c] = p[c] * 0.5f + 0.5f;
        rg.data()[2 * i] = rgb.data()[3 * i], rg.data()[2 * i + 1] = rgb.data()[3 * i + 1];
        d5.data()[4 * i] = 1.0f, d5.data()[4 * i + 1] = rgb.data()[3 * i + 1];
        d5.data()[4 * i + 2] = 0.0f, d5.data()[4 * i + 3] = rgb.data()[3 * i];
    }
    EXPECT_EQ(detect_normal_layout(rgb.view(), PixelType::u8), ChannelLayout::xyz);
    EXPECT_EQ(detect_normal_layout(rg.view(), PixelType::u8), ChannelLayout::xy);
    EXPECT_EQ(detect_normal_layout(d5.view(), PixelType::u8), ChannelLayout::dxt5nm);
    Image a, b, c;
    DecodedAs la, lb, lc;
    ASSERT_TRUE(decode_normals(rgb.view(), PixelType::u8, {}, a, {}, &la).ok());
    ASSERT_TRUE(decode_normals(rg.view(), PixelType::u8, {}, b, {}, &lb).ok());
    ASSERT_TRUE(decode_normals(d5.view(), PixelType::u8, {}, c, {}, &lc).ok());
    EXPECT_EQ(la.layout, ChannelLayout::xyz);
    EXPECT_EQ(lb.layout, ChannelLayout::xy);
    EXPECT_EQ(lc.layout, ChannelLayout::dxt5nm);
    EXPECT_LT(angular_error(a.view(), b.view()).max_deg, 1e-3);
    EXPECT_LT(angular_error(a.view(), c.view()).max_deg, 1e-3);
    auto v = validate_normal_map(d5.view(), PixelType::u8);
    ASSERT_TRUE(v.ok());
    EXPECT_EQ(v.value().kind, MapKind::two_channel);
    EXPECT_EQ(v.value().layout, ChannelLayout::dxt5nm);
    EXPECT_EQ(v.value().negative_z, 0);
    // An RGBA map with a varying alpha but real XYZ in RGB stays xyz.
    Image rgba(64, 48, 4);
    for (int i = 0; i < 64 * 48; ++i) {
        for (int c2 = 0; c2 < 3; ++c2)
            rgba.data()[4 * i + c2] = rgb.data()[3 * i + c2];
        rgba.data()[4 * i + 3] = static_cast<float>(i % 256) / 255.0f;
    }
    EXPECT_EQ(detect_normal_layout(rgba.view(), PixelType::u8), ChannelLayout::xyz);
    Image grey(64, 48, 1);
    EXPECT_FALSE(decode_normals(grey.view(), PixelType::u8, {}, a).ok());
}

// Issue 17, item 2: a float map stored 0..1 is read as n * 0.5 + 0.5; a
// signed one (even a flat one, all (0, 0, 1)) as it is; the option forces.
TEST(Validate, FloatMapsStoredZeroToOneAreDecoded) {
    const Image n = analytic_normals(64, 48, YConvention::up);
    Image u(64, 48, 3), flat(64, 48, 3);
    for (int i = 0; i < 64 * 48 * 3; ++i)
        u.data()[i] = n.data()[i] * 0.5f + 0.5f;
    for (int i = 0; i < 64 * 48; ++i)
        flat.data()[3 * i + 2] = 1.0f;
    EXPECT_EQ(detect_sample_range(u.view(), PixelType::f32), SampleRange::unit_interval);
    EXPECT_EQ(detect_sample_range(n.view(), PixelType::f32), SampleRange::signed_values);
    EXPECT_EQ(detect_sample_range(flat.view(), PixelType::f32), SampleRange::signed_values);
    Image a, forced;
    DecodedAs as;
    ASSERT_TRUE(decode_normals(u.view(), PixelType::f32, {}, a, {}, &as).ok());
    EXPECT_EQ(as.encoding, SampleRange::unit_interval);
    EXPECT_LT(angular_error(a.view(), n.view()).max_deg, 1e-3);
    NormalDecodeOptions o;
    o.encoding = SampleRange::signed_values;
    ASSERT_TRUE(decode_normals(u.view(), PixelType::f32, o, forced).ok());
    EXPECT_GT(angular_error(forced.view(), n.view()).max_deg, 1.0);
    auto v = validate_normal_map(u.view(), PixelType::f32);
    ASSERT_TRUE(v.ok());
    EXPECT_EQ(v.value().kind, MapKind::unit_normals) << "not 'unnormalized, median 1.22'";
}
