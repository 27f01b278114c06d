// Tier 3: bumpkit polar and bumpkit lut end to end, good and bad inputs.
#include <gtest/gtest.h>

#include "run.hpp"

using bumpkit::test::run_bumpkit;

TEST(CliPolar, WritesPolarMapOfRealNormalMap) {
    const std::string dir = bumpkit::test::temp_dir("polar_basic");
    const auto r = run_bumpkit({"polar", bumpkit::test::testdata("wooden_planks_nm.png"), "-o", dir + "/p.png", "--y", "down"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("storage error"), std::string::npos) << r.out;
}
