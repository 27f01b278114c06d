// Tier 1: to-height on analytic fields: round trips through from-height
// (periodic and Neumann), a non-integrable field, a flat map, and the FFT/DCT
// fast path held to the float64 conjugate-gradient reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <utility>

#include "bumpkit/bumpkit.hpp"
#include "fit.hpp"

using namespace bumpkit;

namespace {

constexpr double kPi = 3.14159265358979323846;

Image field(int w, int h, const std::function<double(int, int)>& f) {
    Image img(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            img.at(x, y, 0) = static_cast<float>(f(x, y));
    return img;
}

Image normals_of(const Image& height, EdgeModes edge) {
    HeightToNormalOptions o;
    o.edge = edge;
    Image n;
    const Status s = height_to_normal(height.view(), o, n);
    EXPECT_TRUE(s.ok()) << s.message();
    return n;
}

// Normals from analytic slopes (height units per texel, q down the rows) by
// from-height's formula at its default gain, Y-up.
Image normals_from_slopes(int w, int h, const std::function<double(int, int)>& p,
                          const std::function<double(int, int)>& q) {
    const double k = kDefaultStrength * w;
    Image n(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double v[3] = {-k * p(x, y), k * q(x, y), 1.0};
            const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + 1.0);
            for (int c = 0; c < 3; ++c)
                n.at(x, y, c) = static_cast<float>(v[c] / len);
        }
    return n;
}

Image heights_of(const Image& normals, const NormalToHeightOptions& o,
                 NormalToHeightReport* report = nullptr) {
    Image h;
    const Status s = normals_to_height(normals.view(), o, h, report);
    EXPECT_TRUE(s.ok()) << s.message();
    return h;
}

std::vector<double> samples(const Image& im) {
    return std::vector<double>(im.data(), im.data() + im.sample_count());
}

// The round-trip error up to offset and scale (tests/support/fit.hpp).
test::Fit fit(const Image& want, const Image& got) {
    return test::fit_offset_scale(samples(want), samples(got));
}

NormalToHeightOptions with(EdgeModes edge, HeightRange range = HeightRange::normalize) {
    NormalToHeightOptions o;
    o.edge = edge;
    o.range = range;
    return o;
}

// The single modes and the per-axis pairs (issue 17, item 10).
const EdgeModes kEdgeSets[] = {EdgeMode::wrap, EdgeMode::clamp,
                               EdgeModes(EdgeMode::wrap, EdgeMode::clamp),
                               EdgeModes(EdgeMode::clamp, EdgeMode::wrap)};

}  // namespace

// A single 2-D Fourier mode survives from-height + to-height exactly up to
// scale: the misfit is float rounding (measured 2.4e-8 of the range, stated
// bound 1e-6), and the residual is zero up to rounding (measured 7.9e-8).
TEST(ToHeight, PeriodicSinusoidRoundTrip) {
    const Image h = field(64, 48, [](int x, int y) {
        return 0.5 + 0.4 * std::sin(2 * kPi * 3 * x / 64.0) * std::cos(2 * kPi * 2 * y / 48.0);
    });
    NormalToHeightReport r;
    const Image back = heights_of(normals_of(h, EdgeMode::wrap), with(EdgeMode::wrap), &r);
    const test::Fit f = fit(h, back);
    EXPECT_GT(f.scale, 0.9);  // normalized to 0..1 like the input's 0.1..0.9 / 0.8
    EXPECT_LT(f.error, 1e-6);
    EXPECT_EQ(r.solver, "fft-periodic");
    EXPECT_LT(r.residual_relative, 1e-5);
    EXPECT_EQ(r.clamped_nz, 0);
}

// Along x with the Sobel kernel the amplitude comes back as cos^2(w / 2) of the
// original in raw units (to_height.hpp), with the sign of the original.
TEST(ToHeight, RawRangeRecoversAmplitude) {
    const int w = 64, periods = 4;
    const Image h =
        field(w, 8, [&](int x, int) { return 0.5 + 0.3 * std::sin(2 * kPi * periods * x / w); });
    NormalToHeightReport r;
    const Image back =
        heights_of(normals_of(h, EdgeMode::wrap), with(EdgeMode::wrap, HeightRange::raw), &r);
    const double omega = 2 * kPi * periods / w, c = std::cos(omega / 2);
    EXPECT_NEAR(r.raw_range / 0.6, c * c, 1e-4);
    const test::Fit f = fit(h, back);
    EXPECT_NEAR(f.scale, c * c, 1e-4);
    EXPECT_LT(f.error, 1e-6);
    EXPECT_EQ(*std::min_element(back.data(), back.data() + back.sample_count()), 0.0f);
}

