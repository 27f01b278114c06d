// Tier 1: from-height on tiny analytic inputs, the float64 reference, and
// the fast path held to the reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "bumpkit/bumpkit.hpp"
#include "run.hpp"

using namespace bumpkit;

namespace {

Image from_function(int w, int h, const std::function<double(int, int)>& f) {
    Image img(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.at(x, y, 0) = static_cast<float>(f(x, y));
    return img;
}

Image synth(HeightPattern p, int w, int h) {
    SynthOptions o;
    o.pattern = p;
    o.width = w;
    o.height = h;
    return synth_height(o);
}

std::vector<double> reference(const Image& h, const HeightToNormalOptions& o) {
    std::vector<double> n;
    const Status s = height_to_normal_reference(h.view(), o, n);
    EXPECT_TRUE(s.ok()) << s.message();
    return n;
}

Image fast(const Image& h, const HeightToNormalOptions& o) {
    Image n;
    const Status s = height_to_normal(h.view(), o, n);
    EXPECT_TRUE(s.ok()) << s.message();
    return n;
}

PixelBuffer encoded(const Image& h, const HeightToNormalOptions& o, PixelType t) {
    PixelBuffer b;
    const Status s = height_to_normal_encoded(h.view(), o, t, b);
    EXPECT_TRUE(s.ok()) << s.message();
    return b;
}

// Expected normal for slopes (sx, sy): normalize(-sx, -sy_up, 1) in tangent space.
std::array<double, 3> unit(double x, double y, double z) {
    const double l = std::sqrt(x * x + y * y + z * z);
    return {x / l, y / l, z / l};
}

std::vector<GradientKernel> all_kernels() {
    std::vector<GradientKernel> k;
    for (const auto& e : EnumNames<GradientKernel>::table)
        k.push_back(e.first);
    return k;
}
std::vector<EdgeMode> all_edges() {
    std::vector<EdgeMode> k;
    for (const auto& e : EnumNames<EdgeMode>::table)
        k.push_back(e.first);
    return k;
}

// Largest difference in codes between a buffer and the encoded reference.
int max_code_error(const PixelBuffer& b, const std::vector<double>& ref) {
    const int max = unorm_max(b.type());
    int worst = 0;
    for (int y = 0; y < b.height(); ++y)
        for (int x = 0; x < b.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const std::size_t i =
                    (static_cast<std::size_t>(y) * static_cast<std::size_t>(b.width()) +
                     static_cast<std::size_t>(x));
                const auto expect = static_cast<int>(
                    encode_unorm_reference(ref[i * 3 + static_cast<std::size_t>(c)], max));
                const std::size_t k = static_cast<std::size_t>(x * b.channels() + c);
                const int got = b.type() == PixelType::u8 ? b.row<std::uint8_t>(y)[k]
                                                          : b.row<std::uint16_t>(y)[k];
                worst = std::max(worst, std::abs(got - expect));
            }
    return worst;
}

}  // namespace

// --- analytic inputs ---------------------------------------------------------

TEST(FromHeight, FlatGivesPlusZForEveryKernelEdgeAndSize) {
    for (auto [w, h] : {std::pair{1, 1}, {3, 3}, {1, 9}, {9, 1}, {2, 2}, {17, 5}})
        for (GradientKernel k : all_kernels())
            for (EdgeMode e : all_edges()) {
                HeightToNormalOptions o;
                o.kernel = k;
                o.edge = e;
                o.texel_strength = 10.0;
                const Image n = fast(from_function(w, h, [](int, int) { return 0.37; }), o);
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x) {
                        ASSERT_EQ(n.at(x, y, 0), 0.0f)
                            << to_string(k) << " " << to_string(e) << " " << w << "x" << h;
                        ASSERT_EQ(n.at(x, y, 1), 0.0f);
                        ASSERT_EQ(n.at(x, y, 2), 1.0f);
                    }
                const PixelBuffer b8 =
                    encoded(from_function(w, h, [](int, int) { return 0.5; }), o, PixelType::u8);
                EXPECT_EQ(b8.row<std::uint8_t>(0)[0], 128);
                EXPECT_EQ(b8.row<std::uint8_t>(0)[2], 255);
            }
}

