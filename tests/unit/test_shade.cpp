// Tier 1: shading. Analytic scenes, every method held to the float64
// reference on every test scene, extremes, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "bumpkit/bumpkit.hpp"
#include "run.hpp"
#include "scoped_env.hpp"
#include "shade_internal.hpp"
#include "sincos.hpp"

using namespace bumpkit;

namespace {

constexpr double kPi = 3.14159265358979323846;

Image flat_normals(int w, int h) {
    Image n(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            n.at(x, y, 2) = 1.0f;
    return n;
}

Image bumpy_normals(int size) {
    SynthOptions s;
    s.pattern = HeightPattern::bumps;
    s.width = s.height = size;
    HeightToNormalOptions o;
    o.strength = 0.3;
    Image n;
    EXPECT_TRUE(height_to_normal(synth_height(s).view(), o, n).ok());
    return n;
}

Image real_normals() {
    auto img = read_image(test::testdata("wooden_planks_nm.png"));
    EXPECT_TRUE(img.ok());
    NormalDecodeOptions d;
    d.y = YConvention::down;
    Image n;
    EXPECT_TRUE(decode_normals(img.value().pixels.view(), img.value().info.type, d, n).ok());
    return n;
}

Image render(const Image& normals, const ShadeScene& scene, ShadeMethod m, int threads = 0,
             SimdMode simd = SimdMode::automatic) {
    ShadeInputs in;
    in.normals = &normals;
    ShadeOptions o;
    o.method = m;
    o.exec.threads = threads;
    o.exec.simd = simd;
    Image out;
    const Status s = shade(in, scene, o, out);
    EXPECT_TRUE(s.ok()) << s.message();
    return out;
}

// Largest difference in 8-bit levels of the display-referred (sRGB) result,
// which is what a user sees; and of the linear values (x255).
double max_levels(const Image& a, const Image& b) {
    double worst = 0;
    EXPECT_EQ(a.sample_count(), b.sample_count());
    for (std::size_t i = 0; i < std::min(a.sample_count(), b.sample_count()); ++i)
        worst = std::max(worst, 255.0 * std::abs(static_cast<double>(a.data()[i]) -
                                                 static_cast<double>(b.data()[i])));
    return worst;
}

bool all_finite(const Image& img) {
    for (std::size_t i = 0; i < img.sample_count(); ++i)
        if (!std::isfinite(img.data()[i])) return false;
    return true;
}

std::vector<ShadeMethod> fast_methods() {
    return {ShadeMethod::tbn, ShadeMethod::polar, ShadeMethod::polar_lut};
}

}  // namespace

TEST(Shade, FlatMapLightAlongZGivesKdPlusKs) {
    // Flat normal map, light and view along +Z: L.N' = H.N' = 1 everywhere,
    // so every pixel is ambient + I (kd + ks).
    const Image n = flat_normals(37, 23);
    ShadeScene s;
    s.lights = {Light{{0, 0, 1}, {1, 1, 1}, 0.8}};
    s.kd = 0.6;
    s.ks = 0.3;
    s.ambient = {0.05, 0.05, 0.05};
    for (ShadeMethod m :
         {ShadeMethod::reference, ShadeMethod::tbn, ShadeMethod::polar, ShadeMethod::polar_lut}) {
        const Image out = render(n, s, m);
        ASSERT_EQ(out.width(), 37);
        for (std::size_t i = 0; i < out.sample_count(); ++i)
            ASSERT_NEAR(out.data()[i], 0.05 + 0.8 * (0.6 + 0.3), 1e-6) << to_string(m);
    }
}

TEST(Shade, SphereWithFlatMapIsPlainPhongOfTheSphere) {
    // A flat map on the sphere shades like the sphere's own normals.
    const Image n = flat_normals(64, 32);
    ShadeScene s;
    s.geometry = Geometry::sphere;
    s.width = s.height = 96;
    s.lights = {Light{{0.3, 0.4, 1.0}, {1, 1, 1}, 1.0}};
    s.ambient = {0, 0, 0};
    s.background = {0, 0, 0};
    s.kd = 1.0;
    s.ks = 0.5;
    s.shininess = 20;
    const double l = std::sqrt(0.09 + 0.16 + 1.0);
    const double L[3] = {0.3 / l, 0.4 / l, 1.0 / l};
    double H[3] = {L[0], L[1], L[2] + 1.0};
    const double hl = std::sqrt(H[0] * H[0] + H[1] * H[1] + H[2] * H[2]);
    for (double& c : H)
        c /= hl;
    for (ShadeMethod m :
         {ShadeMethod::reference, ShadeMethod::tbn, ShadeMethod::polar, ShadeMethod::polar_lut}) {
        const Image out = render(n, s, m);
        double worst = 0;
        for (int y = 0; y < 96; ++y)
            for (int x = 0; x < 96; ++x) {
                const double X = ((x + 0.5) / 96 * 2 - 1) * 1.05,
                             Y = (1 - (y + 0.5) / 96 * 2) * 1.05;
                const double r2 = X * X + Y * Y;
                double expect = 0;
                if (r2 < 1) {
                    const double N[3] = {X, Y, std::sqrt(1 - r2)};
                    const double d = N[0] * L[0] + N[1] * L[1] + N[2] * L[2];
                    const double h = N[0] * H[0] + N[1] * H[1] + N[2] * H[2];
                    if (d > 0) expect = d + 0.5 * std::pow(std::max(0.0, h), 20.0);
                }
                worst = std::max(worst, std::abs(static_cast<double>(out.at(x, y, 0)) - expect));
            }
        EXPECT_LT(worst, 2e-5) << to_string(m);
    }
}

TEST(Shade, EveryMethodMatchesTheReferenceOnEveryScene) {
    // Stated tolerances (linear output, x255 levels; measured 0.002 tbn/polar,
    // 0.03 polar-lut with the default linear 4096 table).
    const Image maps[] = {real_normals(), bumpy_normals(128)};
    struct Scene {
        const char* name;
        ShadeScene s;
    };
    std::vector<Scene> scenes;
    for (Geometry g : {Geometry::plane, Geometry::sphere, Geometry::cylinder})
        for (LightType lt : {LightType::directional, LightType::point})
            for (Projection pr : {Projection::ortho, Projection::perspective}) {
                ShadeScene s;
                s.geometry = g;
                s.light_type = lt;
                s.projection = pr;
                if (g != Geometry::plane) s.width = s.height = 128;
                s.lights = {
                    Light{lt == LightType::point ? Vec3{-1.2, 1.5, 2.0} : Vec3{-0.4, 0.5, 1.0},
                          {1, 0.9, 0.8},
                          1.0},
                    Light{lt == LightType::point ? Vec3{2.0, -0.5, 1.5} : Vec3{0.6, -0.2, 0.7},
                          {0.2, 0.3, 0.5},
                          0.7}};
                s.shininess = 48;
                scenes.push_back({"", s});
            }
    for (const Image& n : maps)
        for (const Scene& sc : scenes) {
            const Image ref = render(n, sc.s, ShadeMethod::reference);
            for (ShadeMethod m : fast_methods()) {
                const double tol = m == ShadeMethod::polar_lut ? 0.1 : 0.01;
                EXPECT_LT(max_levels(render(n, sc.s, m), ref), tol)
                    << to_string(m) << " " << to_string(sc.s.geometry) << " "
                    << to_string(sc.s.light_type) << " " << to_string(sc.s.projection);
            }
        }
}

TEST(Shade, PolarMapInputMatchesNormalMapInput) {
    // The same normals through a 16-bit polar map: within the storage error.
    const Image n = real_normals();
    PolarMap p;
    PolarOptions po;
    ASSERT_TRUE(normals_to_polar(n.view(), po, p, nullptr).ok());
    ShadeScene s;
    for (ShadeMethod m :
         {ShadeMethod::reference, ShadeMethod::tbn, ShadeMethod::polar, ShadeMethod::polar_lut}) {
        ShadeInputs in;
        in.polar = &p;
        ShadeOptions o;
        o.method = m;
        Image a;
        ASSERT_TRUE(shade(in, s, o, a).ok());
        EXPECT_LT(max_levels(a, render(n, s, ShadeMethod::reference)), 0.05) << to_string(m);
    }
}

TEST(Shade, LutSizeAndInterpolationTradeAccuracy) {
    const Image n = real_normals();
    ShadeScene s;
    s.shininess = 256;
    const Image ref = render(n, s, ShadeMethod::reference);
    auto err = [&](int size, LutInterp interp) {
        ShadeInputs in;
        in.normals = &n;
        ShadeOptions o;
        o.method = ShadeMethod::polar_lut;
        o.lut_size = size;
        o.lut_interp = interp;
        Image out;
        EXPECT_TRUE(shade(in, s, o, out).ok());
        return max_levels(out, ref);
    };
    const double n256 = err(256, LutInterp::nearest), l4096 = err(4096, LutInterp::linear);
    EXPECT_GT(n256, 1.0);   // nearest 256 is visibly off
    EXPECT_LT(l4096, 0.1);  // linear 4096 is not
    EXPECT_GT(n256, 20 * l4096);
}

TEST(Shade, ExtremesNeverProduceNaN) {
    const float nan = std::nanf("");
    // Map texels at the poles, on the seam, zero, NaN.
    Image n(8, 1, 3);
    const float v[8][3] = {{0, 1, 0}, {0, -1, 0},  {-1e-7f, 0, -1}, {1e-7f, 0, -1},
                           {0, 0, 0}, {nan, 0, 1}, {1, 0, 0},       {0, 0, 1}};
    for (int x = 0; x < 8; ++x)
        for (int c = 0; c < 3; ++c)
            n.at(x, 0, c) = v[x][c];
    for (Geometry g : {Geometry::plane, Geometry::sphere, Geometry::cylinder})
        for (const Vec3 light : {Vec3{0, 0, -1}, Vec3{1, 0, 1e-9}, Vec3{0, 0, 1}, Vec3{0, 1, 0}})
            for (double shin : {1.0, 64.0, 10000.0})
                for (ShadeMethod m : {ShadeMethod::reference, ShadeMethod::tbn, ShadeMethod::polar,
                                      ShadeMethod::polar_lut}) {
                    ShadeScene s;
                    s.geometry = g;
                    s.width = g == Geometry::plane ? 8 : 64;
                    s.height = g == Geometry::plane ? 1 : 64;
                    s.lights = {Light{light, {1, 1, 1}, 1}};
                    s.view = {0, 0, 1};
                    s.shininess = shin;
                    const Image out = render(n, s, m);
                    ASSERT_TRUE(all_finite(out)) << to_string(m) << " " << to_string(g);
                }
    // L = -V: zero half vector, defined result.
    ShadeScene s;
    s.lights = {Light{{0, 0.6, 0.8}, {1, 1, 1}, 1}};
    s.view = {0, -0.6, -0.8};
    for (ShadeMethod m :
         {ShadeMethod::reference, ShadeMethod::tbn, ShadeMethod::polar, ShadeMethod::polar_lut})
        EXPECT_TRUE(all_finite(render(n, s, m))) << to_string(m);
}

TEST(Shade, LightBehindTheSurfaceGivesAmbientOnly) {
    const Image n = bumpy_normals(32);
    ShadeScene s;
    s.lights = {Light{{0.2, 0.1, -1}, {1, 1, 1}, 1}};
    s.ambient = {0.1, 0.2, 0.3};
    for (ShadeMethod m :
         {ShadeMethod::reference, ShadeMethod::tbn, ShadeMethod::polar, ShadeMethod::polar_lut}) {
        const Image out = render(n, s, m);
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x)
                ASSERT_NEAR(out.at(x, y, 2), 0.3f, 1e-6f) << to_string(m);
    }
}

