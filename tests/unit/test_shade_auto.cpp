// Tier 1: `--method auto` tells the truth. Its error model (shade_auto.cpp)
// predicts at least the error a configuration really makes, rendered against
// the float64 reference, on real and synthetic maps at shininess 1 to 10000;
// it honours --tolerance, falling back to reference; it reads version 1 and
// version 2 auto tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "bumpkit/bumpkit.hpp"
#include "run.hpp"
#include "shade_internal.hpp"

using namespace bumpkit;

namespace {

// The library reads no file: the table's text, named by its path.
void use_table(ShadeOptions& o, const std::string& path) {
    auto text = read_text_file(path);
    ASSERT_TRUE(text.ok()) << text.status().message();
    o.auto_table_csv = text.value();
    o.auto_table_name = path;
}

Image crop(const Image& src, int size) {
    Image out(size, size, 3);
    const int x0 = (src.width() - size) / 2, y0 = (src.height() - size) / 2;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            for (int c = 0; c < 3; ++c)
                out.at(x, y, c) = src.at(x0 + x, y0 + y, c);
    return out;
}

Image from_height(const ImageView& h, double strength) {
    HeightToNormalOptions o;
    o.strength = strength;
    Image n;
    EXPECT_TRUE(height_to_normal(h, o, n).ok());
    return n;
}

struct Map {
    std::string name;
    Image normals;
};

// Real maps from testdata (64x64 crops of the Cube 2 planks' normal map and
// of the normals of the rock height map) and synthetic ones.
std::vector<Map> maps() {
    std::vector<Map> m;
    auto nm = read_image(test::testdata("wooden_planks_nm.png"));
    EXPECT_TRUE(nm.ok());
    NormalDecodeOptions d;
    d.y = YConvention::down;  // the Cube 2 maps are DirectX
    Image planks;
    EXPECT_TRUE(decode_normals(nm.value().pixels.view(), nm.value().info.type, d, planks).ok());
    m.push_back({"planks_nm", crop(planks, 64)});
    for (const char* hm : {"rock_formation_hm.png"}) {
        auto h = read_image(test::testdata(hm));
        EXPECT_TRUE(h.ok());
        Image gray(h.value().pixels.width(), h.value().pixels.height(), 1);
        for (int y = 0; y < gray.height(); ++y)
            for (int x = 0; x < gray.width(); ++x)
                gray.at(x, y, 0) = h.value().pixels.at(x, y, 0);
        m.push_back({hm, crop(from_height(gray.view(), 2.0), 64)});
    }
    const struct {
        const char* name;
        HeightPattern pattern;
        double strength;
        int size;
    } synthetic[] = {{"bumps", HeightPattern::bumps, 0.3, 64},
                     {"steep", HeightPattern::steep, 1.0, 48}};
    for (const auto& s : synthetic) {
        SynthOptions o;
        o.pattern = s.pattern;
        o.width = o.height = s.size;
        m.push_back({s.name, from_height(synth_height(o).view(), s.strength)});
    }
    return m;
}

double max_levels(const Image& a, const Image& b) {
    double e = 0;
    EXPECT_EQ(a.sample_count(), b.sample_count());
    for (std::size_t i = 0; i < std::min(a.sample_count(), b.sample_count()); ++i)
        e = std::max(e, 255.0 * std::abs(static_cast<double>(a.data()[i]) -
                                         static_cast<double>(b.data()[i])));
    return e;
}

Image render(const ShadeInputs& in, const ShadeScene& s, ShadeOptions o,
             ShadePlan* plan = nullptr) {
    o.exec.threads = 1;  // small images: a thread pool costs more than it saves
    Image out;
    const Status st = shade(in, s, o, out, plan);
    EXPECT_TRUE(st.ok()) << st.message();
    return out;
}

// The error configuration c really makes on input `in` (a normal-map input is
// first stored at c.bits, as prepare_shade does for auto's choice), against
// the reference of the same input.
double real_error(const detail::AutoCandidate& c, const ShadeInputs& in, const ShadeScene& s,
                  const Image& reference) {
    ShadeOptions o;
    o.method = c.method;
    o.lut_size = c.lut_size ? c.lut_size : 4096;
    o.lut_interp = c.interp;
    if (c.method == ShadeMethod::tbn || in.polar) return max_levels(render(in, s, o), reference);
    PolarOptions po;
    po.bits = c.bits;
    PolarMap pm;
    EXPECT_TRUE(normals_to_polar(in.normals->view(), po, pm, nullptr).ok());
    ShadeInputs pin;
    pin.polar = &pm;
    return max_levels(render(pin, s, o), reference);
}

// The bench's four scenes, and two lit and seen from elsewhere (the table
// measured plane-dir with one light direction only).
std::vector<BenchScene> scenes() {
    auto s = bench_scenes();
    for (BenchScene& b : s)
        if (b.scene.geometry != Geometry::plane) b.scene.width = b.scene.height = 64;
    BenchScene other = s[0];
    other.name = "plane-dir, other light and view";
    other.scene.lights[0].vector = {0.55, -0.3, 0.8};
    other.scene.view = {0.15, 0.1, 1};
    s.push_back(other);
    other = s[2];
    other.name = "sphere-dir, other light";
    other.scene.lights[0].vector = {0.7, 0.6, 0.4};
    s.push_back(other);
    return s;
}

}  // namespace

