// Tier 1: normal-map encodings (bumpkit/convert.hpp) against hand-computed
// codes and round trips with stated error bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

#include "bumpkit/bumpkit.hpp"
#include "maps.hpp"

using namespace bumpkit;
using bumpkit::test::random_normals;

namespace {

// Random unit normals within `max_deg` of +Z (3 channels, float).

Image one_texel(double x, double y, double z) {
    Image img(1, 1, 3);
    img.view().row(0)[0] = static_cast<float>(x);
    img.view().row(0)[1] = static_cast<float>(y);
    img.view().row(0)[2] = static_cast<float>(z);
    return img;
}

ConvertOptions options(NormalEncoding e, PixelType t, YConvention y = YConvention::up) {
    ConvertOptions o;
    o.to.encoding = e;
    o.to.y = y;
    o.type = t;
    return o;
}

std::vector<int> codes8(const PixelBuffer& b) {
    std::vector<int> v;
    for (int c = 0; c < b.channels(); ++c)
        v.push_back(b.row<std::uint8_t>(0)[c]);
    return v;
}

}  // namespace

TEST(Convert, SwizzleParsesAndPrints) {
    const auto s = parse_swizzle("1g0r");
    ASSERT_TRUE(s);
    EXPECT_EQ(s->channels, 4);
    EXPECT_EQ(s->source[0], Swizzle::kOne);
    EXPECT_EQ(s->source[1], 1);
    EXPECT_EQ(s->source[2], Swizzle::kZero);
    EXPECT_EQ(s->source[3], 0);
    EXPECT_EQ(to_string(*s), "1g0r");
    EXPECT_EQ(to_string(*parse_swizzle("xyzw")), "rgba");
    EXPECT_TRUE(parse_swizzle("")->identity());
    EXPECT_FALSE(parse_swizzle("rgbar"));
    EXPECT_FALSE(parse_swizzle("rq"));
}

// Hand-computed 8-bit codes: round((v * 0.5 + 0.5) * 255), Z as X and Y or
// (positive range) round(z * 255); DirectX flips green.
TEST(Convert, CodesMatchTheEncodingFormulas) {
    const Image n = one_texel(0.6, 0.0, 0.8);
    const Image m = one_texel(0.0, 0.6, 0.8);
    auto full = convert_normals(n.view(), {}, options(NormalEncoding::rgb, PixelType::u8), nullptr);
    ASSERT_TRUE(full.ok());
    EXPECT_EQ(codes8(full.value()), (std::vector<int>{204, 128, 230}));  // 0.8, 0.5, 0.9
    ConvertOptions pos = options(NormalEncoding::rgb, PixelType::u8);
    pos.to.z_range = ZRange::positive;
    EXPECT_EQ(codes8(convert_normals(n.view(), {}, pos, nullptr).value()),
              (std::vector<int>{204, 128, 204}));
    EXPECT_EQ(codes8(convert_normals(m.view(), {},
                                     options(NormalEncoding::rgb, PixelType::u8, YConvention::down),
                                     nullptr)
                         .value()),
              (std::vector<int>{128, 51, 230}));  // green 0.2
    EXPECT_EQ(
        codes8(convert_normals(n.view(), {}, options(NormalEncoding::rg, PixelType::u8), nullptr)
                   .value()),
        (std::vector<int>{204, 128}));
    // Octahedral of (0.6, 0, 0.8): u = 0.6 / 1.4, v = 0.
    const auto oct =
        convert_normals(n.view(), {}, options(NormalEncoding::octahedral, PixelType::f32), nullptr);
    EXPECT_NEAR(oct.value().row<float>(0)[0], 0.6 / 1.4, 1e-6);
    EXPECT_NEAR(oct.value().row<float>(0)[1], 0.0, 1e-6);
}

