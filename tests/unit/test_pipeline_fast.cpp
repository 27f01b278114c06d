// The threaded, vectorized passes of issue 14 held to their references:
// encode/quantize/decode byte for byte, the angle statistics and the
// validate report to float64 loops written out here, every one the same
// for threads 1, 2 and 3 and for SIMD on and off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "bumpkit/io.hpp"
#include "select.hpp"

namespace bumpkit {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

std::vector<Execution> settings() {
    return {{1, SimdMode::automatic},
            {2, SimdMode::automatic},
            {3, SimdMode::automatic},
            {3, SimdMode::off}};
}

// Random normals of roughly unit length (some exactly unit-ish, some not),
// with zero, NaN, Inf, negative-Z and out-of-range texels mixed in.
Image noisy_normals(int w, int h, int channels, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    Image img(w, h, channels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float* p = img.view().row(y) + static_cast<std::ptrdiff_t>(x) * channels;
            float v[3] = {u(rng) * 0.5f, u(rng) * 0.5f, 0.8f + 0.2f * u(rng)};
            const int pick = (x * 7 + y * 13) % 97;
            if (pick == 0) v[0] = v[1] = v[2] = 0.0f;
            if (pick == 1) v[1] = kNan;
            if (pick == 2) v[2] = kInf;
            if (pick == 3) v[2] = -0.5f;
            if (pick == 4) v[0] = 3.0f;
            if (pick == 5) v[0] = -kInf;
            std::copy(v, v + std::min(3, channels), p);
            for (int c = 3; c < channels; ++c)
                p[c] = 0.25f;
        }
    return img;
}

bool same_bytes(const PixelBuffer& a, const PixelBuffer& b) {
    if (a.width() != b.width() || a.height() != b.height() || a.channels() != b.channels() ||
        a.type() != b.type())
        return false;
    for (int y = 0; y < a.height(); ++y)
        if (std::memcmp(a.row<std::uint8_t>(y), b.row<std::uint8_t>(y), a.row_bytes()) != 0)
            return false;
    return true;
}

bool same_floats(const Image& a, const Image& b) {
    return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
           std::memcmp(a.data(), b.data(),
                       sizeof(float) * static_cast<std::size_t>(a.width()) *
                           static_cast<std::size_t>(a.height()) *
                           static_cast<std::size_t>(a.channels())) == 0;
}

TEST(PipelineFast, EncodeNormalsIsTheReferenceByteForByte) {
    for (int channels : {3, 4}) {
        Image n = noisy_normals(67, 41, channels, 1);
        // Exact halves of a code and values just beside them.
        n.view().row(0)[0] = 1.0f / 65535.0f - 1.0f;
        n.view().row(0)[1] = std::nextafter(0.5f / 255.0f * 2.0f - 1.0f, 1.0f);
        for (PixelType t : {PixelType::u8, PixelType::u16, PixelType::f32})
            for (YConvention y : {YConvention::up, YConvention::down}) {
                const PixelBuffer ref = encode_normals_reference(n.view(), t, y);
                for (const Execution& e : settings())
                    EXPECT_TRUE(same_bytes(encode_normals(n.view(), t, y, e), ref))
                        << channels << " channels, " << to_string(t) << ", threads " << e.threads;
            }
    }
}

TEST(PipelineFast, QuantizeKeepsItsRuleForEverySetting) {
    Image img(53, 37, 2);
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(-0.5f, 1.5f);
    for (int i = 0; i < 53 * 37 * 2; ++i)
        img.data()[i] = u(rng);
    const float special[] = {kNan, kInf, -kInf, -0.0f, 0.0f, 1.0f, 0.5f / 65535.0f, 2.5f / 255.0f};
    std::copy(std::begin(special), std::end(special), img.data());
    for (PixelType t : {PixelType::u8, PixelType::u16, PixelType::f32}) {
        const float max = t == PixelType::u8 ? 255.0f : 65535.0f;
        for (const Execution& e : settings()) {
            const PixelBuffer q = quantize(img.view(), t, e);
            for (int y = 0; y < 37; ++y)
                for (int i = 0; i < 106; ++i) {
                    const float v = img.view().row(y)[i];
                    if (t == PixelType::f32) {
                        ASSERT_EQ(q.row<float>(y)[i], std::isfinite(v) ? v : 0.0f);
                        continue;
                    }
                    // The documented rule: non-finite 0, else round(clamp(v, 0, 1) * max).
                    const float c = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
                    const auto want = static_cast<unsigned>(c * max + 0.5f);
                    const unsigned got =
                        t == PixelType::u8 ? q.row<std::uint8_t>(y)[i] : q.row<std::uint16_t>(y)[i];
                    ASSERT_EQ(got, want) << "sample " << v << " threads " << e.threads;
                }
        }
    }
}

TEST(PipelineFast, DecodeNormalsIsThePerTexelFormula) {
    for (int channels : {2, 3, 4}) {
        const Image s = noisy_normals(45, 29, channels, 3);
        for (YConvention y : {YConvention::up, YConvention::down}) {
            NormalDecodeOptions o{y, channels == 2};
            Image first;
            for (const Execution& e : settings()) {
                Image out;
                ASSERT_TRUE(decode_normals(s.view(), PixelType::u16, o, out, e));
                if (first.width() == 0) {
                    first = out;
                    for (int r = 0; r < 29; ++r)
                        for (int x = 0; x < 45; ++x) {
                            const float* p = s.view().row(r) + x * channels;
                            const float* d = out.view().row(r) + 3 * x;
                            const float nx = p[0] * 2.0f - 1.0f, ny = p[1] * 2.0f - 1.0f;
                            const float sy = y == YConvention::down ? -1.0f : 1.0f;
                            EXPECT_EQ(std::memcmp(&d[0], &nx, 4), 0);
                            // Equal as numbers, NaN as NaN: the sign of a zero
                            // or NaN green is the compiler's (sy * v or -v;
                            // GCC and clang differ), and it is no normal.
                            const float want_y = sy * ny;
                            if (std::isnan(want_y))
                                EXPECT_TRUE(std::isnan(d[1]));
                            else
                                EXPECT_EQ(d[1], want_y);
                            if (channels >= 3) {
                                const float nz = p[2] * 2.0f - 1.0f;
                                EXPECT_EQ(std::memcmp(&d[2], &nz, 4), 0);
                            }
                        }
                } else {
                    EXPECT_TRUE(same_floats(out, first)) << "threads " << e.threads;
                }
            }
        }
    }
}

TEST(PipelineFast, Atan2NonnegIsLibmsWithinAnUlpOrTwo) {
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double worst = 0;
    for (int i = 0; i < 200000; ++i) {
        double s = std::abs(u(rng)), c = u(rng);
        if (i % 3 == 0) s *= 1e-9;  // tiny angles, and angles near pi
        if (i % 5 == 0) c *= 1e-8;  // near 90 degrees
        const double want = std::atan2(s, c), got = detail::atan2_nonneg(s, c);
        worst = std::max(worst, std::abs(got - want) / want);
    }
    EXPECT_LT(worst, 1e-15);
    EXPECT_EQ(detail::atan2_nonneg(0.0, 0.0), 0.0);
    EXPECT_EQ(detail::atan2_nonneg(0.0, 2.0), 0.0);
    EXPECT_DOUBLE_EQ(detail::atan2_nonneg(0.0, -2.0), 3.14159265358979323846);
    EXPECT_DOUBLE_EQ(detail::atan2_nonneg(1.0, 0.0), 3.14159265358979323846 / 2);
    EXPECT_DOUBLE_EQ(detail::atan2_nonneg(1.0, 1.0), 3.14159265358979323846 / 4);
}

TEST(PipelineFast, KthNonnegativeIsNthElement) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0.0f, 2.0f);
    for (int pattern = 0; pattern < 3; ++pattern) {
        const int w = 301, h = 77;
        std::vector<float> v(static_cast<std::size_t>(w) * h);
        for (std::size_t i = 0; i < v.size(); ++i) {
            v[i] = pattern == 0 ? u(rng) : pattern == 1 ? static_cast<float>(i % 5) : 0.0f;
            if (i % 11 == 0) v[i] = -1.0f;  // not counted
            if (i % 13 == 0) v[i] = kNan;   // not counted
        }
        std::vector<float> kept;
        for (float f : v)
            if (f >= 0.0f) kept.push_back(f);
        for (std::uint64_t k : {std::uint64_t{0}, std::uint64_t{kept.size() / 2},
                                static_cast<std::uint64_t>(static_cast<double>(kept.size()) * 0.99),
                                std::uint64_t{kept.size() - 1}}) {
            std::vector<float> sorted = kept;
            std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k),
                             sorted.end());
            for (int threads : {1, 2, 3})
                EXPECT_EQ(detail::kth_nonnegative(v.data(), w, h, k, threads),
                          sorted[static_cast<std::size_t>(k)])
                    << "pattern " << pattern << " k " << k << " threads " << threads;
        }
    }
}