// A Gaussian bump that does not tile, with clamped edges both ways: the
// Neumann (DCT) solve recovers it within 0.15% of its range, rms (measured
// 0.077%: the bump's finest detail is what the Sobel kernel smooths; the
// periodic solve of the same normals measures 0.12%).
TEST(ToHeight, NeumannGaussianRoundTrip) {
    const Image h = field(72, 64, [](int x, int y) {
        const double dx = x - 40.0, dy = y - 28.0;
        return 0.1 + 0.8 * std::exp(-(dx * dx + dy * dy) / (2 * 9.0 * 9.0));
    });
    NormalToHeightReport r;
    const Image back = heights_of(normals_of(h, EdgeMode::clamp), with(EdgeMode::clamp), &r);
    const test::Fit f = fit(h, back);
    EXPECT_GT(f.scale, 0.9);
    EXPECT_LT(f.error, 1.5e-3);
    EXPECT_EQ(r.solver, "dct-neumann");
    // Periodic solve of the same non-tiling normals is worse: the bump's
    // slopes do not sum to zero across the seams.
    const test::Fit wrapped =
        fit(h, heights_of(normals_of(h, EdgeMode::clamp), with(EdgeMode::wrap)));
    EXPECT_GT(wrapped.error, f.error);
}

// A ramp (no periodic height has a constant slope) is exact with Neumann;
// its constant slopes integrate to nothing with the periodic solve.
TEST(ToHeight, NeumannRampIsExact) {
    const Image n = normals_from_slopes(
        40, 30, [](int, int) { return 0.01; }, [](int, int) { return -0.02; });
    const Image h = field(40, 30, [](int x, int y) { return 0.01 * x - 0.02 * y; });
    NormalToHeightReport r;
    const Image back = heights_of(n, with(EdgeMode::clamp, HeightRange::raw), &r);
    const test::Fit f = fit(h, back);
    EXPECT_NEAR(f.scale, 1.0, 1e-5);
    EXPECT_LT(f.error, 1e-6);
    EXPECT_NEAR(r.raw_range, 0.01 * 39 + 0.02 * 29, 1e-5);
    EXPECT_LT(r.residual_relative, 1e-5);
    heights_of(n, with(EdgeMode::wrap), &r);
    EXPECT_LT(r.raw_range, 1e-9);
    EXPECT_GT(r.residual_relative, 0.99);
}

// A rotational slope field (p, q) = (-dy, dx) has curl everywhere and no
// height explains it: the residual stays near the slopes' own rms.
TEST(ToHeight, CurlFieldLeavesResidual) {
    const Image n = normals_from_slopes(
        32, 32, [](int, int y) { return -(y - 15.5) * 0.01; },
        [](int x, int) { return (x - 15.5) * 0.01; });
    NormalToHeightReport r;
    heights_of(n, with(EdgeMode::clamp), &r);
    EXPECT_GT(r.residual_relative, 0.9);
    EXPECT_GT(r.residual_rms, 0.005);
}

TEST(ToHeight, FlatMapGivesConstantHeight) {
    for (EdgeMode edge : {EdgeMode::wrap, EdgeMode::clamp}) {
        Image n(17, 9, 3);
        for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 17; ++x)
                n.at(x, y, 2) = 1.0f;
        NormalToHeightReport r;
        const Image h = heights_of(n, with(edge), &r);
        for (std::size_t i = 0; i < h.sample_count(); ++i)
            ASSERT_EQ(h.data()[i], 0.0f);
        EXPECT_EQ(r.raw_range, 0.0);
        EXPECT_EQ(r.residual_rms, 0.0);
    }
}