// Every encoding and depth: decoding the stored result gives the input back
// within the stated bound, and the report's error is that measured error.
TEST(Convert, RoundTripsWithinStatedBounds) {
    struct Case {
        NormalEncoding e;
        PixelType t;
        double max_deg;  // stated bound for normals within 60 degrees of +Z
    };
    const Case cases[] = {
        {NormalEncoding::rgb, PixelType::u8, 0.45},
        {NormalEncoding::rgb, PixelType::u16, 0.002},
        {NormalEncoding::rgb, PixelType::f16, 0.05},
        {NormalEncoding::rgb, PixelType::f32, 1e-4},
        {NormalEncoding::rg, PixelType::u8, 0.9},
        {NormalEncoding::rg, PixelType::u16, 0.004},
        {NormalEncoding::octahedral, PixelType::u8, 1.0},
        {NormalEncoding::octahedral, PixelType::u16, 0.005},
        {NormalEncoding::octahedral, PixelType::f32, 1e-4},
    };
    const Image n = random_normals(64, 64, 60.0, 7);
    for (const Case& c : cases) {
        for (const YConvention y : {YConvention::up, YConvention::down}) {
            SCOPED_TRACE(std::string(to_string(c.e)) + " " + std::string(to_string(c.t)) + " y " +
                         std::string(to_string(y)));
            ConvertReport rep;
            auto out = convert_normals(n.view(), {}, options(c.e, c.t, y), &rep);
            ASSERT_TRUE(out.ok()) << out.status().message();
            NormalLayout layout;
            layout.encoding = c.e;
            layout.y = y;
            Image back;
            ASSERT_TRUE(decode_layout(stored_samples(out.value()).view(), c.t, layout, back).ok());
            const AngularError e = angular_error(n.view(), back.view());
            EXPECT_LT(e.max_deg, c.max_deg);
            EXPECT_GT(e.max_deg, 0.0) << "quantization leaves some error";
            // The report measures against the renormalized input: float rounding apart, the same.
            EXPECT_NEAR(rep.error.max_deg, e.max_deg, 1e-5);
            EXPECT_EQ(rep.texels, 64 * 64);
            EXPECT_EQ(rep.below_horizon, 0);
        }
    }
}

TEST(Convert, FixesWhatItCanAndCountsIt) {
    Image n(4, 1, 3);
    const float v[] = {0, 0, 2, 0, 0, 0, NAN, 0, 1, 0.6f, 0, -0.8f};
    std::copy(std::begin(v), std::end(v), n.data());
    ConvertReport rep;
    auto out = convert_normals(n.view(), {}, options(NormalEncoding::rg, PixelType::f32), &rep);
    ASSERT_TRUE(out.ok());
    EXPECT_EQ(rep.renormalized, 1);
    EXPECT_EQ(rep.zero, 1);
    EXPECT_EQ(rep.nonfinite, 1);
    EXPECT_EQ(rep.below_horizon, 1);
    const float* s = out.value().row<float>(0);
    EXPECT_FLOAT_EQ(s[0], 0.0f);  // (0,0,2) -> +Z
    EXPECT_FLOAT_EQ(s[2], 0.0f);  // zero -> +Z
    EXPECT_FLOAT_EQ(s[4], 0.0f);  // NaN -> +Z
    EXPECT_FLOAT_EQ(s[6], 1.0f);  // below the horizon -> (1, 0, 0)
    EXPECT_FLOAT_EQ(s[7], 0.0f);
    // Keeping lengths (rgb only) stores the vector as it is.
    ConvertOptions keep = options(NormalEncoding::rgb, PixelType::f32);
    keep.normalize = false;
    auto kept = convert_normals(n.view(), {}, keep, nullptr);
    EXPECT_FLOAT_EQ(kept.value().row<float>(0)[2], 2.0f);
}