// For every configuration auto can pick (every row of the built-in table that
// applies), in every scene class, at n = 1, 64, 1000 and 10000, on every
// map: predicted >= rendered error. Then auto's choice at a range of
// tolerances meets the tolerance. Normal-map inputs (storage at the row's
// bits counted) here; polar-map inputs below.
TEST(ShadeAuto, PredictionBoundsTheRenderedErrorOnNormalMaps) {
    const auto all_maps = maps();
    int checked = 0;
    double tightest = 0, over_corpus = 0;  // real / predicted; real / measured (for the docs)
    std::string worst_case;
    for (const BenchScene& bs : scenes())
        for (double n : {1.0, 64.0, 1000.0, 10000.0})
            for (const Map& m : all_maps) {
                if (m.name == "steep") continue;  // the polar-map test has it
                ShadeScene s = bs.scene;
                s.shininess = n;
                ShadeInputs in;
                in.normals = &m.normals;
                ShadeOptions ro;
                ro.method = ShadeMethod::reference;
                const Image reference = render(in, s, ro);
                ShadeOptions ao;
                auto plan = plan_shade(in, s, ao);
                ASSERT_TRUE(plan.ok());
                auto cands = detail::auto_candidates(plan.value(), s, in, ao);
                ASSERT_TRUE(cands.ok()) << cands.status().message();
                ASSERT_GE(cands.value().size(), 40u) << bs.name;
                std::vector<double> real;
                for (const auto& c : cands.value()) {
                    real.push_back(real_error(c, in, s, reference));
                    tightest = std::max(tightest, real.back() / c.predicted);
                    if (c.unit_error > 1e-3 && real.back() / c.unit_error > over_corpus) {
                        over_corpus = real.back() / c.unit_error;
                        worst_case = bs.name + " n=" + std::to_string(n) + " " + m.name + " " +
                                     detail::candidate_name(c);
                    }
                    EXPECT_GE(c.predicted, real.back()) << bs.name << " n=" << n << " " << m.name
                                                        << " " << detail::candidate_name(c);
                    ++checked;
                }
                for (double tol : {0.002, 0.02, 0.1, 0.5, 2.0}) {
                    ao.tolerance_levels = tol;
                    ShadePlan p;
                    const Image out = render(in, s, ao, &p);
                    EXPECT_LE(max_levels(out, reference), tol)
                        << bs.name << " n=" << n << " " << m.name << " tol " << tol << ": "
                        << p.why;
                }
            }
    EXPECT_GT(checked, 6 * 4 * 3 * 40);
    std::cout << "largest real / predicted error: " << tightest
              << "; largest real / corpus-measured error (above 0.001 levels): " << over_corpus
              << " (" << worst_case << ")\n";
}

