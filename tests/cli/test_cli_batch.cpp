// Tier 3: bumpkit batch: folders, templates, incremental rebuilds,
// determinism across job counts, failures, manifests, reports, Ninja.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using bumpkit::test::run_bumpkit;

namespace {

// A small asset tree: in/a.png, in/b.png, in/sub/c.png (+ a text file ignored).
std::string make_tree(const std::string& name) {
    const std::string dir = bumpkit::test::temp_dir(name);
    fs::create_directories(dir + "/in/sub");
    int seed = 1;
    for (const char* f : {"/in/a.png", "/in/b.png", "/in/sub/c.png"}) {
        const auto r = run_bumpkit({"synth", "--size", "48", "--seed", std::to_string(seed++),
                                    "--pattern", "noise", "-o", dir + f, "-q"});
        EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    std::ofstream(dir + "/in/readme.txt") << "not an image\n";
    return dir;
}

std::vector<std::string> batch(const std::string& dir, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{"batch", dir + "/in", "--out",
                                  dir + "/out/{reldir}/{stem}_n.png"};
    args.insert(args.end(), extra.begin(), extra.end());
    for (const char* a : {"--", "from-height", "--strength", "0.05"})
        args.emplace_back(a);
    return args;
}

}  // namespace

TEST(CliBatch, MirrorsTheTreeAndSkipsWhatIsUpToDate) {
    const std::string dir = make_tree("batch_tree");
    auto r = run_bumpkit(batch(dir));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"/out/a_n.png", "/out/b_n.png", "/out/sub/c_n.png"})
        EXPECT_TRUE(fs::exists(dir + f)) << f;
    EXPECT_NE(r.err.find("3 written, 0 up to date"), std::string::npos) << r.err;
    const auto before = fs::last_write_time(dir + "/out/a_n.png");
    // Unchanged: nothing is rebuilt.
    r = run_bumpkit(batch(dir));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("0 written, 3 up to date"), std::string::npos) << r.err;
    EXPECT_EQ(fs::last_write_time(dir + "/out/a_n.png"), before);
    // The key is the content: a touched input is still up to date ...
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    fs::last_write_time(dir + "/in/b.png", fs::file_time_type::clock::now());
    r = run_bumpkit(batch(dir));
    EXPECT_NE(r.err.find("0 written, 3 up to date"), std::string::npos) << r.err;
    // ... a changed one is rebuilt, the rest not, even with an older time.
    const auto b_time = fs::last_write_time(dir + "/in/b.png");
    ASSERT_EQ(run_bumpkit({"synth", "--size", "48", "--seed", "99", "--pattern", "noise", "-o",
                           dir + "/in/b.png", "-q"})
                  .exit_code,
              0);
    fs::last_write_time(dir + "/in/b.png", b_time - std::chrono::hours(24));
    r = run_bumpkit(batch(dir));
    EXPECT_NE(r.err.find("1 written, 2 up to date"), std::string::npos) << r.err;
    // Different parameters: a different hash, everything is rebuilt.
    auto args = batch(dir);
    args.back() = "0.06";
    r = run_bumpkit(args);
    EXPECT_NE(r.err.find("3 written, 0 up to date"), std::string::npos) << r.err;
    // --force rebuilds too.
    r = run_bumpkit(batch(dir, {"--force"}));
    EXPECT_NE(r.err.find("3 written"), std::string::npos) << r.err;
}

TEST(CliBatch, ByteIdenticalForAnyJobCount) {
    const std::string dir = make_tree("batch_jobs");
    std::vector<std::string> one = batch(dir, {"--jobs", "1"});
    one[3] = dir + "/one/{reldir}/{stem}.png";
    std::vector<std::string> three = batch(dir, {"--jobs", "3"});
    three[3] = dir + "/three/{reldir}/{stem}.png";
    ASSERT_EQ(run_bumpkit(one).exit_code, 0);
    ASSERT_EQ(run_bumpkit(three).exit_code, 0);
    for (const char* f : {"/a.png", "/b.png", "/sub/c.png"})
        EXPECT_TRUE(bumpkit::test::read_bytes(dir + "/one" + f) ==
                    bumpkit::test::read_bytes(dir + "/three" + f))
            << f;
}