TEST(FromHeight, RampGivesTheSameNormalForEveryKernel) {
    // h = a x + b y (per texel); interior texels see the exact ramp.
    const double a = 0.01, b = -0.004, k = 7.0;
    const Image ramp = from_function(32, 24, [&](int x, int y) { return 0.3 + a * x + b * y; });
    for (YConvention yc : {YConvention::up, YConvention::down})
        for (GradientKernel kern : all_kernels()) {
            HeightToNormalOptions o;
            o.kernel = kern;
            o.edge = EdgeMode::clamp;
            o.y = yc;
            o.texel_strength = k;
            const Image n = fast(ramp, o);
            // Up: +Y is toward row 0, so dh/dY = -b; the normal is (-k a, +k b, 1).
            const double sy = yc == YConvention::up ? k * b : -k * b;
            const auto e = unit(-k * a, sy, 1.0);
            for (int y = 5; y < 19; ++y)
                for (int x = 5; x < 27; ++x)
                    for (int c = 0; c < 3; ++c)
                        ASSERT_NEAR(n.at(x, y, c), e[static_cast<std::size_t>(c)], 2e-6)
                            << to_string(kern) << " " << to_string(yc) << " x=" << x << " y=" << y;
        }
}

TEST(FromHeight, NormalLeansAwayFromUphill) {
    HeightToNormalOptions o;
    o.texel_strength = 1.0;
    o.edge = EdgeMode::clamp;
    // Rising to the right: normal toward -X.
    EXPECT_LT(fast(from_function(9, 9, [](int x, int) { return x * 0.1; }), o).at(4, 4, 0), 0.0f);
    // Rising toward the top row (Y up): normal toward -Y.
    EXPECT_LT(fast(from_function(9, 9, [](int, int y) { return 1.0 - y * 0.1; }), o).at(4, 4, 1),
              0.0f);
    o.y = YConvention::down;  // DirectX: the same surface has +Y down the image
    EXPECT_GT(fast(from_function(9, 9, [](int, int y) { return 1.0 - y * 0.1; }), o).at(4, 4, 1),
              0.0f);
}

TEST(FromHeight, StrengthIsHeightRangeOverTextureWidth) {
    // Gain per texel = strength * width: a ramp over the whole width rising by
    // 1 has slope 1/w per texel, so strength S gives normalize(-S, 0, 1).
    for (int w : {16, 64, 256}) {
        HeightToNormalOptions o;
        o.strength = 0.25;
        o.edge = EdgeMode::clamp;
        const Image n =
            fast(from_function(w, 8, [&](int x, int) { return static_cast<double>(x) / w; }), o);
        const auto e = unit(-0.25, 0, 1);
        EXPECT_NEAR(n.at(w / 2, 4, 0), e[0], 1e-6) << w;
        EXPECT_NEAR(n.at(w / 2, 4, 2), e[2], 1e-6) << w;
    }
    HeightToNormalOptions o;
    o.strength = 0.5;
    EXPECT_DOUBLE_EQ(texel_gain(o, 600), 300.0);
    o.texel_strength = 3.0;
    EXPECT_DOUBLE_EQ(texel_gain(o, 600), 3.0);
}