TEST(Shade, BackgroundAndTransparency) {
    const Image n = flat_normals(16, 16);
    ShadeScene s;
    s.geometry = Geometry::sphere;
    s.width = s.height = 32;
    s.background = {0.25, 0.5, 0.75};
    for (ShadeMethod m : {ShadeMethod::reference, ShadeMethod::tbn, ShadeMethod::polar_lut}) {
        const Image out = render(n, s, m);
        EXPECT_EQ(out.channels(), 3);
        EXPECT_FLOAT_EQ(out.at(0, 0, 1), 0.5f) << to_string(m);  // corner: outside the sphere
        s.transparent_background = true;
        const Image t = render(n, s, m);
        EXPECT_EQ(t.channels(), 4);
        EXPECT_EQ(t.at(0, 0, 3), 0.0f);
        EXPECT_EQ(t.at(16, 16, 3), 1.0f);
        s.transparent_background = false;
    }
}

TEST(Shade, IdenticalForEveryThreadCountAndSimdSetting) {
    const Image n = real_normals();
    for (Geometry g : {Geometry::plane, Geometry::sphere})
        for (ShadeMethod m : fast_methods()) {
            ShadeScene s;
            s.geometry = g;
            const Image base = render(n, s, m, 1, SimdMode::off);
            for (int threads : {2, 3})
                for (SimdMode simd : {SimdMode::automatic, SimdMode::off}) {
                    const Image out = render(n, s, m, threads, simd);
                    ASSERT_EQ(out.sample_count(), base.sample_count());
                    EXPECT_EQ(std::memcmp(out.data(), base.data(), base.sample_count() * 4), 0)
                        << to_string(m) << " " << to_string(g) << " " << threads;
                }
        }
}

