// Tier 1: the speed/accuracy sweep, its outputs, the auto table, extremes.
#include <gtest/gtest.h>

#include <algorithm>

#include "bumpkit/bumpkit.hpp"
#include "run.hpp"

using namespace bumpkit;

namespace {

// The library reads no file: the table's text, named by its path.
void use_table(ShadeOptions& o, const std::string& path) {
    auto text = read_text_file(path);
    ASSERT_TRUE(text.ok()) << text.status().message();
    o.auto_table_csv = text.value();
    o.auto_table_name = path;
}

std::vector<BenchResult> small_sweep() {
    Status st;
    auto planks = read_image(test::testdata("wooden_planks_nm.png"));
    EXPECT_TRUE(planks.ok());
    BenchMap real;
    real.name = "wooden_planks_nm";
    EXPECT_TRUE(
        decode_normals(planks.value().pixels.view(), planks.value().info.type, {}, real.normals)
            .ok());
    auto maps = bench_corpus(48, {real}, &st);
    EXPECT_TRUE(st.ok()) << st.message();
    BenchOptions o;
    o.lut_sizes = {256, 4096};
    o.bits = {PolarBits::b8, PolarBits::b16};
    o.repetitions = 2;
    auto scenes = bench_scenes();
    for (auto& s : scenes)
        if (s.scene.geometry != Geometry::plane) s.scene.width = s.scene.height = 48;
    auto r = run_bench(maps, scenes, o);
    EXPECT_TRUE(r.ok()) << r.status().message();
    return r.ok() ? r.value() : std::vector<BenchResult>{};
}

}  // namespace

TEST(Bench, SweepCoversEveryConfigurationAndIsAccurate) {
    const auto rows = small_sweep();
    BenchOptions o;
    o.lut_sizes = {256, 4096};
    o.bits = {PolarBits::b8, PolarBits::b16};
    const std::size_t configs = bench_configs(o).size();
    EXPECT_EQ(configs,
              1u + 2u + 2u * 2u * 2u);  // tbn, polar x bits, polar-lut x bits x sizes x lookups
    // 5 maps x 4 scenes x configs per-map rows, then 4 scenes x configs aggregated rows.
    EXPECT_EQ(rows.size(), 5u * 4u * configs + 4u * configs);
    int fronts = 0;
    for (const BenchResult& r : rows) {
        EXPECT_EQ(r.nonfinite, 0) << r.config.name();
        EXPECT_GT(r.ns_per_pixel, 0.0);
        if (r.config.method == ShadeMethod::tbn) {
            EXPECT_LT(r.err8_max, 0.01) << r.scene << " " << r.map;
            if (r.map != "all") {
                EXPECT_DOUBLE_EQ(r.speed_vs_tbn, 1.0);
            }
        }
        if (r.config.method == ShadeMethod::polar_lut && r.config.lut_size == 4096 &&
            r.config.interp == LutInterp::linear && r.config.bits == PolarBits::b16) {
            EXPECT_LT(r.err8_max, 0.1) << r.scene << " " << r.map;
        }
        if (r.map == "all") fronts += r.pareto;
        EXPECT_LE(r.err8_mean, r.err8_p999 + 1e-12);
        EXPECT_LE(r.err8_p999, r.err8_max + 1e-12);
    }
    EXPECT_GE(fronts, 4);  // at least one front point per scene
    // 8-bit polar maps cost accuracy that 16-bit ones do not.
    auto worst = [&](PolarBits b) {
        double w = 0;
        for (const BenchResult& r : rows)
            if (r.map == "all" && r.config.method == ShadeMethod::polar && r.config.bits == b)
                w = std::max(w, r.err8_max);
        return w;
    };
    EXPECT_GT(worst(PolarBits::b8), 10 * worst(PolarBits::b16));
}