TEST(FromHeight, HemisphereMatchesItsAnalyticNormals) {
    // h = sqrt(R^2 - r^2) / R, gain R: the normal is (dx, -dy, z) / R (Y up).
    const int size = 256;
    const double r = size / 2.0;
    const Image dome = synth(HeightPattern::dome, size, size);
    for (GradientKernel k : {GradientKernel::central, GradientKernel::sobel, GradientKernel::scharr,
                             GradientKernel::sobel5}) {
        HeightToNormalOptions o;
        o.kernel = k;
        o.texel_strength = r;
        const Image n = fast(dome, o);
        double worst = 0.0;
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const double dx = x + 0.5 - r, dy = y + 0.5 - r;
                if (dx * dx + dy * dy > 0.7 * 0.7 * r * r) continue;  // steep rim: filters blur it
                const double e[3] = {dx / r, -dy / r, std::sqrt(r * r - dx * dx - dy * dy) / r};
                const double g[3] = {n.at(x, y, 0), n.at(x, y, 1), n.at(x, y, 2)};
                worst = std::max(worst, angle_between_deg(e, g));
            }
        RecordProperty(std::string("worst_deg_") + std::string(to_string(k)),
                       std::to_string(worst));
        EXPECT_LT(worst, 0.05) << to_string(k);  // measured: 0.003 (central) to 0.011 (sobel5)
    }
}

TEST(FromHeight, EdgeModesOnOneRow) {
    // One row 0 1 2 3 4 (x 0.1), central differences at x = 0 and 4.
    const Image row = from_function(5, 1, [](int x, int) { return 0.1 * x; });
    HeightToNormalOptions o;
    o.kernel = GradientKernel::central;
    o.texel_strength = 1.0;
    auto slope_at = [&](EdgeMode e, int x) {
        o.edge = e;
        const Image n = fast(row, o);
        return -n.at(x, 0, 0) / n.at(x, 0, 2);  // = k * g_x
    };
    EXPECT_NEAR(slope_at(EdgeMode::wrap, 0), (0.1 - 0.4) / 2, 1e-6);    // h[-1] = h[4]
    EXPECT_NEAR(slope_at(EdgeMode::clamp, 0), (0.1 - 0.0) / 2, 1e-6);   // h[-1] = h[0]
    EXPECT_NEAR(slope_at(EdgeMode::mirror, 0), (0.1 - 0.0) / 2, 1e-6);  // h[-1] = h[0]
    EXPECT_NEAR(slope_at(EdgeMode::wrap, 4), (0.0 - 0.3) / 2, 1e-6);
    // sobel5 reaches x = -2: clamp reads h[0], mirror reads h[1].
    o.kernel = GradientKernel::sobel5;
    const double clamp = slope_at(EdgeMode::clamp, 0), mirror = slope_at(EdgeMode::mirror, 0);
    EXPECT_NEAR(clamp, (-1 * 0.0 - 2 * 0.0 + 2 * 0.1 + 1 * 0.2) / 8, 1e-6);
    EXPECT_NEAR(mirror, (-1 * 0.1 - 2 * 0.0 + 2 * 0.1 + 1 * 0.2) / 8, 1e-6);
}

TEST(FromHeight, FastPathMatchesReferenceOnTinyImagesForEveryKernelAndEdge) {
    // 1x1, 1xN, Nx1, 3x3 and sizes smaller than the kernel: edge handling.
    for (auto [w, h] : {std::pair{1, 1}, {1, 7}, {7, 1}, {3, 3}, {2, 5}, {5, 9}, {13, 11}})
        for (GradientKernel k : all_kernels())
            for (EdgeMode ex : all_edges())
                for (EdgeMode ey : all_edges()) {  // every per-axis pair (issue 17, item 10)
                    const EdgeModes e(ex, ey);
                    HeightToNormalOptions o;
                    o.kernel = k;
                    o.edge = e;
                    o.texel_strength = 3.0;
                    const Image img = from_function(w, h, [](int x, int y) {
                        return 0.5 + 0.3 * std::sin(1.7 * x + 0.3) * std::cos(2.3 * y - 0.2);
                    });
                    const auto ref = reference(img, o);
                    const Image n = fast(img, o);
                    for (std::size_t i = 0; i < ref.size(); ++i)
                        ASSERT_NEAR(n.data()[i], ref[i], 2e-6)
                            << to_string(k) << " " << to_string(e) << " " << w << "x" << h
                            << " i=" << i;
                }
}

