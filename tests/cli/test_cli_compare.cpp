// Tier 3: bumpkit compare end to end: exit codes for scripts, reports, the
// heatmap, and bad inputs (held to tests/support/contract.hpp).
#include <gtest/gtest.h>

#include <filesystem>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

// Two from-height results of one map with different strengths, made once.
struct Pair {
    std::string dir, a, b;
};
const Pair& pair() {
    static const Pair p = [] {
        Pair q;
        q.dir = temp_dir("compare_pair");
        q.a = q.dir + "/a.png";
        q.b = q.dir + "/b.png";
        const std::string h = testdata("wooden_planks_hm.png");
        const auto r = run_all({{"from-height", h, "-o", q.a, "-q"},
                                {"from-height", h, "-o", q.b, "--strength", "0.04", "-q"}});
        EXPECT_EQ(r[0].exit_code, 0) << r[0].err;
        EXPECT_EQ(r[1].exit_code, 0) << r[1].err;
        return q;
    }();
    return p;
}

}  // namespace

TEST(CliCompare, ToleranceDecidesTheExitCode) {
    const Pair& p = pair();
    const std::string json = p.dir + "/r.json";
    const auto r = run_all({{"compare", p.a, p.a, "--tolerance", "0"},
                            {"compare", p.a, p.b, "--tolerance", "0.5", "--json", json},
                            {"compare", p.a, p.b, "--tolerance", "90"},
                            {"compare", p.a, p.b}});
    EXPECT_EQ(r[0].exit_code, 0) << r[0].err;
    EXPECT_NE(r[0].out.find("max 0 deg"), std::string::npos) << r[0].out;
    EXPECT_EQ(r[1].exit_code, 1) << r[1].err;
    EXPECT_NE(r[1].out.find("OUTSIDE --tolerance 0.5"), std::string::npos) << r[1].out;
    EXPECT_EQ(r[2].exit_code, 0) << r[2].err;
    EXPECT_EQ(r[3].exit_code, 0) << "no tolerance: a report, not a check";
    const std::string report = read_bytes(json);
    EXPECT_NE(report.find("\"as\": \"normals\""), std::string::npos) << report;
    EXPECT_NE(report.find("\"pass\": false"), std::string::npos) << report;
    EXPECT_NE(report.find("\"texels\": 360000"), std::string::npos) << report;
}

TEST(CliCompare, HeatmapShowsTheError) {
    const Pair& p = pair();
    const std::string png = p.dir + "/h.png", exr = p.dir + "/h.exr";
    const auto r = run_all({{"compare", p.a, p.b, "--heatmap", png, "--heatmap-scale", "5"},
                            {"compare", p.a, p.b, "--heatmap", exr}});
    ASSERT_EQ(r[0].exit_code, 0) << r[0].err;
    ASSERT_EQ(r[1].exit_code, 0) << r[1].err;
    auto h8 = bumpkit::read_image(png), hf = bumpkit::read_image(exr);
    ASSERT_TRUE(h8.ok() && hf.ok());
    EXPECT_EQ(h8.value().info.channels, 1);
    EXPECT_EQ(h8.value().info.width, 600);
    // The float heatmap holds degrees; the 8-bit one those degrees / 5 x 255.
    double worst = 0;
    for (int y = 0; y < 600; y += 7)
        for (int x = 0; x < 600; x += 7) {
            const double deg = hf.value().pixels.view().row(y)[x];
            worst = std::max(worst, deg);
            EXPECT_NEAR(h8.value().pixels.view().row(y)[x], std::min(deg / 5.0, 1.0),
                        0.5 / 255.0 + 1e-6);
        }
    EXPECT_GT(worst, 1.0);
}

TEST(CliCompare, ImagesCompareInLevels) {
    const std::string albedo = testdata("wooden_planks_albedo.png");
    const auto r = run_bumpkit({"compare", albedo, albedo, "--tolerance", "0"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("(image): max 0 8-bit levels"), std::string::npos) << r.out;
}

TEST(CliCompare, BadInputsAreRefused) {
    const Pair& p = pair();
    const std::string other = testdata("rock_formation_hm.png");  // 256x256
    const std::string over = p.dir + "/a.png";
    const auto r = run_all({{"compare", p.a, other},
                            {"compare", p.a, testdata("bad/truncated.png")},
                            {"compare", p.a, p.b, "--heatmap", over},
                            {"compare", p.a},
                            {"compare", p.a, p.b, "--tolerance", "-1"},
                            {"compare", p.a, testdata("wooden_planks_nm.png"), "--as", "image"}});
    expect_clean_failure(r[0], {{3}, {p.a, other}, {"sizes differ"}});
    expect_clean_failure(r[1], {{3}, {"truncated.png"}, {}});
    expect_clean_failure(r[2], {{4}, {over}, {"input"}});
    expect_clean_failure(r[3], {{2}, {}, {"required"}});
    expect_clean_failure(r[4], {{2}, {"--tolerance"}, {}});
    expect_clean_failure(r[5], {{3}, {}, {"3 channels against 4", "channels"}});
}

// In a chain, compare checks the previous stage's normals against a file and
// ends the chain; its verdict is the exit code.
TEST(CliCompare, EndsAChainAsACheck) {
    const Pair& p = pair();
    const std::string h = testdata("wooden_planks_hm.png");
    const auto r = run_all({
        {"from-height", h, "then", "compare", p.a, "--tolerance", "0.5"},  // 8-bit codes
        {"from-height", h, "then", "compare", p.b, "--tolerance", "0.5"},
        {"from-height", h, "then", "compare", p.a, "then", "polar", "-o", p.dir + "/x.png"},
        {"from-height", h, "then", "shade", "then", "compare", p.a},
        {"batch", p.dir, "--out", p.dir + "/out/{stem}.png", "--", "compare", p.a},
    });
    EXPECT_EQ(r[0].exit_code, 0) << r[0].out << r[0].err;
    EXPECT_NE(r[0].out.find("(after the chain) vs"), std::string::npos) << r[0].out;
    EXPECT_EQ(r[1].exit_code, 1) << r[1].out << r[1].err;
    EXPECT_NE(r[1].out.find("OUTSIDE --tolerance 0.5"), std::string::npos) << r[1].out;
    expect_clean_failure(r[2], {{2}, {"nothing can follow"}, {}});
    expect_clean_failure(r[3], {{2}, {"shade"}, {}});
    expect_clean_failure(r[4], {{2}, {"batch"}, {"one output per input"}});
    EXPECT_FALSE(fs::exists(p.dir + "/x.png"));
}
