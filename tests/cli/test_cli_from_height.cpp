// Tier 3: bumpkit from-height end to end (good inputs).
#include <gtest/gtest.h>

#include <filesystem>

#include "bumpkit/bumpkit.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using bumpkit::test::run_bumpkit;

TEST(CliFromHeight, WritesNormalMapAndReportsWhere) {
    const std::string dir = test::temp_dir("cli_basic");
    const std::string out = dir + "/n.png";
    const auto r = run_bumpkit({"from-height", test::testdata("wooden_planks_hm.png"), "-o", out});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(out), std::string::npos) << r.out;
    auto img = read_image(out);
    ASSERT_TRUE(img.ok()) << img.status().message();
    EXPECT_EQ(img.value().info.channels, 3);
    EXPECT_EQ(img.value().info.type, PixelType::u8);
}