// A polar-map input at 8 and 16 bits: its own bits' rows, held to the
// reference rendered from the same polar map (no storage error: the reference
// reads the same codes).
TEST(ShadeAuto, PredictionBoundsTheRenderedErrorOnPolarMaps) {
    const auto all_maps = maps();
    for (const BenchScene& bs : scenes())
        for (double n : {1.0, 64.0, 1000.0, 10000.0})
            for (std::size_t mi : {std::size_t{0}, std::size_t{3}})
                for (PolarBits bits : {PolarBits::b8, PolarBits::b16}) {
                    const Map& m = all_maps[mi];
                    PolarOptions po;
                    po.bits = bits;
                    PolarMap pm;
                    ASSERT_TRUE(normals_to_polar(m.normals.view(), po, pm, nullptr).ok());
                    ShadeScene s = bs.scene;
                    s.shininess = n;
                    ShadeInputs in;
                    in.polar = &pm;
                    ShadeOptions ro;
                    ro.method = ShadeMethod::reference;
                    const Image reference = render(in, s, ro);
                    ShadeOptions ao;
                    auto plan = plan_shade(in, s, ao);
                    ASSERT_TRUE(plan.ok());
                    auto cands = detail::auto_candidates(plan.value(), s, in, ao);
                    ASSERT_TRUE(cands.ok());
                    ASSERT_GE(cands.value().size(), 12u);  // tbn, polar, 10 polar-lut
                    for (const auto& c : cands.value()) {
                        if (c.method != ShadeMethod::tbn) {
                            EXPECT_EQ(c.bits, bits);
                        }
                        EXPECT_GE(c.predicted, real_error(c, in, s, reference))
                            << bs.name << " n=" << n << " " << m.name << " "
                            << detail::candidate_name(c);
                    }
                    for (double tol : {0.02, 0.5}) {
                        ao.tolerance_levels = tol;
                        ShadePlan p;
                        EXPECT_LE(max_levels(render(in, s, ao, &p), reference), tol) << p.why;
                    }
                }
}

// The reproduction: sphere, n = 10000, tolerance 0.02. tbn really
// errs by more than that there, so auto must not take it from the n = 64
// measurement (it did: 0.000638 levels); whatever it takes meets 0.02.
TEST(ShadeAuto, SphereAtShininess10000HonoursTheTolerance) {
    auto nm = read_image(test::testdata("wooden_planks_nm.png"));
    ASSERT_TRUE(nm.ok());
    NormalDecodeOptions d;
    d.y = YConvention::down;
    Image planks;  // the whole map, on the default 512x512 sphere: the scene
    ASSERT_TRUE(decode_normals(nm.value().pixels.view(), nm.value().info.type, d, planks).ok());
    ShadeInputs in;
    in.normals = &planks;
    ShadeScene s;
    s.geometry = Geometry::sphere;
    s.shininess = 10000;
    ShadeOptions ro;
    ro.method = ShadeMethod::reference;
    const Image reference = render(in, s, ro);
    ShadeOptions to;
    to.method = ShadeMethod::tbn;
    const double tbn_real = max_levels(render(in, s, to), reference);
    ShadeOptions ao;
    ao.tolerance_levels = 0.02;
    auto plan = plan_shade(in, s, ao);
    ASSERT_TRUE(plan.ok());
    auto cands = detail::auto_candidates(plan.value(), s, in, ao);
    ASSERT_TRUE(cands.ok());
    for (const auto& c : cands.value())
        if (c.method == ShadeMethod::tbn) {
            EXPECT_GE(c.predicted, tbn_real);
        }
    ShadePlan p;
    EXPECT_LE(max_levels(render(in, s, ao, &p), reference), 0.02) << p.why;
    if (tbn_real > 0.02) {
        EXPECT_NE(p.method, ShadeMethod::tbn) << p.why;
    }
    EXPECT_NE(p.why.find("n = 10000"), std::string::npos) << p.why;
}

