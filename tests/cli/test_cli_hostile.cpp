// Tier 3: every subcommand on every malformed input (testdata/bad/): no
// crash, one line, no output. Extended by the hostile-input work (issue 7).
#include <gtest/gtest.h>

#include "run.hpp"

TEST(CliHostile, EmptyFileForEverySubcommand) {
    const std::string dir = bumpkit::test::temp_dir("hostile_empty");
    for (const char* sub : {"from-height", "polar", "shade"}) {
        const auto r = bumpkit::test::run_bumpkit(
            {sub, bumpkit::test::testdata("bad/empty.png"), "-o", dir + "/o.png"});
        EXPECT_EQ(r.exit_code, 3) << sub << ": " << r.err;
        EXPECT_EQ(bumpkit::test::line_count(r.err), 1) << sub << ": " << r.err;
    }
}
