// Tier 3: chains ("then") and pipes ("-").
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "bumpkit/bumpkit.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using bumpkit::test::run_bumpkit;

namespace {

Image pixels(const std::string& path) {
    auto img = read_image(path);
    EXPECT_TRUE(img.ok()) << img.status().message();
    return img.ok() ? std::move(img.value().pixels) : Image();
}

void expect_same_pixels(const std::string& a, const std::string& b) {
    const Image pa = pixels(a), pb = pixels(b);
    ASSERT_EQ(pa.sample_count(), pb.sample_count());
    EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.sample_count() * sizeof(float)), 0)
        << a << " vs " << b;
}

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

}  // namespace

TEST(CliChain, ChainEqualsStagesThroughFloatFiles) {
    const std::string dir = test::temp_dir("chain_equal");
    const std::string h = test::testdata("rock_formation_hm.png");
    const std::vector<std::string> fh = {"--kernel", "scharr", "--strength", "0.04", "--y", "down"};
    // Stage by stage through float EXR files.
    std::vector<std::string> a1{"from-height", h, "-o", dir + "/n.exr", "--depth", "float", "-q"};
    a1.insert(a1.end(), fh.begin(), fh.end());
    ASSERT_EQ(run_bumpkit(a1).exit_code, 0);
    ASSERT_EQ(run_bumpkit({"polar", dir + "/n.exr", "-o", dir + "/p.exr", "--bits", "float", "--y",
                           "down", "-q"})
                  .exit_code,
              0);
    ASSERT_EQ(run_bumpkit({"shade", dir + "/p.exr", "-o", dir + "/steps.png", "--geometry",
                           "sphere", "--size", "96x96", "--method", "polar", "-q"})
                  .exit_code,
              0);
    // One invocation.
    std::vector<std::string> chain{"from-height", h};
    chain.insert(chain.end(), fh.begin(), fh.end());
    for (const char* s : {"then", "polar", "--bits", "float", "then", "shade", "-o", "CHAIN",
                          "--geometry", "sphere", "--size", "96x96", "--method", "polar", "-q"})
        chain.emplace_back(std::string(s) == "CHAIN" ? dir + "/chain.png" : s);
    const auto r = run_bumpkit(chain);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_same_pixels(dir + "/steps.png", dir + "/chain.png");
    // The output records the whole chain.
    auto info = read_image_info(dir + "/chain.png");
    ASSERT_TRUE(info.ok());
    EXPECT_NE(info.value().attribute("bumpkit:chain").find("from-height"), std::string::npos);
    EXPECT_NE(info.value().attribute("bumpkit:chain").find("| polar"), std::string::npos);
}

TEST(CliChain, IntermediateOutputsMatchStandaloneRuns) {
    const std::string dir = test::temp_dir("chain_intermediate");
    const std::string h = test::testdata("rock_formation_hm.png");
    ASSERT_EQ(run_bumpkit({"from-height", h, "-o", dir + "/alone.png", "-q"}).exit_code, 0);
    const auto r = run_bumpkit({"from-height", h, "-o", dir + "/n.png", "then", "polar", "-o",
                                dir + "/p.png", "then", "shade", "-o", dir + "/s.png"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_same_pixels(dir + "/alone.png", dir + "/n.png");
    EXPECT_NE(r.out.find("wrote " + dir + "/n.png"), std::string::npos);
    EXPECT_NE(r.out.find("wrote " + dir + "/p.png"), std::string::npos);
    EXPECT_NE(r.out.find("wrote " + dir + "/s.png"), std::string::npos);
    // synth can start a chain.
    const auto s = run_bumpkit({"synth", "--pattern", "dome", "--size", "64", "then", "from-height",
                                "then", "shade", "-o", dir + "/dome.png", "-q"});
    EXPECT_EQ(s.exit_code, 0) << s.err;
    EXPECT_TRUE(fs::exists(dir + "/dome.png"));
}

TEST(CliChain, PipesCarryOnlyImageData) {
    const std::string dir = test::temp_dir("chain_pipe");
    const std::string h = test::testdata("rock_formation_hm.png");
    const auto a = run_bumpkit({"from-height", h, "-o", "-"});
    ASSERT_EQ(a.exit_code, 0) << a.err;
    ASSERT_GT(a.out.size(), 8u);
    EXPECT_EQ(a.out.compare(0, 4, "\x89PNG"), 0);         // stdout is the PNG, nothing else
    EXPECT_NE(a.err.find("wrote -"), std::string::npos);  // the message went to stderr
    const auto b = run_bumpkit({"shade", "-", "-o", dir + "/p.png", "-q"}, a.out);
    ASSERT_EQ(b.exit_code, 0) << b.err;
    // The same as reading the file.
    {
        std::ofstream f(dir + "/n.png", std::ios::binary);
        f << a.out;
    }
    ASSERT_EQ(run_bumpkit({"shade", dir + "/n.png", "-o", dir + "/q.png", "-q"}).exit_code, 0);
    expect_same_pixels(dir + "/p.png", dir + "/q.png");
    // EXR through a pipe.
    const auto e =
        run_bumpkit({"from-height", h, "-o", "-", "--format", "exr", "--depth", "float", "-q"});
    ASSERT_EQ(e.exit_code, 0) << e.err;
    EXPECT_EQ(e.out.compare(0, 4, "\x76\x2f\x31\x01"), 0);
    const auto p =
        run_bumpkit({"polar", "-", "-o", dir + "/p.exr", "--bits", "float", "-q"}, e.out);
    EXPECT_EQ(p.exit_code, 0) << p.err;
    (void)slurp;
}

TEST(CliChain, BadChainsAreRefused) {
    const std::string dir = test::temp_dir("chain_bad");
    const std::string h = test::testdata("rock_formation_hm.png");
    struct Case {
        std::vector<std::string> args;
        int code;
        std::string stdin_data;
    };
    const std::vector<Case> cases = {
        {{"from-height", h, "then"}, 2, ""},                             // dangling then
        {{"from-height", h, "then", "lut", "-o", dir + "/t.h"}, 2, ""},  // lut is standalone
        {{"from-height", h, "then", "synth", "-o", dir + "/s.png"},
         2,
         ""},  // synth starts chains only
        {{"from-height", h, "then", "polar", "--inverse", "-o", dir + "/x.png"},
         2,
         ""},                                          // normals, not polar
        {{"from-height", h, "then", "polar"}, 2, ""},  // no output at the end
        {{"from-height", h, "-o", dir + "/a.png", "then", "shade", "-o", dir + "/a.png"},
         2,
         ""},                                                                // same output twice
        {{"shade", "-", "-o", dir + "/p.png"}, 3, ""},                       // empty stdin
        {{"shade", "-", "-o", dir + "/p.png"}, 3, "not an image at all"},    // unknown stdin format
        {{"from-height", h, "-o", "-", "then", "shade", "-o", "-"}, 2, ""},  // two stages on stdout
    };
    for (const Case& c : cases) {
        const auto r = run_bumpkit(c.args, c.stdin_data);
        std::string cmd;
        for (const auto& a : c.args)
            cmd += a + " ";
        EXPECT_EQ(r.exit_code, c.code) << cmd << "\n" << r.err;
        EXPECT_EQ(test::line_count(r.err), 1) << cmd << "\n" << r.err;
        EXPECT_EQ(r.err.rfind("bumpkit: error: ", 0), 0u) << r.err;
    }
    EXPECT_TRUE(fs::is_empty(dir));
}
