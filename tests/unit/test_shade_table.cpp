// Tier 1: polar-table. The exact table held to the float64 reference on the
// same polar map (float rounding), its display bytes to the float path's, the
// interpolated table to its stated bound, and the scenes it cannot serve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "bumpkit/bumpkit.hpp"
#include "shade_support.hpp"

using namespace bumpkit;

namespace {

Image bumpy_normals(int size) {
    return test::synth_normals(HeightPattern::bumps, size, 0.6);
}

// Random unit normals (hemisphere Nz >= 0, or the whole sphere).
Image random_normals(int size, bool sphere, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> g;
    Image n(size, size, 3);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            float v[3] = {g(rng), g(rng), g(rng)};
            if (!sphere) v[2] = std::fabs(v[2]);
            for (int k = 0; k < 3; ++k)
                n.at(x, y, k) = v[k];
        }
    return n;
}

PolarMap to_polar(const Image& n, PolarBits bits, BRange range = BRange::automatic) {
    PolarOptions po;
    po.bits = bits;
    po.b_range = range;
    PolarMap p;
    EXPECT_TRUE(normals_to_polar(n.view(), po, p, nullptr).ok());
    return p;
}

Image albedo_map(int size) {
    Image a(size, size, 3);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            for (int k = 0; k < 3; ++k)
                a.at(x, y, k) = 0.2f + 0.6f * static_cast<float>((x * (k + 1) + y * 7) % 17) / 16;
    return a;
}

Image shade_with(ShadeInputs in, const ShadeScene& s, ShadeMethod m, ShadePlan* plan = nullptr,
                 int threads = 0, int axis = 0) {
    ShadeOptions o;
    o.method = m;
    o.exec.threads = threads;
    o.table_axis = axis;
    Image out;
    const Status st = shade(in, s, o, out, plan);
    EXPECT_TRUE(st.ok()) << st.message();
    return out;
}

double max_levels(const Image& a, const Image& b) {
    return test::max_linear_levels(a, b);
}

bool same_bits(const Image& a, const Image& b) {
    return a.sample_count() == b.sample_count() &&
           std::memcmp(a.data(), b.data(), a.sample_count() * sizeof(float)) == 0;
}

std::vector<ShadeScene> table_scenes() {
    std::vector<ShadeScene> out;
    ShadeScene s;  // the default: one light, n = 64
    out.push_back(s);
    s.lights = {Light{{-0.4, 0.5, 1.0}, {1, 0.9, 0.8}, 1.0},
                Light{{0.6, -0.2, 0.7}, {0.2, 0.3, 0.5}, 0.7},
                Light{{0.1, 0.9, 0.3}, {0.9, 0.2, 0.1}, 0.5},
                Light{{0.3, 0.2, -1.0}, {1, 1, 1}, 2.0}};  // the last is below the plane
    s.shininess = 10000.5;                                 // a costly non-integer power
    s.view = {0.2, -0.1, 1};
    s.ambient = {0.05, 0.04, 0.03};
    out.push_back(s);
    s = {};
    s.ks = 0;  // diffuse only
    s.tile_u = 2, s.tile_v = 3;
    out.push_back(s);
    s = {};
    s.width = 50, s.height = 37;  // another size: texels through the plane's mapping
    s.transparent_background = true;
    s.shininess = 7.25;
    out.push_back(s);
    return out;
}

}  // namespace

TEST(ShadeTable, ExactTableIsTheReferenceUpToFloatRounding) {
    const Image normals[] = {bumpy_normals(64), random_normals(64, true, 3)};
    const Image albedo = albedo_map(64);
    Image gloss(64, 64, 1);
    for (std::size_t i = 0; i < gloss.sample_count(); ++i)
        gloss.data()[i] = static_cast<float>(i % 13) / 12.0f;
    for (const Image& n : normals)
        for (PolarBits bits : {PolarBits::b8, PolarBits::b10}) {
            const PolarMap p = to_polar(n, bits);
            for (const ShadeScene& s : table_scenes())
                for (int aux = 0; aux < 4; ++aux) {
                    ShadeInputs in;
                    in.polar = &p;
                    if (aux & 1) in.albedo = &albedo;
                    if (aux & 2) in.gloss = &gloss;
                    ShadePlan plan;
                    const Image ref = shade_with(in, s, ShadeMethod::reference);
                    const Image table = shade_with(in, s, ShadeMethod::polar_table, &plan);
                    EXPECT_EQ(plan.method, ShadeMethod::polar_table);
                    EXPECT_FALSE(plan.table_interpolated);
                    EXPECT_LE(max_levels(table, ref), 1e-4)
                        << to_string(bits) << " aux " << aux << " n " << s.shininess;
                    // Without albedo and gloss an entry is the reference's very
                    // number: the same bits.
                    if (aux == 0) {
                        EXPECT_TRUE(same_bits(table, ref)) << to_string(bits);
                    }
                    // Any thread count: the same bits.
                    EXPECT_TRUE(
                        same_bits(table, shade_with(in, s, ShadeMethod::polar_table, nullptr, 1)));
                }
        }
}