TEST(PipelineFast, AngularErrorIsTheReferenceWithinRounding) {
    const Image a = noisy_normals(131, 70, 3, 6);
    Image b = noisy_normals(131, 70, 4, 7);
    const AngularError ref = angular_error_reference(a.view(), b.view());
    ASSERT_GT(ref.texels, 8000);
    ASSERT_GT(ref.skipped, 100);
    AngularError first;
    for (const Execution& e : settings()) {
        const AngularError got = angular_error(a.view(), b.view(), e);
        EXPECT_EQ(got.texels, ref.texels);
        EXPECT_EQ(got.skipped, ref.skipped);
        // Only the atan2 (1e-15 relative) and the order of the sums differ.
        EXPECT_NEAR(got.max_deg, ref.max_deg, 1e-12 * ref.max_deg);
        EXPECT_NEAR(got.mean_deg, ref.mean_deg, 1e-12 * ref.mean_deg);
        EXPECT_NEAR(got.rms_deg, ref.rms_deg, 1e-12 * ref.rms_deg);
        EXPECT_NEAR(got.p99_deg, ref.p99_deg, 1e-5 * ref.p99_deg);  // a float either way
        if (e.threads == 1) {
            first = got;
        } else {
            EXPECT_EQ(got.max_deg, first.max_deg);
            EXPECT_EQ(got.mean_deg, first.mean_deg);
            EXPECT_EQ(got.rms_deg, first.rms_deg);
            EXPECT_EQ(got.p99_deg, first.p99_deg);
        }
    }
}