// --- the fast path held to the reference --------------------------------------

TEST(FromHeight, EncodedOutputWithinOneCodeOfReference) {
    std::vector<std::pair<std::string, Image>> inputs;
    inputs.emplace_back("noise", synth(HeightPattern::noise, 197, 133));
    inputs.emplace_back("steep", synth(HeightPattern::steep, 160, 128));
    auto real = read_image(test::testdata("rock_formation_hm.png"));
    ASSERT_TRUE(real.ok()) << real.status().message();
    inputs.emplace_back("rock", std::move(real.value().pixels));
    for (auto& [name, img] : inputs)
        for (GradientKernel k : all_kernels()) {
            HeightToNormalOptions o;
            o.kernel = k;
            o.strength = 0.05;
            const auto ref = reference(img, o);
            for (PixelType t : {PixelType::u8, PixelType::u16}) {
                EXPECT_LE(max_code_error(encoded(img, o, t), ref), 1)
                    << name << " " << to_string(k) << " " << to_string(t);
            }
            const Image f = fast(img, o);
            double worst = 0;
            for (std::size_t i = 0; i < ref.size(); i += 3)
                worst = std::max(
                    worst,
                    angle_between_deg(&ref[i], std::array<double, 3>{f.data()[i], f.data()[i + 1],
                                                                     f.data()[i + 2]}
                                                   .data()));
            EXPECT_LT(worst, 1e-3) << name << " " << to_string(k) << " float";
        }
}

TEST(FromHeight, IdenticalForEveryThreadCountAndSimdSetting) {
    const Image img = synth(HeightPattern::noise, 523, 301);
    for (GradientKernel k : all_kernels())
        for (PixelType t : {PixelType::u8, PixelType::u16, PixelType::f32}) {
            HeightToNormalOptions o;
            o.kernel = k;
            o.exec.threads = 1;
            o.exec.simd = SimdMode::off;
            const PixelBuffer base = encoded(img, o, t);
            for (int threads : {1, 2, 3, 8})
                for (SimdMode simd : {SimdMode::automatic, SimdMode::off}) {
                    o.exec.threads = threads;
                    o.exec.simd = simd;
                    const PixelBuffer b = encoded(img, o, t);
                    ASSERT_EQ(b.size_bytes(), base.size_bytes());
                    EXPECT_EQ(std::memcmp(b.bytes(), base.bytes(), b.size_bytes()), 0)
                        << to_string(k) << " " << to_string(t) << " threads=" << threads
                        << " simd=" << to_string(simd);
                }
        }
}

TEST(FromHeight, StreamedStoresOfLargeOutputsAreIdentical) {
    // Outputs of 32 MiB or more use non-temporal stores: same bytes.
    const Image img = synth(HeightPattern::noise, 2400, 2400);  // 34.6 MB as 16-bit RGB
    HeightToNormalOptions o;
    o.exec.simd = SimdMode::off;
    const PixelBuffer base = encoded(img, o, PixelType::u16);
    o.exec.simd = SimdMode::automatic;
    const PixelBuffer b = encoded(img, o, PixelType::u16);
    ASSERT_EQ(b.size_bytes(), base.size_bytes());
    EXPECT_EQ(std::memcmp(b.bytes(), base.bytes(), b.size_bytes()), 0);
}

// --- properties ----------------------------------------------------------------

TEST(FromHeight, RollingTheInputRollsTheOutputExactly) {
    const Image img = synth(HeightPattern::noise, 96, 64);
    for (GradientKernel k : all_kernels()) {
        HeightToNormalOptions o;
        o.kernel = k;
        const int kx = 37, ky = 13;
        const Image rolled = from_function(96, 64, [&](int x, int y) {
            return img.at((x - kx + 96) % 96, (y - ky + 64) % 64, 0);
        });
        const PixelBuffer a = encoded(img, o, PixelType::u16),
                          b = encoded(rolled, o, PixelType::u16);
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 96; ++x)
                for (int c = 0; c < 3; ++c)
                    ASSERT_EQ(b.row<std::uint16_t>((y + ky) % 64)[((x + kx) % 96) * 3 + c],
                              a.row<std::uint16_t>(y)[x * 3 + c])
                        << to_string(k);
    }
}