// Issue 17, item 12: a short non-zero normal (length 1e-20, 1e-30, a
// float subnormal) keeps its direction and is not counted as zero; only a
// true zero becomes +Z (the old test, length < 1e-12, replaced all three).
TEST(Convert, ShortNormalsKeepTheirDirection) {
    const float dir[3] = {0.6f, -0.48f, 0.64f};  // unit
    for (const float scale : {1e-20f, 1e-30f, 1e-42f}) {
        SCOPED_TRACE(scale);
        Image n(2, 1, 3);
        for (int c = 0; c < 3; ++c)
            n.at(0, 0, c) = dir[c] * scale;
        ConvertReport rep;
        for (const NormalEncoding e : {NormalEncoding::rgb, NormalEncoding::octahedral}) {
            auto out = convert_normals(n.view(), {}, options(e, PixelType::f32), &rep);
            ASSERT_TRUE(out.ok());
            EXPECT_EQ(rep.zero, 1) << "only the true zero";
            Image back;
            NormalLayout l;
            l.encoding = e;
            ASSERT_TRUE(decode_layout(stored_samples(out.value()).view(), PixelType::f32, l, back,
                                      Execution{})
                            .ok());
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(back.at(0, 0, c), dir[c], scale < 1e-40f ? 0.05 : 1e-5) << c;
            EXPECT_EQ(back.at(1, 0, 2), 1.0f);
        }
    }
}

// Issue 17, item 12: the reported storage error is that of the samples
// written, decoded, against the input as given. It was measured against a
// float rounding of the normalized input, which hid float outputs' own
// rounding (rgb float reported 0; others up to 35% low).
TEST(Convert, StorageErrorIsThatOfTheWrittenSamples) {
    Image n = random_normals(64, 64, 80, 21);
    for (int i = 0; i < 64 * 64; ++i)  // lengths other than 1 (renormalized)
        for (int c = 0; c < 3; ++c)
            n.data()[3 * i + c] *= 0.5f + static_cast<float>(i % 7) * 0.25f;
    for (const NormalEncoding e :
         {NormalEncoding::rgb, NormalEncoding::rg, NormalEncoding::octahedral})
        for (const PixelType t : {PixelType::u8, PixelType::u16, PixelType::f16, PixelType::f32}) {
            SCOPED_TRACE(std::string(to_string(e)) + " " + std::string(to_string(t)));
            ConvertReport rep;
            auto out = convert_normals(n.view(), {}, options(e, t), &rep);
            ASSERT_TRUE(out.ok());
            NormalLayout l;
            l.encoding = e;
            Image back;
            ASSERT_TRUE(
                decode_layout(stored_samples(out.value()).view(), t, l, back, Execution{}).ok());
            const AngularError want = angular_error_reference(n.view(), back.view());
            EXPECT_GT(want.max_deg, 0.0);
            EXPECT_NEAR(rep.error.max_deg, want.max_deg, 1e-9 + want.max_deg * 1e-6);
            EXPECT_NEAR(rep.error.mean_deg, want.mean_deg, 1e-9 + want.mean_deg * 1e-6);
            EXPECT_EQ(rep.error.texels, 64 * 64);
        }
}

TEST(Convert, SwizzleAndAlpha) {
    const Image n = one_texel(0.6, 0.0, 0.8);
    Image alpha(1, 1, 1, 0.25f);
    ConvertOptions o = options(NormalEncoding::rgb, PixelType::u8);
    EXPECT_EQ(codes8(convert_normals(n.view(), alpha.view(), o, nullptr).value()),
              (std::vector<int>{204, 128, 230, 64}));
    o.to.swizzle = *parse_swizzle("1g0r");  // DXT5nm-style: X in alpha
    EXPECT_EQ(codes8(convert_normals(n.view(), {}, o, nullptr).value()),
              (std::vector<int>{255, 128, 0, 204}));
    o.to.swizzle = *parse_swizzle("rgba");  // no alpha to take
    auto bad = convert_normals(n.view(), {}, o, nullptr);
    ASSERT_FALSE(bad.ok());
    EXPECT_EQ(bad.status().code(), ErrorCode::usage);
    // The reader's side: X from alpha, Y from green, Z rebuilt.
    Image stored(1, 1, 4);
    const float s[] = {1.0f, 0.5f, 0.0f, 0.8f};
    std::copy(std::begin(s), std::end(s), stored.data());
    NormalLayout in;
    in.encoding = NormalEncoding::rg;
    in.swizzle = *parse_swizzle("ag");
    Image back;
    ASSERT_TRUE(decode_layout(stored.view(), PixelType::u8, in, back).ok());
    EXPECT_NEAR(back.data()[0], 0.6, 1e-6);
    EXPECT_NEAR(back.data()[1], 0.0, 1e-6);
    EXPECT_NEAR(back.data()[2], 0.8, 1e-6);
}