TEST(Shade, PlanComputesOnlyWhatTheSceneNeeds) {
    const Image n = flat_normals(8, 8);
    ShadeInputs in;
    in.normals = &n;
    ShadeScene s;
    ShadeOptions o;
    o.method = ShadeMethod::polar_lut;
    auto p = plan_shade(in, s, o);
    ASSERT_TRUE(p.ok());
    EXPECT_TRUE(p.value().identity_frame);
    EXPECT_FALSE(p.value().light_per_pixel);
    EXPECT_TRUE(p.value().specular);
    EXPECT_EQ(p.value().ops.lookups, 4);  // sin/cos aN, cos(bL - bN), cos(bH - bN)
    EXPECT_EQ(p.value().ops.trig, 0);
    s.ks = 0;  // no specular: no half vector
    p = plan_shade(in, s, o);
    EXPECT_FALSE(p.value().specular);
    EXPECT_EQ(p.value().ops.lookups, 3);
    EXPECT_EQ(p.value().explain().find("half vectors"), std::string::npos);
    s.light_type = LightType::point;
    p = plan_shade(in, s, o);
    EXPECT_TRUE(p.value().light_per_pixel);
    // Per-pixel L: normalized (sqrt, div); its polar sines and cosines are its
    // components, so no atan2 and no further lookups.
    EXPECT_EQ(p.value().ops.sqrt, 1);
    EXPECT_EQ(p.value().ops.trig, 0);
    EXPECT_EQ(p.value().ops.lookups, 4);  // sin/cos aN, sin/cos bN
    s.geometry = Geometry::sphere;
    p = plan_shade(in, s, o);
    EXPECT_FALSE(p.value().identity_frame);
    EXPECT_NE(p.value().explain().find("geometry buffer"), std::string::npos);
    o.method = ShadeMethod::automatic;
    p = plan_shade(in, s, o);
    EXPECT_NE(p.value().method, ShadeMethod::automatic);
    EXPECT_NE(p.value().method, ShadeMethod::reference);
}