TEST(PipelineFast, CompareIsTheSameForEverySettingAndMarksSkippedTexels) {
    const Image a = noisy_normals(97, 61, 3, 8);
    const Image b = noisy_normals(97, 61, 3, 9);
    const CompareInput ia{a.view(), PixelType::f32, {}}, ib{b.view(), PixelType::f32, {}};
    for (CompareAs as : {CompareAs::normals, CompareAs::image}) {
        auto first = compare_images(ia, ib, as, settings()[0]);
        ASSERT_TRUE(first);
        const CompareResult& f = first.value();
        for (const Execution& e : settings()) {
            auto r = compare_images(ia, ib, as, e);
            ASSERT_TRUE(r);
            EXPECT_TRUE(same_floats(r.value().heatmap, f.heatmap)) << "threads " << e.threads;
            EXPECT_EQ(r.value().angular.mean_deg, f.angular.mean_deg);
            EXPECT_EQ(r.value().angular.p99_deg, f.angular.p99_deg);
            EXPECT_EQ(r.value().max_levels, f.max_levels);
            for (std::size_t k = 0; k < f.channels.size(); ++k)
                EXPECT_EQ(r.value().channels[k].rms_levels, f.channels[k].rms_levels);
        }
        if (as != CompareAs::normals) continue;
        // Heat: the angle of each valid pair, 0 where both are invalid,
        // 180 where one is; the statistics agree with angular_error's reference.
        const AngularError ref = angular_error_reference(a.view(), b.view());
        EXPECT_EQ(f.angular.skipped, ref.skipped);
        EXPECT_NEAR(f.angular.mean_deg, ref.mean_deg, 1e-12 * ref.mean_deg);
        for (int y = 0; y < 61; ++y)
            for (int x = 0; x < 97; ++x) {
                const float* pa = a.view().row(y) + 3 * x;
                const float* pb = b.view().row(y) + 3 * x;
                auto ok = [](const float* p) {
                    const double px = p[0], py = p[1], pz = p[2];
                    const double l = std::sqrt(px * px + py * py + pz * pz);
                    return std::isfinite(l) && l > 0;
                };
                const float heat = f.heatmap.view().row(y)[x];
                if (ok(pa) && ok(pb)) {
                    const double va[3] = {pa[0], pa[1], pa[2]}, vb[3] = {pb[0], pb[1], pb[2]};
                    EXPECT_NEAR(heat, angle_between_deg(va, vb), 1e-4);
                } else {
                    EXPECT_EQ(heat, ok(pa) == ok(pb) ? 0.0f : 180.0f);
                }
            }
    }
}

