// Tier 3: every bad input gets one line on stderr, a documented exit code and
// no output file. Malformed inputs live in testdata/bad/ (see its README).
#include <gtest/gtest.h>

#include <filesystem>

#include "run.hpp"

namespace fs = std::filesystem;
using bumpkit::test::run_bumpkit;

TEST(CliBadInput, MissingFileIsInputError) {
    const std::string dir = bumpkit::test::temp_dir("bad_missing");
    const std::string out = dir + "/n.png";
    const auto r = run_bumpkit({"from-height", dir + "/does-not-exist.png", "-o", out});
    EXPECT_EQ(r.exit_code, 3);
    EXPECT_EQ(bumpkit::test::line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("does-not-exist.png"), std::string::npos);
    EXPECT_FALSE(fs::exists(out));
}