TEST(CliBatch, FailuresDoNotStopTheBatch) {
    const std::string dir = make_tree("batch_fail");
    std::ofstream(dir + "/in/broken.png") << "not a png";
    const auto r = run_bumpkit(batch(dir, {"--json", dir + "/report.json"}));
    EXPECT_EQ(r.exit_code, 3) << r.err;  // the failure's code
    EXPECT_NE(r.err.find("broken.png"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("3 written, 0 up to date, 1 failed"), std::string::npos) << r.err;
    const std::string json = bumpkit::test::read_bytes(dir + "/report.json");
    EXPECT_NE(json.find("\"status\": \"failed\""), std::string::npos);
    EXPECT_NE(json.find("\"status\": \"done\""), std::string::npos);
    EXPECT_FALSE(fs::exists(dir + "/out/broken_n.png"));
    // --fail-fast stops at the first failure (with one job, files in order).
    fs::remove_all(dir + "/out");
    const auto f = run_bumpkit(batch(dir, {"--fail-fast", "--jobs", "1"}));
    EXPECT_EQ(f.exit_code, 3);
    EXPECT_NE(f.err.find("not run (--fail-fast)"), std::string::npos) << f.err;
}

TEST(CliBatch, ManifestWithPerEntryOptions) {
    const std::string dir = make_tree("batch_manifest");
    std::ofstream(dir + "/list.txt")
        << "# input output [options] [@stage options]\n"
           "in/a.png out/a_soft.png --strength 0.01\n"
           "\"in/b.png\" out/b_shaded.png --strength 0.2 @shade --geometry sphere --size 32x32\n";
    const auto r = run_bumpkit(
        {"batch", "--manifest", dir + "/list.txt", "--", "from-height", "then", "shade"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto a = bumpkit::read_image_info(dir + "/out/a_soft.png");
    auto b = bumpkit::read_image_info(dir + "/out/b_shaded.png");
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_EQ(b.value().width, 32);
    EXPECT_EQ(a.value().attribute("bumpkit:chain"), "from-height --strength 0.01 | shade");
    EXPECT_EQ(b.value().attribute("bumpkit:chain"),
              "from-height --strength 0.2 | shade --geometry sphere --size 32x32");
    // Syntax errors name the line.
    std::ofstream(dir + "/bad.txt") << "in/a.png out/x.png\n\"unterminated out/y.png\n";
    const auto bad = run_bumpkit({"batch", "--manifest", dir + "/bad.txt", "--", "from-height"});
    EXPECT_EQ(bad.exit_code, 3);
    EXPECT_NE(bad.err.find("bad.txt:2"), std::string::npos) << bad.err;
    EXPECT_EQ(bumpkit::test::line_count(bad.err), 1) << bad.err;
    EXPECT_FALSE(fs::exists(dir + "/out/x.png"));  // refused before any work
}

TEST(CliBatch, RefusedBeforeAnyWork) {
    const std::string dir = make_tree("batch_refused");
    // Two inputs map to one output.
    auto r =
        run_bumpkit({"batch", dir + "/in", "--out", dir + "/out/same.png", "--", "from-height"});
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("map to this output"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out"));
    // No chain, a standalone command, an intermediate output, missing input folder.
    EXPECT_EQ(run_bumpkit({"batch", dir + "/in", "--out", dir + "/o/{stem}.png"}).exit_code, 2);
    EXPECT_EQ(
        run_bumpkit({"batch", dir + "/in", "--out", dir + "/o/{stem}.h", "--", "lut"}).exit_code,
        2);
    EXPECT_EQ(run_bumpkit({"batch", dir + "/in", "--out", dir + "/o/{stem}.png", "--",
                           "from-height", "-o", "x.png", "then", "shade"})
                  .exit_code,
              2);
    EXPECT_EQ(
        run_bumpkit({"batch", dir + "/nope", "--out", dir + "/o/{stem}.png", "--", "from-height"})
            .exit_code,
        3);
    EXPECT_EQ(run_bumpkit({"batch", dir + "/in", "--out", dir + "/o/{stem}.png", "--",
                           "from-height", "--kernel", "x"})
                  .exit_code,
              2);
    EXPECT_FALSE(fs::exists(dir + "/o"));
}

TEST(CliBatch, EmitsANinjaFileThatBuildsTheSameOutputs) {
    const std::string dir = make_tree("batch_ninja");
    const auto r = run_bumpkit(batch(dir, {"--emit-ninja", dir + "/build.ninja", "--dry-run"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string ninja = bumpkit::test::read_bytes(dir + "/build.ninja");
    std::size_t edges = 0;
    for (std::size_t p = ninja.find("\nbuild "); p != std::string::npos;
         p = ninja.find("\nbuild ", p + 1))
        ++edges;
    EXPECT_EQ(edges, 3u);
    EXPECT_FALSE(fs::exists(dir + "/out/a_n.png"));  // --dry-run
    if (std::system("command -v ninja >/dev/null 2>&1") != 0)
        GTEST_SKIP() << "ninja is not installed";
    fs::create_directories(dir + "/out/sub");
    ASSERT_EQ(std::system(("ninja -f " + dir + "/build.ninja -C " + dir + " >/dev/null").c_str()),
              0);
    // The same bytes as the batch itself makes.
    const std::string ninja_a = bumpkit::test::read_bytes(dir + "/out/a_n.png");
    fs::remove_all(dir + "/out");
    ASSERT_EQ(run_bumpkit(batch(dir)).exit_code, 0);
    EXPECT_TRUE(bumpkit::test::read_bytes(dir + "/out/a_n.png") == ninja_a)
        << "Ninja and batch outputs differ";
}
