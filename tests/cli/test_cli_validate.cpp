// Tier 3: bumpkit validate end to end: the report, --strict exit codes, the
// heatmap, and bad inputs (held to tests/support/contract.hpp).
#include <gtest/gtest.h>

#include <filesystem>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

using namespace bumpkit::test;

TEST(CliValidate, GuessesTheConventionOfFromHeightOutputs) {
    const std::string dir = temp_dir("validate_y");
    const std::string h = testdata("wooden_planks_hm.png");
    const auto made = run_all({{"from-height", h, "-o", dir + "/up.png", "-q"},
                               {"from-height", h, "--y", "down", "-o", dir + "/down.png", "-q"}});
    ASSERT_EQ(made[0].exit_code, 0) << made[0].err;
    ASSERT_EQ(made[1].exit_code, 0) << made[1].err;
    const auto r = run_all({{"validate", dir + "/up.png", "--strict", "--expect-y", "up"},
                            {"validate", dir + "/down.png", "--strict", "--expect-y", "down"},
                            {"validate", dir + "/down.png", "--strict", "--expect-y", "up"},
                            {"validate", dir + "/down.png", "--json", dir + "/r.json"}});
    EXPECT_EQ(r[0].exit_code, 0) << r[0].out << r[0].err;
    EXPECT_NE(r[0].out.find("Y convention: up (OpenGL), confidence"), std::string::npos)
        << r[0].out;
    EXPECT_EQ(r[1].exit_code, 0) << r[1].out << r[1].err;
    EXPECT_NE(r[1].out.find("Y convention: down (DirectX)"), std::string::npos) << r[1].out;
    EXPECT_EQ(r[2].exit_code, 1) << "the map is DirectX: --expect-y up fails";
    EXPECT_EQ(r[3].exit_code, 0);
    const std::string json = read_bytes(dir + "/r.json");
    EXPECT_NE(json.find("\"kind\": \"unit-normals\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"y_guess\": \"down\""), std::string::npos) << json;
    EXPECT_NE(json.find("\"pass\": true"), std::string::npos) << json;
}

TEST(CliValidate, StrictFailsOnFindingsAndTheHeatmapShowsThem) {
    const std::string dir = temp_dir("validate_strict");
    const std::string hm = testdata("wooden_planks_hm.png"), nm = testdata("wooden_planks_nm.png");
    const auto r = run_all({{"validate", hm},
                            {"validate", hm, "--strict"},
                            {"validate", nm, "--strict", "--heatmap", dir + "/h.png"}});
    EXPECT_EQ(r[0].exit_code, 0) << "without --strict findings are reported, not failed";
    EXPECT_NE(r[0].out.find("height-map"), std::string::npos) << r[0].out;
    EXPECT_EQ(r[1].exit_code, 1);
    // The game's map is not normalized to 8-bit precision everywhere.
    EXPECT_EQ(r[2].exit_code, 1) << r[2].out;
    auto heat = bumpkit::read_image(dir + "/h.png");
    ASSERT_TRUE(heat.ok()) << heat.status().message();
    EXPECT_EQ(heat.value().info.channels, 3);
    long yellow = 0;
    const auto v = heat.value().pixels.view();
    for (int y = 0; y < v.height; ++y)
        for (int x = 0; x < v.width; ++x)
            if (v.row(y)[3 * x] == 1.0f && v.row(y)[3 * x + 2] == 0.0f) ++yellow;
    EXPECT_GT(yellow, 1000) << "non-unit texels are drawn yellow";
}

TEST(CliValidate, PolarMapsAreNamedNotChecked) {
    const std::string polar = testdata("bad/valid_polar16.png");
    const auto r = run_all({{"validate", polar}, {"validate", polar, "--strict"}});
    EXPECT_EQ(r[0].exit_code, 0) << r[0].err;
    EXPECT_NE(r[0].out.find("a bumpkit polar map"), std::string::npos) << r[0].out;
    EXPECT_EQ(r[1].exit_code, 1);
}

TEST(CliValidate, BadInputsAreRefused) {
    const std::string nm = testdata("wooden_planks_nm.png");
    const auto r = run_all({{"validate", testdata("bad/truncated.png")},
                            {"validate"},
                            {"validate", nm, "--expect-y", "sideways"},
                            {"validate", nm, "--heatmap", nm}});
    expect_clean_failure(r[0], {{3}, {"truncated.png"}, {}});
    expect_clean_failure(r[1], {{2}, {}, {"required"}});
    expect_clean_failure(r[2], {{2}, {"--expect-y"}, {}});
    expect_clean_failure(r[3], {{4}, {nm}, {"input"}});
}