// The fast path against the float64 CG reference on a non-integrable input
// (random-looking normals, so the residual is large too), both solvers:
// within 1e-6 of the range (measured 4.5e-8 and 3.4e-8, float rounding).
TEST(ToHeight, FastPathMatchesReference) {
    for (const auto& [w, h] : {std::pair{23, 17}, std::pair{24, 16}})
        for (const EdgeModes edge : kEdgeSets) {
            Image n(w, h, 3);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    n.at(x, y, 0) = static_cast<float>(0.4 * std::sin(x * 1.7 + y * 0.3));
                    n.at(x, y, 1) = static_cast<float>(0.3 * std::cos(x * 0.5 - y * 2.1));
                    n.at(x, y, 2) = 0.8f;
                }
            const NormalToHeightOptions o = with(edge, HeightRange::raw);
            std::vector<double> ref;
            ASSERT_TRUE(normals_to_height_reference(n.view(), o, ref).ok());
            const std::vector<double> fast = samples(heights_of(n, o));
            ASSERT_EQ(fast.size(), ref.size());
            double mean = 0, worst = 0;
            for (double v : fast)
                mean += v;
            mean /= static_cast<double>(fast.size());
            for (std::size_t i = 0; i < ref.size(); ++i)
                worst = std::max(worst, std::abs(fast[i] - mean - ref[i]));
            const auto [lo, hi] = std::minmax_element(ref.begin(), ref.end());
            EXPECT_GT(*hi - *lo, 0.5);
            EXPECT_LT(worst, 1e-6 * (*hi - *lo)) << to_string(edge);
        }
}

// Degenerate sizes (one row, one column, one texel) solve like any other:
// the fast path matches the reference and a 1-D ramp comes back exactly.
TEST(ToHeight, OneRowOneColumnOneTexel) {
    for (const auto& [w, h] : {std::pair{1, 1}, std::pair{1, 9}, std::pair{9, 1}, std::pair{2, 2}})
        for (const EdgeModes edge : kEdgeSets) {
            SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + " " + to_string(edge));
            const Image n = normals_from_slopes(
                w, h, [](int x, int) { return 0.01 * (x + 1); },
                [](int, int y) { return -0.02 * (y + 1); });
            std::vector<double> ref;
            ASSERT_TRUE(
                normals_to_height_reference(n.view(), with(edge, HeightRange::raw), ref).ok());
            const std::vector<double> fast = samples(heights_of(n, with(edge, HeightRange::raw)));
            ASSERT_EQ(fast.size(), ref.size());
            double mean = 0;
            for (double v : fast)
                mean += v;
            mean /= static_cast<double>(fast.size());
            for (std::size_t i = 0; i < fast.size(); ++i)
                EXPECT_NEAR(fast[i] - mean, ref[i], 1e-6);
        }
    // 9x1 with Neumann edges: the edges' mean slopes are 0.015, 0.025, ...
    const Image n = normals_from_slopes(
        9, 1, [](int x, int) { return 0.01 * (x + 1); }, [](int, int) { return 0.0; });
    const std::vector<double> h = samples(heights_of(n, with(EdgeMode::clamp, HeightRange::raw)));
    for (int x = 0; x + 1 < 9; ++x)
        EXPECT_NEAR(h[static_cast<std::size_t>(x) + 1] - h[static_cast<std::size_t>(x)],
                    0.01 * (x + 1.5), 1e-6);
}

// Normals at or below the horizon and NaN/zero normals give finite heights.
TEST(ToHeight, ExtremeNormalsStayFinite) {
    Image n(8, 8, 3);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            n.at(x, y, 2) = 1.0f;
    n.at(1, 1, 0) = 1.0f;
    n.at(1, 1, 2) = 0.0f;   // on the horizon
    n.at(2, 2, 2) = -1.0f;  // below it
    n.at(3, 3, 0) = std::nanf("");
    n.at(4, 4, 2) = 0.0f;  // zero length
    n.at(5, 5, 0) = 3e38f;
    for (EdgeMode edge : {EdgeMode::wrap, EdgeMode::mirror}) {
        NormalToHeightReport r;
        const Image h = heights_of(n, with(edge), &r);
        for (std::size_t i = 0; i < h.sample_count(); ++i)
            ASSERT_TRUE(std::isfinite(h.data()[i]));
        EXPECT_EQ(r.clamped_nz, 3);  // (1,1), (2,2), (5,5)
        EXPECT_EQ(r.flat_fallback, 2);
        EXPECT_TRUE(std::isfinite(r.residual_rms));
    }
}

TEST(ToHeight, StrengthScalesRawHeights) {
    const Image h =
        field(32, 32, [](int x, int) { return 0.5 + 0.2 * std::sin(2 * kPi * x / 32); });
    const Image n = normals_of(h, EdgeMode::wrap);
    NormalToHeightOptions o = with(EdgeMode::wrap, HeightRange::raw);
    NormalToHeightReport a, b;
    heights_of(n, o, &a);
    o.strength *= 2;  // twice the gain: half the slopes
    heights_of(n, o, &b);
    EXPECT_NEAR(b.raw_range, a.raw_range / 2, 1e-9);
    o.texel_strength = kDefaultStrength * 32;  // the same gain as the default
    heights_of(n, o, &b);
    EXPECT_NEAR(b.raw_range, a.raw_range, 1e-12);
}