TEST(ShadeTable, DisplayBytesEqualTheFloatPath) {
    auto color = ColorConfig::builtin();
    ASSERT_TRUE(color.ok());
    const Image n = random_normals(64, false, 5);
    const Image albedo = albedo_map(64);
    for (PolarBits bits : {PolarBits::b8, PolarBits::b10}) {
        const PolarMap p = to_polar(n, bits);
        for (const ShadeScene& s : table_scenes())
            for (PixelType type : {PixelType::u8, PixelType::u16})
                for (bool with_albedo : {false, true}) {
                    ShadeInputs in;
                    in.polar = &p;
                    if (with_albedo) in.albedo = &albedo;
                    ShadeOptions o;
                    o.method = ShadeMethod::polar_table;
                    auto prepared = prepare_shade(in, s, o);
                    ASSERT_TRUE(prepared.ok());
                    // No albedo: straight from the table; albedo: render, convert.
                    EXPECT_EQ(prepared.value().display_from_table(), !with_albedo);
                    Image linear;
                    ASSERT_TRUE(prepared.value().render(linear).ok());
                    PixelBuffer expected, direct;
                    ASSERT_TRUE(color.value()
                                    .convert_to_buffer(linear.view(), color.value().scene_linear(),
                                                       "sRGB texture", type, expected)
                                    .ok());
                    ASSERT_TRUE(prepared.value()
                                    .render_display(color.value(), "sRGB texture", type, direct)
                                    .ok());
                    ASSERT_EQ(direct.size_bytes(), expected.size_bytes());
                    EXPECT_EQ(direct.channels(), linear.channels());
                    EXPECT_EQ(std::memcmp(direct.bytes(), expected.bytes(), direct.size_bytes()), 0)
                        << to_string(bits) << " " << to_string(type) << " albedo " << with_albedo
                        << " n " << s.shininess;
                }
    }
}

TEST(ShadeTable, NormalMapInputIsTheTableOfItsPolarCodes) {
    // A normal map is stored as table_bits codes first: the result is the
    // exact table of that polar map, and its error against the reference on
    // the normal map stays within the plan's storage bound.
    const Image n = bumpy_normals(64);
    for (PolarBits bits : {PolarBits::b8, PolarBits::b10})
        for (double shininess : {64.0, 10000.0}) {
            ShadeScene s;
            s.shininess = shininess;
            ShadeInputs in;
            in.normals = &n;
            ShadeOptions o;
            o.method = ShadeMethod::polar_table;
            o.table_bits = bits;
            Image table;
            ShadePlan plan;
            ASSERT_TRUE(shade(in, s, o, table, &plan).ok());
            EXPECT_EQ(plan.polar_bits, bits);
            EXPECT_GT(plan.storage_bound_levels, 0);
            const PolarMap p = to_polar(n, bits);
            ShadeInputs pin;
            pin.polar = &p;
            EXPECT_TRUE(same_bits(table, shade_with(pin, s, ShadeMethod::reference)));
            const double err = max_levels(table, shade_with(in, s, ShadeMethod::reference));
            EXPECT_LE(err, plan.storage_bound_levels) << to_string(bits) << " n " << shininess;
            EXPECT_GT(err, 0);  // the storage error is real
        }
    // 10 bits by default.
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    o.method = ShadeMethod::polar_table;
    auto plan = plan_shade(in, ShadeScene{}, o);
    ASSERT_TRUE(plan.ok());
    EXPECT_EQ(plan.value().polar_bits, PolarBits::b10);
    EXPECT_NE(plan.value().explain().find("10-bit polar codes"), std::string::npos);
}

TEST(ShadeTable, InterpolatedTableStaysWithinItsBound) {
    // 16-bit (half range) and float (periodic) maps of random normals: the
    // measured error against the reference on the same map is within the
    // plan's bound, and shrinks as the grid grows.
    const Image hemi = random_normals(96, false, 11), sphere = random_normals(96, true, 12);
    struct Case {
        const Image* n;
        PolarBits bits;
    };
    for (const Case& c :
         {Case{&hemi, PolarBits::b16}, Case{&sphere, PolarBits::f32}, Case{&hemi, PolarBits::b12}})
        for (double shininess : {1.0, 1.5, 8.0, 64.0, 1000.0}) {
            const PolarMap p = to_polar(*c.n, c.bits);
            ShadeInputs in;
            in.polar = &p;
            ShadeScene s;
            s.shininess = shininess;
            s.lights.push_back(Light{{0.6, -0.2, 0.7}, {0.2, 0.3, 0.5}, 0.7});
            const Image ref = shade_with(in, s, ShadeMethod::reference);
            double previous = 1e9;
            for (int axis : {64, 256, 512}) {
                ShadePlan plan;
                const Image t = shade_with(in, s, ShadeMethod::polar_table, &plan, 0, axis);
                EXPECT_TRUE(plan.table_interpolated);
                EXPECT_EQ(plan.table_axis, axis);
                const double err = max_levels(t, ref);
                EXPECT_LE(err, plan.table_bound_levels)
                    << to_string(c.bits) << " n " << shininess << " axis " << axis;
                EXPECT_LT(err, previous * 1.05) << "axis " << axis;
                previous = err;
            }
        }
    // The size follows the shininess when not given.
    const PolarMap p = to_polar(hemi, PolarBits::b16);
    ShadeInputs in;
    in.polar = &p;
    ShadeOptions o;
    o.method = ShadeMethod::polar_table;
    ShadeScene s;
    s.shininess = 4;
    const int low = plan_shade(in, s, o).value().table_axis;
    s.shininess = 10000;
    const int high = plan_shade(in, s, o).value().table_axis;
    EXPECT_LT(low, high);
    EXPECT_GE(low, 256);
    EXPECT_LE(high, 2048);
}