TEST(Bench, OutputsCarryEveryRow) {
    const auto rows = small_sweep();
    const std::string csv = bench_csv(rows);
    EXPECT_EQ(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')), rows.size() + 1);
    EXPECT_EQ(csv.rfind("scene,map,method,", 0), 0u);
    const std::string json = bench_json(rows, "test machine");
    EXPECT_NE(json.find("\"machine\": \"test machine\""), std::string::npos);
    EXPECT_NE(json.find("\"err8_p999\""), std::string::npos);
    const std::string svg = bench_svg(rows);
    EXPECT_EQ(svg.rfind("<svg", 0), 0u);
    EXPECT_NE(svg.find("polyline"), std::string::npos);  // the front
    const std::string table = bench_table(rows, true);
    EXPECT_NE(table.find("| plane-dir | all | tbn |"), std::string::npos);
    const std::string autotab = bench_auto_table(rows);
    EXPECT_EQ(autotab.rfind("# bumpkit auto table v2: scene,shininess,", 0), 0u);
    EXPECT_NE(autotab.find("sphere-point,64,polar-lut,4096,linear,16,"), std::string::npos);
}

TEST(Bench, AutoChoosesTheFastestConfigurationWithinTolerance) {
    // A hand-made table: auto must follow it.
    const std::string dir = test::temp_dir("bench_auto");
    const std::string path = dir + "/table.csv";
    ASSERT_TRUE(write_file(path,
                           "# test\n"
                           "plane-dir,tbn,0,linear,float,2.0,0.001\n"
                           "plane-dir,polar-lut,256,nearest,16,0.5,6.0\n"
                           "plane-dir,polar-lut,4096,linear,16,1.0,0.01\n")
                    .ok());
    Image n(8, 8, 3, 0.0f);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            n.at(x, y, 2) = 1.0f;
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    use_table(o, path);
    auto p = plan_shade(in, ShadeScene{}, o);
    ASSERT_TRUE(p.ok()) << p.status().message();
    EXPECT_EQ(p.value().method, ShadeMethod::polar_lut);
    EXPECT_EQ(p.value().lut_size, 4096);  // the 256 table is faster but outside 0.5 levels
    o.tolerance_levels = 10;
    EXPECT_EQ(plan_shade(in, ShadeScene{}, o).value().lut_size, 256);
    o.tolerance_levels = 0.001;  // tbn predicts 0.00125 (25% margin): the reference meets it
    EXPECT_EQ(plan_shade(in, ShadeScene{}, o).value().method, ShadeMethod::reference);
    ASSERT_TRUE(write_file(path, "plane-dir,fancy,0,linear,float,1,1\n").ok());
    use_table(o, path);
    EXPECT_EQ(plan_shade(in, ShadeScene{}, o).status().code(), ErrorCode::input);
    o.auto_table_csv.clear();  // the built-in table always resolves
    auto builtin = plan_shade(in, ShadeScene{}, o);
    ASSERT_TRUE(builtin.ok());
    EXPECT_NE(builtin.value().method, ShadeMethod::automatic);
}

TEST(Bench, ExtremesAreFiniteForEveryMethod) {
    const auto results = run_extremes({});
    ASSERT_EQ(results.size(), 5u);
    for (const ExtremeResult& r : results) {
        EXPECT_EQ(r.nonfinite, 0) << r.method;
        const double bound = r.method == "tbn" || r.method == "polar" ? 0.05
                             : r.method == "polar-lut K=4096 linear"  ? 0.1
                                                                      : 255.0;
        EXPECT_LT(r.worst_levels, bound) << r.method << ": " << r.worst_case;
    }
    EXPECT_NE(extremes_table(results).find("| tbn | 0 |"), std::string::npos);
}

TEST(Bench, TransformErrorsFollowTheTables) {
    const double exact =
        transform_error_deg({ShadeMethod::polar, 0, LutInterp::linear, PolarBits::f32});
    const double n256 =
        transform_error_deg({ShadeMethod::polar_lut, 256, LutInterp::nearest, PolarBits::b16});
    const double l4096 =
        transform_error_deg({ShadeMethod::polar_lut, 4096, LutInterp::linear, PolarBits::b16});
    EXPECT_LT(exact, 1e-3);
    EXPECT_GT(n256, 0.5);  // half a 1.4-degree cell
    EXPECT_LT(l4096, 1e-3);
}

TEST(Bench, BadSweepsAreRefused) {
    BenchOptions o;
    o.methods = {};
    Status st;
    auto maps = bench_corpus(16, {}, &st);
    EXPECT_EQ(run_bench(maps, bench_scenes(), o).status().code(), ErrorCode::usage);
    o = {};
    EXPECT_EQ(run_bench({}, bench_scenes(), o).status().code(), ErrorCode::usage);
}