// The float64 report written out per texel: counts, median, curl.
struct PlainReport {
    long nonfinite = 0, zero = 0, negative_z = 0, non_unit = 0;
    double median = 0, curl_up = 0, curl_down = 0;
};

PlainReport plain_validate(const Image& n, double tol) {
    PlainReport r;
    std::vector<float> lengths;
    for (int y = 0; y < n.height(); ++y)
        for (int x = 0; x < n.width(); ++x) {
            const float* p = n.view().row(y) + 3 * x;
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
                ++r.nonfinite;
                continue;
            }
            const double a = p[0], b = p[1], c = p[2];
            const double len = std::sqrt(a * a + b * b + c * c);
            lengths.push_back(static_cast<float>(len));
            if (len < 1e-6) {
                ++r.zero;
                continue;
            }
            if (p[2] < 0) ++r.negative_z;
            if (std::abs(len - 1.0) > tol) ++r.non_unit;
        }
    std::nth_element(lengths.begin(),
                     lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2),
                     lengths.end());
    r.median = lengths[lengths.size() / 2];
    for (bool up : {true, false}) {
        auto slope = [&](int x, int y, int c) {
            const float* p = n.view().row(y) + 3 * x;
            const double nz = p[2];
            if (!(nz > 1e-3) || !std::isfinite(double{p[0]}) || !std::isfinite(double{p[1]}))
                return std::nan("");
            const double ny = up ? p[1] : -p[1];
            return c == 0 ? -double{p[0]} / nz : -ny / nz;
        };
        double sum = 0;
        long count = 0;
        for (int y = 1; y + 1 < n.height(); ++y)
            for (int x = 1; x + 1 < n.width(); ++x) {
                const double c = (slope(x, y - 1, 0) - slope(x, y + 1, 0)) * 0.5 -
                                 (slope(x + 1, y, 1) - slope(x - 1, y, 1)) * 0.5;
                if (!std::isfinite(c)) continue;
                sum += c * c;
                ++count;
            }
        (up ? r.curl_up : r.curl_down) = std::sqrt(sum / static_cast<double>(count));
    }
    return r;
}

TEST(PipelineFast, ValidateIsThePlainFloat64ReportForEverySetting) {
    const Image n = noisy_normals(83, 59, 3, 10);
    const PlainReport want = plain_validate(n, 1e-4);
    ASSERT_GT(want.nonfinite, 0);
    ASSERT_GT(want.zero, 0);
    ASSERT_GT(want.negative_z, 0);
    ValidateReport first;
    for (const Execution& e : settings()) {
        auto r = validate_normal_map(n.view(), PixelType::f32, e);
        ASSERT_TRUE(r);
        const ValidateReport& v = r.value();
        EXPECT_EQ(v.nonfinite, want.nonfinite);
        EXPECT_EQ(v.zero, want.zero);
        EXPECT_EQ(v.negative_z, want.negative_z);
        EXPECT_EQ(v.non_unit, want.non_unit);
        EXPECT_EQ(v.median_length, want.median);
        EXPECT_NEAR(v.curl_up, want.curl_up, 1e-12 * want.curl_up);
        EXPECT_NEAR(v.curl_down, want.curl_down, 1e-12 * want.curl_down);
        if (e.threads == 1) {
            first = v;
        } else {
            EXPECT_EQ(v.curl_up, first.curl_up);
            EXPECT_EQ(v.curl_down, first.curl_down);
            EXPECT_TRUE(same_floats(v.findings, first.findings));
        }
    }
}