TEST(FromHeight, TileableInputGivesSeamlessOutput) {
    // The normal across the wrap seam differs no more than inside the map.
    const Image img = synth(HeightPattern::bumps, 128, 128);
    HeightToNormalOptions o;
    o.strength = 0.2;
    const Image n = fast(img, o);
    double inner = 0, seam = 0;
    for (int y = 0; y < 128; ++y) {
        for (int x = 1; x < 128; ++x)
            inner =
                std::max(inner, static_cast<double>(std::abs(n.at(x, y, 0) - n.at(x - 1, y, 0))));
        seam = std::max(seam, static_cast<double>(std::abs(n.at(0, y, 0) - n.at(127, y, 0))));
    }
    EXPECT_LE(seam, inner * 1.01);
}

TEST(FromHeight, ResolutionIndependentUpToFiltering) {
    // The same surface sampled at 512 and 256 texels: with one --strength the
    // normals agree (fine normals averaged over each coarse texel).
    const Image fine = synth(HeightPattern::bumps, 512, 512),
                coarse = synth(HeightPattern::bumps, 256, 256);
    auto worst_angle = [&](const HeightToNormalOptions& o) {
        const Image nf = fast(fine, o), nc = fast(coarse, o);
        double worst = 0;
        for (int y = 0; y < 256; ++y)
            for (int x = 0; x < 256; ++x) {
                double avg[3] = {0, 0, 0};
                for (int j = 0; j < 2; ++j)
                    for (int i = 0; i < 2; ++i)
                        for (int c = 0; c < 3; ++c)
                            avg[c] += static_cast<double>(nf.at(2 * x + i, 2 * y + j, c));
                const double g[3] = {nc.at(x, y, 0), nc.at(x, y, 1), nc.at(x, y, 2)};
                worst = std::max(worst, angle_between_deg(avg, g));
            }
        return worst;
    };
    HeightToNormalOptions o;
    o.strength = 0.05;
    const double with_strength = worst_angle(o);
    RecordProperty("worst_deg", std::to_string(with_strength));
    EXPECT_LT(with_strength, 0.2);  // measured: 0.019 degrees
    HeightToNormalOptions per_texel;
    per_texel.texel_strength = 0.05 * 512;  // a per-texel gain is not resolution independent
    EXPECT_GT(worst_angle(per_texel), 10 * with_strength);
}

TEST(FromHeight, InvertNegatesTheSlopes) {
    const Image img = synth(HeightPattern::noise, 40, 30);
    HeightToNormalOptions o;
    const Image a = fast(img, o);
    o.invert = true;
    const Image b = fast(img, o);
    for (std::size_t i = 0; i < a.sample_count(); i += 3) {
        EXPECT_EQ(b.data()[i], -a.data()[i]);
        EXPECT_EQ(b.data()[i + 1], -a.data()[i + 1]);
        EXPECT_EQ(b.data()[i + 2], a.data()[i + 2]);
    }
}

TEST(FromHeight, YDownMirrorsGreenOnly) {
    const Image img = synth(HeightPattern::noise, 40, 30);
    HeightToNormalOptions o;
    const Image up = fast(img, o);
    o.y = YConvention::down;
    const Image down = fast(img, o);
    for (std::size_t i = 0; i < up.sample_count(); i += 3) {
        EXPECT_EQ(down.data()[i], up.data()[i]);
        EXPECT_EQ(down.data()[i + 1], -up.data()[i + 1]);
        EXPECT_EQ(down.data()[i + 2], up.data()[i + 2]);
    }
}