TEST(Shade, BadScenesAreUsageErrors) {
    const Image n = flat_normals(4, 4);
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    auto code = [&](const ShadeScene& s) {
        Image out;
        return shade(in, s, o, out).code();
    };
    ShadeScene s;
    s.lights = {Light{{0, 0, 0}, {1, 1, 1}, 1}};
    EXPECT_EQ(code(s), ErrorCode::usage);  // zero-length light
    s = {};
    s.view = {0, 0, 0};
    EXPECT_EQ(code(s), ErrorCode::usage);
    s = {};
    s.shininess = -1;
    EXPECT_EQ(code(s), ErrorCode::usage);
    s = {};
    s.kd = -0.5;
    EXPECT_EQ(code(s), ErrorCode::usage);
    s = {};
    s.lights = {};
    EXPECT_EQ(code(s), ErrorCode::usage);
    s = {};
    o.lut_size = 1000;
    EXPECT_EQ(code(s), ErrorCode::usage);
}

TEST(Parse, VectorsAndSizes) {
    EXPECT_TRUE(parse_vec3("1,2,3").has_value());
    EXPECT_DOUBLE_EQ(parse_vec3(" -0.5, 2e1 ,3 ")->y, 20.0);
    for (const char* bad : {"1,2", "1,2,3,4", "", "a,b,c", "1,,3", "nan,0,0", "inf,0,0", "1,2,3,"})
        EXPECT_FALSE(parse_vec3(bad).has_value()) << bad;
    EXPECT_DOUBLE_EQ(parse_rgb("0.5")->z, 0.5);
    EXPECT_FALSE(parse_rgb("0.5,1").has_value());
    EXPECT_EQ(parse_size("640x480")->second, 480);
    EXPECT_EQ(parse_size("256")->first, 256);
    for (const char* bad : {"0x4", "4x", "x4", "-4", "100000", "4x4x4", "4.5"})
        EXPECT_FALSE(parse_size(bad).has_value()) << bad;
    EXPECT_DOUBLE_EQ(parse_pair("2,3")->second, 3.0);
    (void)kPi;
}