TEST(ToHeight, Deterministic) {
    const Image n = normals_of(
        field(50, 30, [](int x, int y) { return std::sin(x * 0.3) * std::cos(y * 0.2); }),
        EdgeMode::wrap);
    const Image a = heights_of(n, with(EdgeMode::wrap)), b = heights_of(n, with(EdgeMode::wrap));
    EXPECT_TRUE(std::equal(a.data(), a.data() + a.sample_count(), b.data()));
}

TEST(ToHeight, BadInputs) {
    Image h;
    EXPECT_EQ(normals_to_height(Image().view(), {}, h).code(), ErrorCode::input);
    EXPECT_EQ(normals_to_height(Image(4, 4, 2).view(), {}, h).code(), ErrorCode::usage);
    NormalToHeightOptions zero;
    zero.strength = 0;
    EXPECT_EQ(normals_to_height(Image(4, 4, 3).view(), zero, h).code(), ErrorCode::usage);
    zero.texel_strength = std::nan("");
    std::vector<double> ref;
    EXPECT_EQ(normals_to_height_reference(Image(4, 4, 3).view(), zero, ref).code(),
              ErrorCode::usage);
    EXPECT_EQ(parse_enum<HeightRange>("raw"), HeightRange::raw);
    EXPECT_EQ(to_string(HeightRange::normalize), "normalize");
    EXPECT_EQ(describe(NormalToHeightOptions{}), "strength=0.03125 edge=wrap range=normalize");
}

// Issue 17, item 10: a latitude-longitude height map (periodic across x, not
// down y) comes back from its wrap,clamp normals with wrap,clamp: the solver
// is periodic along x and Neumann along y. Wrap on both axes (which assumes
// the poles meet) fits far worse; rolling the normals along x rolls the
// heights, which clamp on both axes (cutting the map at x = 0) does not.
TEST(ToHeight, PerAxisEdgesSolvePeriodicAcrossAndNeumannDown) {
    const int w = 64, h = 40;
    const Image height = field(w, h, [&](int x, int y) {
        const double u = 2 * kPi * x / w, v = (y + 0.5) / h;
        return 0.5 + 0.2 * std::sin(u) * v + 0.3 * v * v + 0.1 * std::cos(2 * u);
    });
    const EdgeModes latlong(EdgeMode::wrap, EdgeMode::clamp);
    const Image n = normals_of(height, latlong);
    NormalToHeightReport r;
    const Image got = heights_of(n, with(latlong), &r);
    EXPECT_EQ(r.solver, "fft-x-dct-y");
    const double misfit = fit(height, got).error;
    const double wrap_misfit = fit(height, heights_of(n, with(EdgeMode::wrap))).error;
    std::printf("to-height lat-long misfit: wrap,clamp %.2e, wrap %.2e\n", misfit, wrap_misfit);
    EXPECT_LT(misfit, 0.01);
    EXPECT_GT(wrap_misfit, 10 * misfit);
    // Seamless across x: rolling the normals along x rolls the heights. On
    // a field with curl (noise added), where the edge set decides the
    // least-squares answer.
    const int kx = 21;
    Image noisy = n, rolled(w, h, 3);
    for (int i = 0; i < w * h; ++i)
        for (int c = 0; c < 2; ++c)
            noisy.data()[3 * i + c] +=
                0.05f * static_cast<float>(std::sin(i * 12.9898 + c * 78.233));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                rolled.at((x + kx) % w, y, c) = noisy.at(x, y, c);
    for (const EdgeModes e : {latlong, EdgeModes(EdgeMode::clamp)}) {
        const Image a = heights_of(noisy, with(e)), b = heights_of(rolled, with(e));
        double worst = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                worst = std::max(
                    worst, std::abs(double(b.at((x + kx) % w, y, 0)) - double(a.at(x, y, 0))));
        if (e == latlong)
            EXPECT_LT(worst, 1e-5);
        else
            EXPECT_GT(worst, 1e-3) << "clamp cuts the map at x = 0";
    }
    heights_of(n, with(EdgeModes(EdgeMode::clamp, EdgeMode::wrap)), &r);
    EXPECT_EQ(r.solver, "dct-x-fft-y");
    EXPECT_EQ(describe(with(latlong)), "strength=0.03125 edge=wrap,clamp range=normalize");
}