TEST(PipelineFast, ConvertIsTheSameForEverySetting) {
    const Image n = noisy_normals(71, 53, 3, 11);
    for (NormalEncoding enc :
         {NormalEncoding::rgb, NormalEncoding::rg, NormalEncoding::octahedral}) {
        ConvertOptions o;
        o.to.encoding = enc;
        o.type = PixelType::u16;
        ConvertReport first;
        PixelBuffer first_px;
        for (const Execution& e : settings()) {
            o.exec = e;
            ConvertReport r;
            auto px = convert_normals(n.view(), {}, o, &r);
            ASSERT_TRUE(px);
            if (e.threads == 1) {
                first = r;
                first_px = px.value();
                EXPECT_GT(r.zero + r.nonfinite, 0);
                // The storage error is the reference's: the input as given (+Z
                // for zero and non-finite texels; not a float rounding of its
                // normalization, issue 17 item 12) against the stored codes
                // decoded.
                Image unit(71, 53, 3), decoded;
                for (int y = 0; y < 53; ++y)
                    for (int x = 0; x < 71; ++x) {
                        const float* p = n.view().row(y) + 3 * x;
                        const double a = p[0], b = p[1], c = p[2];
                        const double len = std::sqrt(a * a + b * b + c * c);
                        const bool ok = std::isfinite(len) && len > 0.0;
                        float* u = unit.view().row(y) + 3 * x;
                        u[0] = ok ? p[0] : 0.0f;
                        u[1] = ok ? p[1] : 0.0f;
                        u[2] = ok ? p[2] : 1.0f;
                    }
                ASSERT_TRUE(
                    decode_layout(stored_samples(px.value()).view(), o.type, o.to, decoded));
                const AngularError want = angular_error_reference(unit.view(), decoded.view());
                EXPECT_EQ(r.error.texels, want.texels);
                EXPECT_NEAR(r.error.mean_deg, want.mean_deg, 1e-12 * want.mean_deg);
                EXPECT_NEAR(r.error.max_deg, want.max_deg, 1e-12 * want.max_deg);
                EXPECT_EQ(r.error.p99_deg, want.p99_deg);
                continue;
            }
            EXPECT_TRUE(same_bytes(px.value(), first_px)) << to_string(enc);
            EXPECT_EQ(r.zero, first.zero);
            EXPECT_EQ(r.nonfinite, first.nonfinite);
            EXPECT_EQ(r.renormalized, first.renormalized);
            EXPECT_EQ(r.below_horizon, first.below_horizon);
            EXPECT_EQ(r.error.mean_deg, first.error.mean_deg);
            EXPECT_EQ(r.error.p99_deg, first.error.p99_deg);
        }
    }
}

// The Turn of every table code is what the old uint64 formula gave.
TEST(PipelineFast, TurnFromRadiansKeepsTheUint64Formula) {
    auto old_turn = [](double radians) {
        double t = radians / 6.283185307179586476925286766559;
        t -= std::floor(t);
        const double scaled = std::nearbyint(t * 4294967296.0);
        return static_cast<Turn>(static_cast<std::uint64_t>(scaled) & 0xffffffffULL);
    };
    const double pi = 3.14159265358979323846;
    for (int bits : {8, 16})
        for (int code = 0; code < (1 << bits); ++code) {
            const double step = pi / std::ldexp(1.0, bits), half = std::ldexp(1.0, bits - 1);
            for (double a : {(code - half) * step, code * 2.0 * step})
                ASSERT_EQ(turn_from_radians(a), old_turn(a)) << bits << " bits, code " << code;
        }
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<double> u(-20.0, 20.0);
    for (int i = 0; i < 100000; ++i) {
        const double a = u(rng);
        ASSERT_EQ(turn_from_radians(a), old_turn(a)) << a;
    }
    EXPECT_EQ(turn_from_radians(-1e-300), old_turn(-1e-300));  // rounds up to 2^32: 0
}

// shade's per-image preparation in parallel: the render does not depend on
// the thread count or SIMD, for every method.
TEST(PipelineFast, ShadePreparationIsTheSameForEverySetting) {
    Image n = noisy_normals(64, 48, 3, 13);
    ShadeInputs in;
    in.normals = &n;
    for (ShadeMethod m : {ShadeMethod::tbn, ShadeMethod::polar, ShadeMethod::polar_lut}) {
        Image first;
        for (const Execution& e : settings()) {
            ShadeOptions o;
            o.method = m;
            o.exec = e;
            Image out;
            ASSERT_TRUE(shade(in, ShadeScene{}, o, out));
            if (first.width() == 0)
                first = out;
            else
                EXPECT_TRUE(same_floats(out, first)) << to_string(m) << " threads " << e.threads;
        }
    }
}

}  // namespace
}  // namespace bumpkit