// Nothing meets the tolerance: reference, said in the plan's why (the
// --explain text), and rendered as the reference.
TEST(ShadeAuto, FallsBackToReferenceAndSaysSo) {
    const std::string dir = test::temp_dir("shade_auto_fallback");
    const std::string path = dir + "/table.csv";
    ASSERT_TRUE(write_file(path,
                           "# bumpkit auto table v2: test\n"
                           "plane-dir,64,tbn,0,linear,float,2.0,0.001,0.001\n"
                           "plane-dir,64,polar-lut,4096,linear,16,1.0,0.01,0.001\n")
                    .ok());
    const Image n = crop(maps()[2].normals, 32);
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    use_table(o, path);
    o.tolerance_levels = 0.0005;
    ShadePlan p;
    const Image out = render(in, ShadeScene{}, o, &p);
    EXPECT_EQ(p.method, ShadeMethod::reference);
    EXPECT_NE(p.why.find("reference"), std::string::npos) << p.why;
    EXPECT_NE(p.why.find("0.0005"), std::string::npos) << p.why;
    // 0.001 * 1.25 (margin) + 0.00101 (float rounding at n = 64)
    EXPECT_NE(p.why.find("(the closest, tbn, predicts 0.00227)"), std::string::npos) << p.why;
    EXPECT_NE(p.explain().find(p.why), std::string::npos);
    ShadeOptions ro;
    ro.method = ShadeMethod::reference;
    EXPECT_EQ(max_levels(out, render(in, ShadeScene{}, ro)), 0.0);
    // A scene class the table has no rows for: reference too.
    ShadeScene sphere;
    sphere.geometry = Geometry::sphere;
    sphere.width = sphere.height = 16;
    EXPECT_EQ(plan_shade(in, sphere, o).value().method, ShadeMethod::reference);
    // Within the tolerance: the faster one; the storage of a normal-map
    // input is named.
    o.tolerance_levels = 0.05;
    auto q = plan_shade(in, ShadeScene{}, o);
    ASSERT_TRUE(q.ok());
    EXPECT_EQ(q.value().method, ShadeMethod::polar_lut);
    EXPECT_EQ(q.value().polar_bits, PolarBits::b16);
    EXPECT_NE(q.value().why.find("16-bit polar angles"), std::string::npos) << q.value().why;
    EXPECT_NE(q.value().explain().find("16-bit polar angles (aN, bN), a storage error of up to"),
              std::string::npos)
        << q.value().explain();
}

// The model's arithmetic: the shininess bound and the scene weights.
TEST(ShadeAuto, ErrorModelFollowsShininessAndWeights) {
    using P = std::vector<std::pair<double, double>>;
    const P pts{{1, 0.01}, {64, 0.02}, {1000, 0.3}, {10000, 2.0}};
    EXPECT_DOUBLE_EQ(detail::auto_error_at(pts, 64), 0.02);
    EXPECT_DOUBLE_EQ(detail::auto_error_at(pts, 1), 0.01);
    EXPECT_DOUBLE_EQ(detail::auto_error_at(pts, 10000), 2.0);
    EXPECT_DOUBLE_EQ(detail::auto_error_at(pts, 128), 0.04);     // 0.02 * 128 / 64 < 0.3
    EXPECT_DOUBLE_EQ(detail::auto_error_at(pts, 900), 0.28125);  // 0.02 * 900 / 64 < 0.3
    EXPECT_DOUBLE_EQ(detail::auto_error_at(pts, 999), 0.3);      // 0.02 * 999 / 64 > 0.3
    EXPECT_DOUBLE_EQ(detail::auto_error_at(pts, 100000), 20.0);  // beyond: linear in n
    // A dip in the measurements does not lower the bound (running maximum).
    const P dip{{1, 0.01}, {64, 0.5}, {1000, 0.1}};
    EXPECT_DOUBLE_EQ(detail::auto_error_at(dip, 1000), 0.5);
    // One row (a version 1 table, n = 64): the same below, linear above.
    EXPECT_DOUBLE_EQ(detail::auto_error_at({{64, 0.1}}, 1), 0.1);
    EXPECT_DOUBLE_EQ(detail::auto_error_at({{64, 0.1}}, 640), 1.0);

    ShadeScene s;
    ShadeInputs in;
    EXPECT_DOUBLE_EQ(detail::auto_scene_scale(s, in), 1.0);  // the bench scenes' weights
    // Float rounding: 4 ulp of 1 per dot product, times n for the specular term.
    for (ShadeMethod m : {ShadeMethod::tbn, ShadeMethod::polar, ShadeMethod::polar_lut}) {
        EXPECT_NEAR(detail::auto_rounding_levels(s, in, 64, m),
                    255 * 4 / 16777216.0 * (0.7 + 0.25 * 64), 1e-12);
        EXPECT_GT(detail::auto_rounding_levels(s, in, 10000, m), 0.15);  // tbn: 0.066 there
    }
    EXPECT_EQ(detail::auto_rounding_levels(s, in, 10000, ShadeMethod::reference), 0.0);
    s.lights.push_back(Light{{0, 0, 1}, {0.5, 2.0, 1.0}, 1.5});
    EXPECT_DOUBLE_EQ(detail::auto_scene_scale(s, in), 1.0 + 3.0);
    s.lights.resize(1);
    s.ks = 1.0;  // 4x the bench's ks
    EXPECT_DOUBLE_EQ(detail::auto_scene_scale(s, in), 4.0);
    s.ks = 0;
    EXPECT_DOUBLE_EQ(detail::auto_scene_scale(s, in), 1.0);
    Image albedo(4, 4, 3, 0.5f);
    albedo.at(1, 1, 2) = 3.0f;
    in.albedo = &albedo;
    EXPECT_DOUBLE_EQ(detail::auto_scene_scale(s, in), 3.0);
    // The bench scenes the table is measured in carry those weights.
    for (const BenchScene& b : bench_scenes()) {
        EXPECT_DOUBLE_EQ(b.scene.kd, 0.7);
        EXPECT_DOUBLE_EQ(b.scene.ks, 0.25);
        ASSERT_EQ(b.scene.lights.size(), 1u);
        EXPECT_DOUBLE_EQ(b.scene.lights[0].intensity, 1.0);
    }
}