// In a chain, validate checks the previous stage's normals in the convention
// the chain carries, and ends the chain.
TEST(CliValidate, EndsAChainAsACheck) {
    const std::string dir = temp_dir("validate_chain");
    const std::string h = testdata("wooden_planks_hm.png");
    const auto r = run_all({
        {"from-height", h, "--y", "down", "then", "validate", "--strict", "--expect-y", "down",
         "--json", dir + "/v.json"},
        {"from-height", h, "--y", "down", "then", "validate", "--strict", "--expect-y", "up"},
        {"from-height", h, "then", "validate", "then", "shade", "-o", dir + "/p.png"},
    });
    EXPECT_EQ(r[0].exit_code, 0) << r[0].out << r[0].err;
    EXPECT_NE(r[0].out.find("(after the chain): unit-normals"), std::string::npos) << r[0].out;
    EXPECT_NE(r[0].out.find("Y convention: down"), std::string::npos) << r[0].out;
    EXPECT_NE(read_bytes(dir + "/v.json").find("\"pass\": true"), std::string::npos);
    EXPECT_EQ(r[1].exit_code, 1) << r[1].out << r[1].err;
    expect_clean_failure(r[2], {{2}, {"nothing can follow"}, {}});
    EXPECT_FALSE(std::filesystem::exists(dir + "/p.png"));
}

// Issue 17, item 3: --strict says which finding failed; --expect-y without
// --strict is reported, not ignored; a map with many non-unit texels is not
// called unit-normals; 8-bit data in a 16-bit file is judged at 8 bits.
TEST(CliValidate, SaysWhatFailedAndJudgesTheDataItsRealPrecision) {
    const std::string dir = temp_dir("validate_why");
    const std::string nm = testdata("wooden_planks_nm.png"), h = testdata("wooden_planks_hm.png");
    ASSERT_EQ(run_bumpkit({"from-height", h, "-o", dir + "/up.png", "-q"}).exit_code, 0);
    const auto r = run_all({{"validate", nm, "--strict"},
                            {"validate", dir + "/up.png", "--expect-y", "down"},
                            {"validate", dir + "/up.png", "--strict", "--expect-y", "down",
                             "--json", dir + "/f.json"}});
    EXPECT_EQ(r[0].exit_code, 1);
    // 34% of the game map's texels are off unit length by more than 3/255.
    EXPECT_NE(r[0].out.find(": unnormalized,"), std::string::npos) << r[0].out;
    EXPECT_NE(r[0].out.find("FAILED --strict: kind unnormalized, not unit-normals; "),
              std::string::npos)
        << r[0].out;
    EXPECT_NE(r[0].out.find(" non-unit texels"), std::string::npos) << r[0].out;
    EXPECT_EQ(r[1].exit_code, 0);
    EXPECT_NE(r[1].out.find("expected Y down: NOT met (found up) (without --strict"),
              std::string::npos)
        << r[1].out;
    EXPECT_EQ(r[2].exit_code, 1);
    EXPECT_NE(r[2].out.find("FAILED --strict: expected Y down not found"), std::string::npos)
        << r[2].out;
    EXPECT_NE(read_bytes(dir + "/f.json").find("\"failed\": [\"expected Y down not found\"]"),
              std::string::npos);
    // The same 8-bit codes stored as 16-bit (code * 257): not 94% non-unit.
    auto up = bumpkit::read_image(dir + "/up.png");
    ASSERT_TRUE(up.ok());
    bumpkit::WriteOptions w;
    w.type = bumpkit::PixelType::u16;
    const bumpkit::PixelBuffer codes =
        bumpkit::quantize(up.value().pixels.view(), bumpkit::PixelType::u16);
    ASSERT_TRUE(bumpkit::write_image(dir + "/up16.png", codes, w).ok());
    const auto s =
        run_bumpkit({"validate", dir + "/up16.png", "--strict", "--json", dir + "/s.json"});
    EXPECT_EQ(s.exit_code, 0) << s.out;
    EXPECT_NE(s.out.find("8-bit data in a 16-bit file"), std::string::npos) << s.out;
    EXPECT_NE(read_bytes(dir + "/s.json").find("\"data_bits\": 8"), std::string::npos);
}