// --- channels, alpha, bad values --------------------------------------------------

TEST(FromHeight, ChannelSelection) {
    // RGBA input where each channel holds a different ramp.
    Image img(8, 8, 4);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            img.at(x, y, 0) = 0.10f * static_cast<float>(x);
            img.at(x, y, 1) = 0.02f * static_cast<float>(x);
            img.at(x, y, 2) = 0.05f * static_cast<float>(x);
            img.at(x, y, 3) = 0.08f * static_cast<float>(x);
        }
    auto slope = [&](HeightChannel c) {
        HeightToNormalOptions o;
        o.channel = c;
        o.edge = EdgeMode::clamp;
        o.texel_strength = 1.0;
        const Image n = fast(img, o);
        return -n.at(4, 4, 0) / n.at(4, 4, 2);
    };
    EXPECT_NEAR(slope(HeightChannel::r), 0.10, 1e-6);
    EXPECT_NEAR(slope(HeightChannel::g), 0.02, 1e-6);
    EXPECT_NEAR(slope(HeightChannel::b), 0.05, 1e-6);
    EXPECT_NEAR(slope(HeightChannel::a), 0.08, 1e-6);
    EXPECT_NEAR(slope(HeightChannel::luma), 0.2126 * 0.10 + 0.7152 * 0.02 + 0.0722 * 0.05, 1e-6);
    EXPECT_NEAR(slope(HeightChannel::avg), (0.10 + 0.02 + 0.05) / 3, 1e-6);
}

TEST(FromHeight, KeepAlphaCopiesAlphaCodesExactly) {
    Image img(16, 16, 4);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
            img.at(x, y, 0) = img.at(x, y, 1) = img.at(x, y, 2) = 0.5f;
            img.at(x, y, 3) = static_cast<float>(y * 16 + x) / 255.0f;  // every 8-bit code
        }
    HeightToNormalOptions o;
    o.keep_alpha = true;
    const PixelBuffer b = encoded(img, o, PixelType::u8);
    ASSERT_EQ(b.channels(), 4);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x)
            ASSERT_EQ(b.row<std::uint8_t>(y)[x * 4 + 3], y * 16 + x);
    const PixelBuffer b16 = encoded(img, o, PixelType::u16);
    EXPECT_EQ(b16.row<std::uint16_t>(15)[15 * 4 + 3], 65535);
    EXPECT_EQ(b16.row<std::uint16_t>(0)[1 * 4 + 3], 257);  // 1/255 in 16 bits
}

TEST(FromHeight, NonFiniteHeightsAreAnErrorUnlessReplaced) {
    for (float bad : {std::nanf(""), INFINITY, -INFINITY}) {
        Image img = synth(HeightPattern::noise, 20, 10);
        img.at(7, 3, 0) = bad;
        HeightToNormalOptions o;
        Image n;
        const Status s = height_to_normal(img.view(), o, n);
        EXPECT_EQ(s.code(), ErrorCode::input);
        EXPECT_NE(s.cause().find("x=7, y=3"), std::string::npos) << s.message();
        std::vector<double> r;
        EXPECT_EQ(height_to_normal_reference(img.view(), o, r).code(), ErrorCode::input);
        o.nan_as = 0.0f;
        ASSERT_TRUE(height_to_normal(img.view(), o, n).ok());
        for (std::size_t i = 0; i < n.sample_count(); ++i)
            ASSERT_TRUE(std::isfinite(n.data()[i]));
        // Replacing by v is the same as writing v there.
        Image fixed = img;
        fixed.at(7, 3, 0) = 0.0f;
        HeightToNormalOptions plain;
        const Image m = fast(fixed, plain);
        EXPECT_EQ(std::memcmp(m.data(), n.data(), n.sample_count() * sizeof(float)), 0);
    }
}