// Version 1 tables (7 columns, measured at n = 64) still drive auto; their
// error is read as growing linearly above n = 64. Malformed lines are input
// errors.
TEST(ShadeAuto, ReadsVersionOneAndTwoTables) {
    const std::string dir = test::temp_dir("shade_auto_tables");
    const std::string v1 = dir + "/v1.csv", v2 = dir + "/v2.csv", bad = dir + "/bad.csv";
    ASSERT_TRUE(write_file(v1,
                           "# bumpkit auto table: scene,method,lut_size,interp,bits,ns_per_pixel,"
                           "err8_max\n"
                           "plane-dir,tbn,0,linear,float,2.0,0.001\n"
                           "plane-dir,polar-lut,4096,linear,16,1.0,0.01\n")
                    .ok());
    ASSERT_TRUE(write_file(v2,
                           "# bumpkit auto table v2: scene,shininess,method,lut_size,interp,bits,"
                           "ns_per_pixel,err8_max,err8_codes\n"
                           "plane-dir,64,tbn,0,linear,float,2.0,0.001,0.001\n"
                           "plane-dir,64,polar-lut,4096,linear,16,1.0,0.01,0.001\n"
                           "plane-dir,10000,tbn,0,linear,float,2.0,0.05,0.05\n"
                           "plane-dir,10000,polar-lut,4096,linear,16,1.0,0.9,0.6\n")
                    .ok());
    const Image n = crop(maps()[2].normals, 16);
    ShadeInputs in;
    in.normals = &n;
    ShadeScene s;
    ShadeOptions o;
    o.tolerance_levels = 0.5;
    for (const std::string& t : {v1, v2}) {
        use_table(o, t);
        s.shininess = 64;
        EXPECT_EQ(plan_shade(in, s, o).value().method, ShadeMethod::polar_lut) << t;
        s.shininess = 10000;  // v1: 0.01 * 10000 / 64 = 1.6; v2: 0.9 measured
        EXPECT_EQ(plan_shade(in, s, o).value().method, ShadeMethod::tbn) << t;
    }
    // A 16-bit polar input reads err8_codes (0.6 at n = 10000: still tbn; 0.001 at 64).
    PolarOptions po;
    po.bits = PolarBits::b16;
    PolarMap pm;
    ASSERT_TRUE(normals_to_polar(n.view(), po, pm, nullptr).ok());
    ShadeInputs pin;
    pin.polar = &pm;
    use_table(o, v2);
    o.tolerance_levels = 0.005;
    s.shininess = 64;
    EXPECT_EQ(plan_shade(pin, s, o).value().method, ShadeMethod::polar_lut);
    EXPECT_EQ(plan_shade(in, s, o).value().method, ShadeMethod::tbn);  // 0.01 with storage
    for (const char* line :
         {"plane-dir,64,fancy,0,linear,float,1,1,1\n", "plane-dir,tbn,0,linear,float,1\n",
          "plane-dir,x,tbn,0,linear,float,1,1,1\n", "plane-dir,64,tbn,0,linear,float,1,-1,1\n"}) {
        ASSERT_TRUE(write_file(bad, line).ok());
        use_table(o, bad);
        EXPECT_EQ(plan_shade(in, s, o).status().code(), ErrorCode::input) << line;
    }
}