// --- the kernels' building blocks (private headers) ----------------------------

namespace {

// The body is inlined into both builds; only pointers cross into the AVX2
// function (clang refuses 256-bit vector arguments between functions of
// different targets).
BUMPKIT_INLINE void sincos_body(const float* x, float* s, float* c) {
    detail::v8::F vs, vc;
    detail::v8::sincos(detail::v8::load(x), vs, vc);
    detail::v8::store(s, vs);
    detail::v8::store(c, vc);
}
void sincos_baseline(const float* x, float* s, float* c) {
    sincos_body(x, s, c);
}
BUMPKIT_TARGET_AVX2 void sincos_avx2(const float* x, float* s, float* c) {
    sincos_body(x, s, c);
}

}  // namespace

TEST(Shade, VectorSinCosMatchesFloat64) {
    // v8::sincos (the polar method's sin/cos) against std::sin/cos in double
    // over |x| <= 8192 (the kernels pass |x| <= 2 pi): absolute error at most
    // 1.2e-7 (measured 7.8e-8); the AVX2 build gives the same bits.
    const bool avx2 = simd_available();
    double worst = 0, worst_small = 0;
    for (const double range : {2 * kPi, 8192.0}) {
        const int n = 1 << 21;
        for (int i = 0; i < n; i += 8) {
            float x[8], s[8], c[8], s2[8], c2[8];
            for (int k = 0; k < 8; ++k)
                x[k] = static_cast<float>(-range + 2 * range * (i + k) / n);
            sincos_baseline(x, s, c);
            if (avx2) {
                sincos_avx2(x, s2, c2);
                ASSERT_EQ(std::memcmp(s, s2, sizeof s), 0) << x[0];
                ASSERT_EQ(std::memcmp(c, c2, sizeof c), 0) << x[0];
            }
            for (int k = 0; k < 8; ++k) {
                const double e = std::max(std::abs(double{s[k]} - std::sin(double{x[k]})),
                                          std::abs(double{c[k]} - std::cos(double{x[k]})));
                worst = std::max(worst, e);
                if (range < 10) worst_small = std::max(worst_small, e);
            }
        }
    }
    EXPECT_LT(worst, 1.2e-7);
    EXPECT_LT(worst_small, 1.0e-7);
    EXPECT_GT(worst, 1e-9);  // the measurement measures something (float results)
    // Exact points and non-finite input.
    const float half_pi = static_cast<float>(kPi / 2), pi = static_cast<float>(kPi);
    float x[8] = {0, half_pi, -half_pi, pi, 1e-30f, -0.0f, std::nanf(""), INFINITY};
    float s[8], c[8];
    sincos_baseline(x, s, c);
    EXPECT_EQ(s[0], 0.0f);
    EXPECT_EQ(c[0], 1.0f);
    EXPECT_NEAR(s[1], 1.0f, 1e-7f);
    EXPECT_NEAR(s[2], -1.0f, 1e-7f);
    EXPECT_NEAR(c[3], -1.0f, 1e-7f);
    EXPECT_EQ(s[4], 1e-30f);
    EXPECT_TRUE(std::isnan(s[6]) && std::isnan(c[6]));
    EXPECT_TRUE(std::isnan(s[7]) && std::isnan(c[7]));
}