// An RGBA or grey+alpha input is no exception: its height channel's NaN is
// an error too (it was read as 0 once), and nan_as replaces it.
TEST(FromHeight, NonFiniteHeightsInAMultiChannelInputAreAnErrorToo) {
    for (int channels : {2, 3, 4})
        for (HeightChannel ch : {HeightChannel::r, HeightChannel::luma}) {
            Image img(12, 9, channels, 0.5f);
            img.at(4, 6, 0) = std::nanf("");
            HeightToNormalOptions o;
            o.channel = ch;
            Image n;
            const Status s = height_to_normal(img.view(), o, n);
            EXPECT_EQ(s.code(), ErrorCode::input) << channels;
            EXPECT_NE(s.cause().find("x=4, y=6"), std::string::npos) << s.message();
            PixelBuffer b;
            EXPECT_EQ(height_to_normal_encoded(img.view(), o, PixelType::u8, b).code(),
                      ErrorCode::input);
            std::vector<double> r;
            EXPECT_EQ(height_to_normal_reference(img.view(), o, r).code(), ErrorCode::input);
            o.nan_as = 0.5f;
            EXPECT_TRUE(height_to_normal(img.view(), o, n).ok());
        }
}

TEST(FromHeight, OverflowingSlopesAreReportedNotWrittenAsNaN) {
    Image img = from_function(8, 8, [](int x, int) { return x % 2 ? 3e38 : -3e38; });
    HeightToNormalOptions o;
    o.texel_strength = 1000.0;
    Image n;
    const Status s = height_to_normal(img.view(), o, n);
    EXPECT_EQ(s.code(), ErrorCode::input);
    EXPECT_NE(s.cause().find("too large"), std::string::npos) << s.message();
}

TEST(FromHeight, ValidationErrors) {
    Image n;
    HeightToNormalOptions o;
    EXPECT_EQ(height_to_normal(ConstImageView{}, o, n).code(), ErrorCode::input);
    const Image grey = synth(HeightPattern::flat, 4, 4);
    o.channel = HeightChannel::a;
    EXPECT_EQ(height_to_normal(grey.view(), o, n).code(), ErrorCode::usage);
    o = {};
    o.keep_alpha = true;
    EXPECT_EQ(height_to_normal(grey.view(), o, n).code(), ErrorCode::usage);
    o = {};
    o.strength = -1.0;
    EXPECT_EQ(height_to_normal(grey.view(), o, n).code(), ErrorCode::usage);
    o.strength = std::nan("");
    EXPECT_EQ(height_to_normal(grey.view(), o, n).code(), ErrorCode::usage);
    o = {};
    o.nan_as = INFINITY;
    EXPECT_EQ(height_to_normal(grey.view(), o, n).code(), ErrorCode::usage);
}

TEST(FromHeight, DescribeListsEveryResultChangingOption) {
    HeightToNormalOptions o;
    EXPECT_EQ(describe(o),
              "kernel=sobel strength=0.03125 edge=wrap y=up channel=luma invert=0 keep-alpha=0");
    o.texel_strength = 2.5;
    o.nan_as = 0.0f;
    o.exec.threads = 7;  // never part of the description
    EXPECT_EQ(describe(o),
              "kernel=sobel texel-strength=2.5 edge=wrap y=up channel=luma invert=0 keep-alpha=0 "
              "nan-as=0");
}

