// Tier 3: bumpkit bench end to end: a small sweep, its report files, the
// extremes table, and every bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "run.hpp"

namespace fs = std::filesystem;
using bumpkit::test::run_bumpkit;

namespace {
std::string slurp(const std::string& path) {
    std::ifstream f(path);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

void expect_refused(const std::vector<std::string>& args, int code, const std::string& dir) {
    const auto r = run_bumpkit(args);
    EXPECT_EQ(r.exit_code, code) << r.err;
    EXPECT_EQ(bumpkit::test::line_count(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("bumpkit: error: ", 0), 0u) << r.err;
    EXPECT_TRUE(fs::is_empty(dir)) << "output left behind";
}
}  // namespace

TEST(CliBench, SmallCorpusSweepWritesEveryReport) {
    const std::string dir = bumpkit::test::temp_dir("bench_small");
    const auto r = run_bumpkit({"bench",
                                "--corpus",
                                "--corpus-size",
                                "32",
                                "--scenes",
                                "plane-dir,sphere-dir",
                                "--lut-sizes",
                                "256,4096",
                                "--bits",
                                "16",
                                "--repetitions",
                                "2",
                                "--sweep-shininess",
                                "1,10000",
                                "--size",
                                "32x32",
                                "--json",
                                dir + "/b.json",
                                "--csv",
                                dir + "/b.csv",
                                "--plot",
                                dir + "/b.svg",
                                "--save",
                                dir + "/auto.csv"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("Pareto front"), std::string::npos);
    EXPECT_NE(r.out.find("| plane-dir | all | tbn |"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("hardware threads"), std::string::npos);
    EXPECT_NE(slurp(dir + "/b.json").find("\"results\""), std::string::npos);
    EXPECT_EQ(slurp(dir + "/b.csv").rfind("scene,map,method", 0), 0u);
    EXPECT_EQ(slurp(dir + "/b.svg").rfind("<svg", 0), 0u);
    // The saved table is version 2, one row per scene, shininess and
    // configuration (1 tbn + 1 polar + 2 polar-lut sizes x 2 lookups, 16-bit).
    const std::string table = slurp(dir + "/auto.csv");
    EXPECT_EQ(table.rfind("# bumpkit auto table v2: scene,shininess,", 0), 0u) << table;
    for (const char* row : {"plane-dir,1,tbn,", "plane-dir,10000,tbn,", "sphere-dir,10000,polar,",
                            "sphere-dir,1,polar-lut,4096,linear,16,"})
        EXPECT_NE(table.find(std::string("\n") + row), std::string::npos) << row << "\n" << table;
    EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 1 + 2 * 2 * 6) << table;
    EXPECT_NE(r.out.find("| plane-dir | all | tbn | 10000 |"), std::string::npos) << r.out;
    // The saved table drives shade --method auto.
    const std::string n = dir + "/n.png";
    ASSERT_EQ(run_bumpkit({"synth", "-o", dir + "/h.png", "--size", "32", "-q"}).exit_code, 0);
    ASSERT_EQ(run_bumpkit({"from-height", dir + "/h.png", "-o", n, "-q"}).exit_code, 0);
    const auto s = run_bumpkit(
        {"shade", n, "-o", dir + "/p.png", "--auto-table", dir + "/auto.csv", "--explain"});
    EXPECT_EQ(s.exit_code, 0) << s.err;
    EXPECT_NE(s.err.find(dir + "/auto.csv table"), std::string::npos) << s.err;
}

TEST(CliBench, ExtremesTableHasNoNaN) {
    const auto r = run_bumpkit({"bench", "--extremes"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("| tbn | 0 |"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("| polar-lut K=4096 linear | 0 |"), std::string::npos) << r.out;
}

TEST(CliBench, BadInputs) {
    const std::string dir = bumpkit::test::temp_dir("bench_bad");
    const std::string out = dir + "/out";
    fs::create_directories(out);
    expect_refused({"bench"}, 2, out);  // neither a map nor --corpus
    // The CLI reads --corpus-map files (the library takes decoded maps).
    expect_refused({"bench", "--corpus", "--corpus-map", dir + "/missing_nm.png"}, 3, out);
    expect_refused({"bench", "--corpus", "--methods", "fancy"}, 2, out);
    expect_refused({"bench", "--corpus", "--methods", "reference"}, 2, out);
    expect_refused({"bench", "--corpus", "--lut-sizes", "1000"}, 2, out);
    expect_refused({"bench", "--corpus", "--lut-sizes", "131072"}, 2, out);
    expect_refused({"bench", "--corpus", "--bits", "9"}, 2, out);
    expect_refused({"bench", "--corpus", "--scenes", "moon"}, 2, out);
    expect_refused({"bench", "--corpus", "--repetitions", "0"}, 2, out);
    expect_refused({"bench", "--corpus", "--sweep-shininess", "0.5"}, 2, out);
    expect_refused({"bench", "--corpus", "--sweep-shininess", "64,fancy"}, 2, out);
    expect_refused({"bench", "--corpus", "--corpus-dir", dir + "/nope"}, 3, out);
    expect_refused({"bench", "--corpus", "--json", dir + "/nope/r.json"}, 4, out);
    expect_refused({"bench", "--corpus", "--plot", out + "/plot.png"}, 2, out);
    expect_refused({"bench", dir + "/missing.png"}, 3, out);
}

// Without tbn in the sweep there is nothing to compare with: the table says
// "-" (and JSON null), not "0.00x" (issue 17, item 8).
TEST(CliBench, SpeedAgainstTbnOnlyWhenTbnRan) {
    const std::string dir = bumpkit::test::temp_dir("bench_notbn");
    const auto r = run_bumpkit({"bench", "--corpus", "--corpus-size", "16", "--scenes", "plane-dir",
                                "--methods", "polar", "--repetitions", "1", "--size", "16x16",
                                "--json", dir + "/b.json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.find("0.00x"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("| plane-dir | all | polar 16-bit | "), std::string::npos) << r.out;
    EXPECT_NE(slurp(dir + "/b.json").find("\"speed_vs_tbn\": null"), std::string::npos);
}

// Help shows what each command takes: synth's usage line has no empty
// operand, and lut and bench do not advertise chains they refuse.
TEST(CliBench, HelpOfStandaloneCommandsAdvertisesNoChains) {
    const auto synth = run_bumpkit({"synth", "--help"});
    EXPECT_EQ(synth.out.find("[]"), std::string::npos) << synth.out;
    for (const char* sub : {"lut", "bench"}) {
        const auto h = run_bumpkit({sub, "--help"});
        EXPECT_EQ(h.exit_code, 0);
        EXPECT_EQ(h.out.find(" then "), std::string::npos) << sub << ": " << h.out;
        EXPECT_NE(h.out.find("runs alone"), std::string::npos) << sub;
    }
}