TEST(ShadeTable, ScenesThatAreNotTableAbleAreUsageErrors) {
    const Image n = bumpy_normals(16);
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    o.method = ShadeMethod::polar_table;
    auto why = [&](const ShadeScene& s) {
        auto p = plan_shade(in, s, o);
        EXPECT_FALSE(p.ok());
        EXPECT_EQ(p.status().code(), ErrorCode::usage);
        return p.ok() ? std::string() : p.status().message();
    };
    ShadeScene s;
    s.geometry = Geometry::sphere;
    EXPECT_NE(why(s).find("sphere geometry"), std::string::npos);
    s = {};
    s.geometry = Geometry::cylinder;
    EXPECT_NE(why(s).find("cylinder geometry"), std::string::npos);
    s = {};
    s.light_type = LightType::point;
    EXPECT_NE(why(s).find("point lights"), std::string::npos);
    s = {};
    s.projection = Projection::perspective;
    EXPECT_NE(why(s).find("perspective"), std::string::npos);
    s = {};
    o.table_bits = PolarBits::b12;
    EXPECT_NE(why(s).find("8 or 10"), std::string::npos);
    o.table_bits = PolarBits::b10;
    o.table_axis = 5;
    EXPECT_NE(why(s).find("ShadeOptions::table_axis"), std::string::npos);  // the field
    // A plane at the defaults is table-able, and the plan says how.
    o.table_axis = 0;
    auto p = plan_shade(in, s, o);
    ASSERT_TRUE(p.ok());
    const std::string text = p.value().explain();
    EXPECT_NE(text.find("lighting table of 1048576 entries"), std::string::npos) << text;
    EXPECT_NE(text.find("one table lookup"), std::string::npos) << text;
}

TEST(ShadeTable, OddWidthsAndLargeOutputsGiveTheReferencesBits) {
    // Rows are written 4 pixels at a time (a width not a multiple of 4 ends
    // in single pixels), and an output of 8 MiB or more is streamed past the
    // caches: both hold the reference's bits.
    for (const auto& [w, h] : {std::pair{63, 17}, std::pair{1101, 700}}) {
        Image n(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                n.at(x, y, 0) = std::sin(0.37f * static_cast<float>(x)) * 0.5f;
                n.at(x, y, 1) = std::cos(0.23f * static_cast<float>(y)) * 0.5f;
                n.at(x, y, 2) = 1.0f;
            }
        const PolarMap p = to_polar(n, PolarBits::b8);
        ShadeInputs in;
        in.polar = &p;
        ShadeScene s;
        const Image table = shade_with(in, s, ShadeMethod::polar_table);
        EXPECT_TRUE(same_bits(table, shade_with(in, s, ShadeMethod::reference))) << w << "x" << h;
    }
}

// auto takes polar-table where the scene allows it, its predicted error
// (float rounding on 8/10-bit codes) meets the tolerance and the image is
// at least the size where it outruns tbn; else what the measured table says.
TEST(ShadeTable, AutoTakesTheTableWhereItPays) {
    const PolarMap big = to_polar(bumpy_normals(1024), PolarBits::b8);
    const PolarMap small = to_polar(bumpy_normals(256), PolarBits::b8);
    ShadeOptions o;
    o.method = ShadeMethod::automatic;
    ShadeInputs in;
    in.polar = &big;
    auto p = plan_shade(in, ShadeScene{}, o);
    ASSERT_TRUE(p.ok()) << p.status().message();
    EXPECT_EQ(p.value().method, ShadeMethod::polar_table) << p.value().why;
    EXPECT_NE(p.value().why.find("polar-table"), std::string::npos);
    ShadeScene sphere;
    sphere.geometry = Geometry::sphere;
    auto curved = plan_shade(in, sphere, o);
    ASSERT_TRUE(curved.ok());
    EXPECT_NE(curved.value().method, ShadeMethod::polar_table);
    o.tolerance_levels = 1e-5;  // below float rounding's 1e-4 allowance
    auto strict = plan_shade(in, ShadeScene{}, o);
    ASSERT_TRUE(strict.ok());
    EXPECT_NE(strict.value().method, ShadeMethod::polar_table);
    o.tolerance_levels = 0.5;
    in.polar = &small;
    auto tiny = plan_shade(in, ShadeScene{}, o);
    ASSERT_TRUE(tiny.ok());
    EXPECT_NE(tiny.value().method, ShadeMethod::polar_table) << "256^2: the table costs more";
}