// Issue 17, item 10: --edge wrap,clamp (a latitude-longitude map: wrap
// across, clamp at the poles). Rows whose taps stay inside the image
// vertically are wrap's; columns whose taps stay inside horizontally are
// clamp's; rolling along x rolls the output exactly (seamless across x),
// rolling along y does not; AVX2 and baseline give the same bytes.
TEST(FromHeight, PerAxisEdgesAreEachAxisSingleMode) {
    const int w = 45, h = 33;
    const Image img = synth(HeightPattern::noise, w, h);
    for (GradientKernel k : {GradientKernel::sobel, GradientKernel::multiscale}) {
        SCOPED_TRACE(to_string(k));
        const int r = k == GradientKernel::sobel ? 1 : 4;
        HeightToNormalOptions o;
        o.kernel = k;
        o.strength = 0.3;
        o.edge = EdgeModes(EdgeMode::wrap, EdgeMode::clamp);
        ASSERT_EQ(to_string(o.edge), "wrap,clamp");
        const Image both = fast(img, o);
        o.edge = EdgeMode::wrap;
        const Image wrap = fast(img, o);
        o.edge = EdgeMode::clamp;
        const Image clamp = fast(img, o);
        long differ_wrap = 0, differ_clamp = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c) {
                    if (y >= r && y < h - r) {
                        ASSERT_EQ(both.at(x, y, c), wrap.at(x, y, c));
                    }
                    if (x >= r && x < w - r) {
                        ASSERT_EQ(both.at(x, y, c), clamp.at(x, y, c));
                    }
                    differ_wrap += both.at(x, y, c) != wrap.at(x, y, c);
                    differ_clamp += both.at(x, y, c) != clamp.at(x, y, c);
                }
        EXPECT_GT(differ_wrap, 0) << "the top and bottom rows are clamped";
        EXPECT_GT(differ_clamp, 0) << "the left and right columns wrap";
        // Seamless across x: a roll along x commutes; along y it does not.
        o.edge = EdgeModes(EdgeMode::wrap, EdgeMode::clamp);
        const int kx = 17, ky = 9;
        const Image rx =
            from_function(w, h, [&](int x, int y) { return img.at((x - kx + w) % w, y, 0); });
        const Image ry =
            from_function(w, h, [&](int x, int y) { return img.at(x, (y - ky + h) % h, 0); });
        const Image nx = fast(rx, o), ny = fast(ry, o);
        long y_differ = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c) {
                    ASSERT_EQ(nx.at((x + kx) % w, y, c), both.at(x, y, c));
                    y_differ += ny.at(x, (y + ky) % h, c) != both.at(x, y, c);
                }
        EXPECT_GT(y_differ, 0);
        // AVX2 against baseline, and both against the float64 reference.
        for (PixelType t : {PixelType::u16, PixelType::f32}) {
            o.exec.simd = SimdMode::off;
            const PixelBuffer base = encoded(img, o, t);
            o.exec.simd = SimdMode::automatic;
            const PixelBuffer b = encoded(img, o, t);
            EXPECT_EQ(std::memcmp(b.bytes(), base.bytes(), b.size_bytes()), 0) << to_string(t);
        }
        EXPECT_LE(max_code_error(encoded(img, o, PixelType::u16), reference(img, o)), 1);
    }
}

TEST(FromHeight, EdgeModesParseAndPrintPerAxis) {
    EXPECT_EQ(parse_edge_modes("clamp"), EdgeModes(EdgeMode::clamp));
    EXPECT_EQ(parse_edge_modes("wrap,clamp"), EdgeModes(EdgeMode::wrap, EdgeMode::clamp));
    EXPECT_EQ(parse_edge_modes("mirror,wrap"), EdgeModes(EdgeMode::mirror, EdgeMode::wrap));
    for (const char* bad : {"", ",", "wrap,", ",clamp", "wrap,clamp,wrap", "wrap clamp", "Wrap"})
        EXPECT_FALSE(parse_edge_modes(bad).has_value()) << bad;
    EXPECT_EQ(to_string(EdgeModes(EdgeMode::clamp, EdgeMode::clamp)), "clamp");
    EXPECT_EQ(to_string(EdgeModes(EdgeMode::clamp, EdgeMode::mirror)), "clamp,mirror");
    HeightToNormalOptions o;
    o.edge = EdgeModes(EdgeMode::wrap, EdgeMode::clamp);
    EXPECT_NE(describe(o).find(" edge=wrap,clamp "), std::string::npos) << describe(o);
}