TEST(Shade, GeometryBufferMatchesSurfaceAt) {
    // build_geometry (no per-pixel trig, polynomial angles with an exact
    // fallback near texel edges) against surface_at (std::atan2 in double):
    // every texel index equal, the frame within float rounding, positions
    // the same floats.
    struct Case {
        Geometry g;
        int w, h, map_w, map_h;
        double tu, tv;
    };
    const Case cases[] = {{Geometry::sphere, 301, 203, 64, 32, 1, 1},
                          {Geometry::sphere, 512, 512, 4096, 2048, 4, 4},
                          // Texels far smaller than a pixel: the polynomial's
                          // error (8e-9 rad) spans texel edges, so most pixels
                          // take the exact path.
                          {Geometry::sphere, 96, 96, 4096, 2048, 10000, 10000},
                          {Geometry::sphere, 190, 257, 37, 41, 1, 1},
                          {Geometry::cylinder, 257, 190, 128, 64, 2, 1},
                          {Geometry::plane, 100, 80, 64, 64, 1, 1},
                          {Geometry::plane, 64, 64, 64, 64, 3, 2}};
    for (const Case& k : cases) {
        detail::ShadeSetup s;
        s.scene.geometry = k.g;
        s.scene.tile_u = k.tu;
        s.scene.tile_v = k.tv;
        s.scene.light_type = LightType::point;
        s.plan.width = k.w;
        s.plan.height = k.h;
        s.plan.identity_frame = k.g == Geometry::plane;
        s.plan.light_per_pixel = true;
        s.map_w = k.map_w;
        s.map_h = k.map_h;
        s.aspect = static_cast<double>(k.w) / k.h;
        const detail::GeometryBuffer g = detail::build_geometry(s, 2);
        ASSERT_FALSE(g.direct);
        int covered = 0;
        double worst = 0;
        for (int y = 0; y < k.h; ++y)
            for (int x = 0; x < k.w; ++x) {
                const detail::SurfacePoint sp = detail::surface_at(s, x, y);
                const std::size_t i = static_cast<std::size_t>(y * k.w + x);
                ASSERT_EQ(g.texel[i], sp.covered ? sp.texel : -1)
                    << to_string(k.g) << " " << x << "," << y;
                ASSERT_EQ(g.px[i], static_cast<float>(sp.p[0]));
                ASSERT_EQ(g.py[i], static_cast<float>(sp.p[1]));
                ASSERT_EQ(g.pz[i], static_cast<float>(sp.p[2]));
                if (!sp.covered || k.g == Geometry::plane) continue;
                ++covered;
                const auto row = static_cast<std::size_t>(y);
                worst = std::max({worst, std::abs(double{g.sin_a[row]} - std::sin(sp.a)),
                                  std::abs(double{g.cos_a[row]} - std::cos(sp.a)),
                                  std::abs(double{g.sin_b[i]} - std::sin(sp.b)),
                                  std::abs(double{g.cos_b[i]} - std::cos(sp.b))});
            }
        EXPECT_LT(worst, 1.2e-7) << to_string(k.g);
        if (k.g != Geometry::plane) {
            EXPECT_GT(covered, k.w * k.h / 4);
        }
    }
    // The plane at the map's size: texel = pixel, positions per column and row.
    detail::ShadeSetup s;
    s.plan.width = 40;
    s.plan.height = 30;
    s.plan.light_per_pixel = true;
    s.map_w = 40;
    s.map_h = 30;
    s.aspect = 40.0 / 30;
    const detail::GeometryBuffer g = detail::build_geometry(s, 1);
    ASSERT_TRUE(g.direct);
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            const detail::SurfacePoint sp = detail::surface_at(s, x, y);
            ASSERT_EQ(sp.texel, y * 40 + x);
            ASSERT_EQ(g.col_px[static_cast<std::size_t>(x)], static_cast<float>(sp.p[0]));
            ASSERT_EQ(g.row_py[static_cast<std::size_t>(y)], static_cast<float>(sp.p[1]));
        }
}

TEST(Shade, UnitMapsAreReadInPlace) {
    // A map whose texels are unit length to float rounding is read in place
    // by tbn (no copy); the same map scaled by 2 is normalized into a copy.
    // polar reads the float polar map it converts to in place.
    // Both renders agree to float rounding, on every geometry, with a width
    // that is not a multiple of 8 (the kernels' tail).
    Image unit = bumpy_normals(61);
    Image twice = unit;
    for (int y = 0; y < unit.height(); ++y)
        for (int x = 0; x < unit.width(); ++x) {
            double v[3], l = 0;
            for (int c = 0; c < 3; ++c)
                v[c] = unit.at(x, y, c), l += v[c] * v[c];
            for (int c = 0; c < 3; ++c) {
                unit.at(x, y, c) = static_cast<float>(v[c] / std::sqrt(l));
                twice.at(x, y, c) = 2 * unit.at(x, y, c);
            }
        }
    for (Geometry g : {Geometry::plane, Geometry::sphere})
        for (LightType lt : {LightType::directional, LightType::point}) {
            ShadeScene s;
            s.geometry = g;
            s.light_type = lt;
            if (lt == LightType::point) s.lights[0].vector = {-1.2, 1.5, 2.0};
            if (g != Geometry::plane) s.width = s.height = 45;
            const Image a = render(unit, s, ShadeMethod::tbn),
                        b = render(twice, s, ShadeMethod::tbn);
            ASSERT_EQ(a.sample_count(), b.sample_count());
            double worst = 0;
            for (std::size_t i = 0; i < a.sample_count(); ++i)
                worst = std::max(worst, std::abs(double{a.data()[i]} - double{b.data()[i]}));
            EXPECT_LT(worst, 2e-6) << to_string(g) << " " << to_string(lt);
            const Image ref = render(unit, s, ShadeMethod::reference);
            EXPECT_LT(max_levels(a, ref), 0.01);
            // polar reads its float angles in place too (the converted map).
            EXPECT_LT(max_levels(render(unit, s, ShadeMethod::polar), ref), 0.01)
                << to_string(g) << " " << to_string(lt);
        }
}

