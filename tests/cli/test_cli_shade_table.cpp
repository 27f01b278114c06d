// Tier 3: bumpkit shade --method polar-table end to end. Inputs: the real
// normal map testdata/wooden_planks_nm.png (600x600, --y down) and polar maps
// made from it with `bumpkit polar` (8 and 16 bits); previews 64x64 (the
// plane's texel mapping) or the map's own size.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using namespace bumpkit::test;

namespace {

std::string wood() {
    return testdata("wooden_planks_nm.png");
}

// A polar map of the wood normals at `bits` ("8", "16").
const std::string& wood_polar(const std::string& bits) {
    static std::map<std::string, std::string> made;
    auto it = made.find(bits);
    if (it != made.end()) return it->second;
    const std::string p = temp_dir("shade_table_polar_" + bits) + "/wood_polar.png";
    const RunResult r =
        run_bumpkit({"polar", wood(), "-o", p, "--y", "down", "--bits", bits, "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return made.emplace(bits, p).first->second;
}

Image pixels(const std::string& path) {
    auto img = read_image(path);
    EXPECT_TRUE(img.ok()) << img.status().message();
    return img.ok() ? std::move(img.value().pixels) : Image();
}

// Largest difference of two images' samples, times `scale`.
double max_diff(const Image& a, const Image& b, double scale) {
    if (a.sample_count() != b.sample_count() || a.sample_count() == 0) return 1e9;
    double worst = 0;
    for (std::size_t i = 0; i < a.sample_count(); ++i)
        worst = std::max(worst, scale * std::abs(static_cast<double>(a.data()[i]) -
                                                 static_cast<double>(b.data()[i])));
    return worst;
}

}  // namespace

// On a polar map the table is the reference on that map: the same 8-bit
// bytes (written straight from the table) and the same float samples.
TEST(CliShadeTable, PolarMapGivesTheReferencesPixels) {
    const std::string dir = temp_dir("shade_table_polar");
    const std::string p8 = wood_polar("8");
    const Args lights{"--light",   "-0.4,0.5,1",    "--light",     "0.6,-0.2,0.7", "--light-color",
                      "1,0.9,0.8", "--light-color", "0.2,0.3,0.5", "--shininess",  "200.5"};
    auto run = [&](const std::string& method, const std::string& out, const Args& more) {
        Args a{"shade", p8, "-o", dir + "/" + out, "--method", method, "--explain"};
        a.insert(a.end(), lights.begin(), lights.end());
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    const auto r = run_all({
        run("polar-table", "t.png", {}),
        run("reference", "r.png", {}),
        run("polar-table", "t.exr", {"--depth", "float"}),
        run("reference", "r.exr", {"--depth", "float"}),
        run("polar-table", "t64.png", {"--size", "64x48", "--tile", "2,3"}),
        run("reference", "r64.png", {"--size", "64x48", "--tile", "2,3"}),
        run("polar-table", "t16.png", {"--depth", "16"}),
        run("reference", "r16.png", {"--depth", "16"}),
    });
    for (const RunResult& x : r)
        ASSERT_EQ(x.exit_code, 0) << x.err;
    EXPECT_EQ(max_diff(pixels(dir + "/t.png"), pixels(dir + "/r.png"), 255), 0);
    EXPECT_EQ(max_diff(pixels(dir + "/t.exr"), pixels(dir + "/r.exr"), 255), 0);
    EXPECT_EQ(max_diff(pixels(dir + "/t64.png"), pixels(dir + "/r64.png"), 255), 0);
    EXPECT_EQ(max_diff(pixels(dir + "/t16.png"), pixels(dir + "/r16.png"), 65535), 0);
    // The plan: the table, its entries, and the 8/16-bit path straight from it.
    EXPECT_NE(r[0].err.find("plan: method polar-table (requested)"), std::string::npos) << r[0].err;
    EXPECT_NE(r[0].err.find("lighting table of 65536 entries"), std::string::npos) << r[0].err;
    EXPECT_NE(r[0].err.find("one table lookup"), std::string::npos) << r[0].err;
    EXPECT_NE(r[0].err.find("float rounding"), std::string::npos) << r[0].err;
    EXPECT_NE(r[0].err.find("straight from the table"), std::string::npos) << r[0].err;
    EXPECT_NE(r[6].err.find("straight from the table"), std::string::npos) << r[6].err;
    EXPECT_EQ(r[2].err.find("straight from the table"), std::string::npos) << r[2].err;
    EXPECT_NE(r[0].out.find("method polar-table"), std::string::npos) << r[0].out;
}

// A normal map is stored as polar codes first (10 bits unless --table-bits
// 8): the error against the reference on the normal map is that storage
// error, within the bound the plan states.
TEST(CliShadeTable, NormalMapInputCarriesItsStorageError) {
    const std::string dir = temp_dir("shade_table_normals");
    auto run = [&](const std::string& out, const Args& more) {
        Args a{"shade", wood(), "--y", "down", "-o", dir + "/" + out};
        if (out.ends_with(".exr")) a.insert(a.end(), {"--depth", "float"});
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    const auto r = run_all({
        run("t10.exr", {"--method", "polar-table", "--explain"}),
        run("t8.exr", {"--method", "polar-table", "--table-bits", "8", "--explain"}),
        run("r.exr", {"--method", "reference"}),
        run("t8.png", {"--method", "polar-table", "--table-bits", "8"}),
    });
    for (const RunResult& x : r)
        ASSERT_EQ(x.exit_code, 0) << x.err;
    EXPECT_NE(r[0].err.find("normal map -> 10-bit polar codes"), std::string::npos) << r[0].err;
    EXPECT_NE(r[1].err.find("normal map -> 8-bit polar codes"), std::string::npos) << r[1].err;
    EXPECT_NE(r[0].err.find("storage error"), std::string::npos) << r[0].err;
    // The bounds the plans state (default scene: one light, n = 64).
    Image n(4, 4, 3);
    ShadeInputs in;
    in.normals = &n;
    ShadeOptions o;
    o.method = ShadeMethod::polar_table;
    const double bound10 = plan_shade(in, ShadeScene{}, o).value().storage_bound_levels;
    o.table_bits = PolarBits::b8;
    const double bound8 = plan_shade(in, ShadeScene{}, o).value().storage_bound_levels;
    const Image ref = pixels(dir + "/r.exr");
    const double e10 = max_diff(pixels(dir + "/t10.exr"), ref, 255);
    const double e8 = max_diff(pixels(dir + "/t8.exr"), ref, 255);
    EXPECT_GT(e10, 0);
    EXPECT_LE(e10, bound10);
    EXPECT_LE(e8, bound8);
    EXPECT_LT(e10, e8);  // more bits, less storage error
    EXPECT_TRUE(fs::is_regular_file(dir + "/t8.png"));
}

// 12/16-bit and float polar maps: the bilinear table, described by --explain.
TEST(CliShadeTable, SixteenBitMapUsesTheInterpolatedTable) {
    const std::string dir = temp_dir("shade_table_16");
    const std::string p16 = wood_polar("16");
    const auto r = run_all({
        {"shade", p16, "-o", dir + "/t.exr", "--depth", "float", "--method", "polar-table",
         "--table-size", "512", "--explain"},
        {"shade", p16, "-o", dir + "/r.exr", "--depth", "float", "--method", "reference"},
    });
    for (const RunResult& x : r)
        ASSERT_EQ(x.exit_code, 0) << x.err;
    EXPECT_NE(r[0].err.find("bilinear lighting table of 263169 nodes"), std::string::npos)
        << r[0].err;
    const auto at = r[0].err.find("error vs reference on the same map: at most ");
    ASSERT_NE(at, std::string::npos) << r[0].err;
    const double bound = std::stod(r[0].err.substr(at + 44));
    const double e = max_diff(pixels(dir + "/t.exr"), pixels(dir + "/r.exr"), 255);
    EXPECT_GT(e, 0);
    EXPECT_LE(e, bound);
}

// Scenes whose shading depends on more than the normal, and bad table
// options: exit 2, one line naming why, the output folder untouched.
TEST(CliShadeTable, BadCombinationsAreUsageErrors) {
    struct Case {
        Args extra;
        std::vector<std::string> all_of;
    };
    const std::vector<Case> cases{
        {{"--geometry", "sphere"}, {"polar-table", "sphere geometry"}},
        {{"--geometry", "cylinder"}, {"polar-table", "cylinder geometry"}},
        {{"--light-type", "point", "--light", "0,0,3"}, {"polar-table", "point lights"}},
        {{"--projection", "perspective"}, {"polar-table", "perspective"}},
        {{"--table-bits", "12"}, {"--table-bits", "12"}},
        {{"--table-size", "5"}, {"--table-size"}},
    };
    std::vector<Args> runs;
    std::vector<std::string> dirs;
    std::vector<Snapshot> before;
    for (std::size_t i = 0; i < cases.size(); ++i) {
        dirs.push_back(temp_dir("shade_table_bad_" + std::to_string(i)));
        write_bytes(dirs.back() + "/preview.png", "an earlier preview\n");
        before.push_back(snapshot(dirs.back()));
        Args a{"shade",    wood(),       "--y", "down", "-o", dirs.back() + "/preview.png",
               "--method", "polar-table"};
        a.insert(a.end(), cases[i].extra.begin(), cases[i].extra.end());
        runs.push_back(a);
    }
    const auto r = run_all(runs);
    for (std::size_t i = 0; i < cases.size(); ++i) {
        SCOPED_TRACE(cases[i].extra.front());
        expect_clean_failure(r[i], {{2}, cases[i].all_of, {}});
        EXPECT_EQ(changes(before[i], snapshot(dirs[i])), "");
    }
}