TEST(Convert, DecodingRefusesTooFewChannels) {
    Image two(2, 2, 2, 0.5f);
    Image out;
    const Status s = decode_layout(two.view(), PixelType::u8, {}, out);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.code(), ErrorCode::input);
    EXPECT_NE(s.cause().find("rg or octahedral"), std::string::npos) << s.cause();
    NormalLayout sw;
    sw.swizzle = *parse_swizzle("rga");
    const Status t = decode_layout(two.view(), PixelType::u8, sw, out);
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.cause().find("reads channel a"), std::string::npos) << t.cause();
    // Z rebuilt from X, Y outside the unit disc is clamped, never NaN.
    Image far(1, 1, 2, 1.0f);
    NormalLayout rg;
    rg.encoding = NormalEncoding::rg;
    ASSERT_TRUE(decode_layout(far.view(), PixelType::u8, rg, out).ok());
    EXPECT_EQ(out.data()[2], 0.0f);
}

// clamp_to_storable: what every stage runs on a float buffer before writing.
// Half overflows to Inf from 65520 up, so anything beyond 65504 is clamped
// to +-65504 (FLT_MAX for float buffers, where only Inf is beyond), NaN
// becomes 0, and each changed texel is counted once.
TEST(ClampToStorable, HalfFloatAndIntegerBuffers) {
    using bumpkit::PixelBuffer;
    using bumpkit::PixelType;
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float values[] = {1.0f, 70000.0f, -1e30f, 65504.0f, inf, nan, -inf, 0.5f, 0.25f};
    for (PixelType t : {PixelType::f16, PixelType::f32}) {
        PixelBuffer px(t, 3, 1, 3);  // texels: {1, 7e4, -1e30}, {65504, inf, nan}, {-inf, .5, .25}
        for (int i = 0; i < 9; ++i)
            px.row<float>(0)[i] = values[i];
        const auto r = bumpkit::clamp_to_storable(px);
        const float top = bumpkit::largest_finite(t);
        const float* v = px.row<float>(0);
        for (int i = 0; i < 9; ++i)
            EXPECT_TRUE(std::isfinite(v[i])) << i;
        EXPECT_EQ(v[5], 0.0f);
        EXPECT_EQ(v[4], top);
        EXPECT_EQ(v[6], -top);
        if (t == PixelType::f16) {
            EXPECT_EQ(top, 65504.0f);
            EXPECT_EQ(v[1], 65504.0f);
            EXPECT_EQ(v[2], -65504.0f);
            EXPECT_EQ(v[3], 65504.0f);
            EXPECT_EQ(r.clamped, 3u);  // every texel has a sample beyond 65504 or Inf
        } else {
            EXPECT_EQ(top, std::numeric_limits<float>::max());
            EXPECT_EQ(v[1], 70000.0f);  // finite floats are kept
            EXPECT_EQ(v[2], -1e30f);
            EXPECT_EQ(r.clamped, 2u);  // texels 1 and 2 hold an Inf
        }
        EXPECT_EQ(r.nan, 1u);
        EXPECT_EQ(v[7], 0.5f);
    }
    PixelBuffer codes(PixelType::u8, 2, 1, 1);
    codes.row<std::uint8_t>(0)[0] = 255;
    EXPECT_FALSE(bumpkit::clamp_to_storable(codes).any());
    EXPECT_EQ(codes.row<std::uint8_t>(0)[0], 255);
}