TEST(Shade, FastUnitNormalsMatchTheDoublePath) {
    // unit_normals (float estimate + a Newton step in double) against
    // detail::normalized in double rounded to float: at most 1 ulp, and equal
    // for all but a handful of components; zero, huge, tiny and non-finite
    // texels take the double path (+Z for zero and non-finite).
    const int w = 203, h = 67;
    Image n(w, h, 3);
    std::uint32_t state = 12345;
    auto next = [&] {
        state = state * 1664525u + 1013904223u;
        return static_cast<float>(state >> 8) / 16777216.0f * 2 - 1;  // [-1, 1)
    };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                n.at(x, y, c) = next() * (y % 7 == 0 ? 1e5f : 1.0f);
    const float odd[][3] = {{0, 0, 0},         {std::nanf(""), 0, 1}, {INFINITY, 0, 0},
                            {1e30f, 0, 1e30f}, {1e-30f, 2e-30f, 0},   {0, 0, -1}};
    for (int i = 0; i < 6; ++i)
        for (int c = 0; c < 3; ++c)
            n.at(5 + 8 * i, 3, c) = odd[i][c];
    const std::size_t count = static_cast<std::size_t>(w) * h;
    std::vector<float> nx(count), ny(count), nz(count);
    detail::unit_normals(n.view(), Execution{}, nx.data(), ny.data(), nz.data());
    int differ = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Vec3 e =
                detail::normalized({n.at(x, y, 0), n.at(x, y, 1), n.at(x, y, 2)}, {0, 0, 1});
            const std::size_t i = static_cast<std::size_t>(y * w + x);
            const float got[3] = {nx[i], ny[i], nz[i]};
            const double want[3] = {e.x, e.y, e.z};
            for (int c = 0; c < 3; ++c) {
                const float wf = static_cast<float>(want[c]);
                if (got[c] == wf) continue;
                ++differ;
                EXPECT_TRUE(got[c] == std::nextafter(wf, 2.0f) ||
                            got[c] == std::nextafter(wf, -2.0f))
                    << x << "," << y << " " << got[c] << " vs " << wf;
            }
        }
    EXPECT_LE(differ, 3);
}

TEST(Shade, StreamedOutputIsIdentical) {
    // Outputs far beyond the caches are written with streaming stores
    // (staged per 128 pixels); forced on and off here, on a width that is
    // neither a multiple of 8 nor of 128, every fast method, both builds:
    // the same bits.
    const Image n = bumpy_normals(301);
    for (Geometry g : {Geometry::plane, Geometry::sphere})
        for (ShadeMethod m : fast_methods())
            for (SimdMode simd : {SimdMode::automatic, SimdMode::off}) {
                ShadeScene s;
                s.geometry = g;
                if (g != Geometry::plane) s.width = 259, s.height = 77;
                Image plain, streamed;
                {
                    const test::ScopedEnv env("BUMPKIT_SHADE_STREAM", "0");
                    plain = render(n, s, m, 2, simd);
                }
                {
                    const test::ScopedEnv env("BUMPKIT_SHADE_STREAM", "1");
                    streamed = render(n, s, m, 2, simd);
                }
                ASSERT_EQ(plain.sample_count(), streamed.sample_count());
                EXPECT_EQ(std::memcmp(plain.data(), streamed.data(), plain.sample_count() * 4), 0)
                    << to_string(m) << " " << to_string(g);
            }
}
