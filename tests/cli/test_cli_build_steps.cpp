// Tier 3: bumpkit as a build step. Exact incremental rebuilds (the key of an
// output is everything that can change its bytes), output-neutral options,
// complete Ninja edges run by the real ninja, and farm shards.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using bumpkit::test::run_bumpkit;
using bumpkit::test::RunResult;
using Args = std::vector<std::string>;

namespace {

void synth(const std::string& path, int seed, const std::string& size = "32",
           const std::string& depth = "16") {
    const RunResult r = run_bumpkit({"synth", "--size", size, "--seed", std::to_string(seed),
                                     "--pattern", "noise", "--depth", depth, "-o", path, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
}

// in/h1.png .. in/hN.png (height maps) and n/n1.png .. (their normal maps).
std::string make_assets(const std::string& name, int count) {
    const std::string dir = bumpkit::test::temp_dir(name);
    fs::create_directories(dir + "/in");
    fs::create_directories(dir + "/n");
    for (int i = 1; i <= count; ++i) {
        synth(dir + "/in/h" + std::to_string(i) + ".png", i);
        const RunResult r = run_bumpkit({"from-height", dir + "/in/h" + std::to_string(i) + ".png",
                                         "-o", dir + "/n/n" + std::to_string(i) + ".png", "-q"});
        EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    return dir;
}

Args batch_args(const std::string& in, const std::string& out_tpl, const Args& chain,
                const Args& extra = {}) {
    Args a{"batch", in, "--out", out_tpl};
    a.insert(a.end(), extra.begin(), extra.end());
    a.push_back("--");
    a.insert(a.end(), chain.begin(), chain.end());
    return a;
}

int written(const RunResult& r) {
    const auto at = r.err.rfind(" written, ");
    if (at == std::string::npos) return -1;
    auto start = r.err.rfind(' ', at - 1);
    return std::stoi(r.err.substr(start + 1, at - start - 1));
}

int shell(const std::string& dir, const std::string& command, std::string* output = nullptr) {
    const std::string log = dir + "/.shell.log";
    const int rc =
        std::system(("cd '" + dir + "' && " + command + " > '" + log + "' 2>&1").c_str());
    if (output) *output = bumpkit::test::read_bytes(log);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

// Every option the issue found ignored by the old hand-kept lists: the second
// run with the option changed rebuilds everything, the provenance records
// the value given, and from-height --depth 16 really makes 16-bit files.
TEST(CliBuildSteps, EveryChangedOptionRebuilds) {
    const std::string dir = make_assets("steps_rebuild", 2);
    struct Case {
        const char* name;
        std::string in;
        Args chain, changed;
    };
    const std::vector<Case> cases{
        {"shade --light", "/n", {"shade"}, {"shade", "--light", "1,0,1"}},
        {"shade --y", "/n", {"shade"}, {"shade", "--y", "down"}},
        {"shade --tolerance", "/n", {"shade"}, {"shade", "--tolerance", "0.05"}},
        {"shade --background",
         "/n",
         {"shade", "--geometry", "sphere", "--size", "24x24"},
         {"shade", "--geometry", "sphere", "--size", "24x24", "--background", "1,0,0"}},
        {"from-height --depth",
         "/in",
         {"from-height", "--depth", "8"},
         {"from-height", "--depth", "16"}},
        {"polar --y", "/n", {"polar"}, {"polar", "--y", "down"}},
        {"to-height --y", "/n", {"to-height"}, {"to-height", "--y", "down"}},
        {"to-height --depth", "/n", {"to-height"}, {"to-height", "--depth", "float"}},
    };
    int k = 0;
    for (const Case& c : cases) {
        const std::string ext = c.name == std::string("to-height --depth") ? "tif" : "png";
        const std::string tpl = dir + "/o" + std::to_string(k++) + "/{stem}." + ext;
        RunResult r = run_bumpkit(batch_args(dir + c.in, tpl, c.chain));
        ASSERT_EQ(r.exit_code, 0) << c.name << ": " << r.err;
        EXPECT_EQ(written(r), 2) << c.name << ": " << r.err;
        r = run_bumpkit(batch_args(dir + c.in, tpl, c.chain));
        EXPECT_EQ(written(r), 0) << c.name << " unchanged: " << r.err;
        r = run_bumpkit(batch_args(dir + c.in, tpl, c.changed));
        EXPECT_EQ(written(r), 2) << c.name << " changed: " << r.err;
        r = run_bumpkit(batch_args(dir + c.in, tpl, c.changed));
        EXPECT_EQ(written(r), 0) << c.name << " changed, second run: " << r.err;
    }
    // The provenance holds the values given.
    auto info = bumpkit::read_image_info(dir + "/o0/n1.png");
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info.value().attribute("bumpkit:parameters"), "--light 1,0,1");
    EXPECT_NE(info.value().attribute("bumpkit:settings").find("light=1,0,1:"), std::string::npos)
        << info.value().attribute("bumpkit:settings");
    auto deep = bumpkit::read_image_info(dir + "/o4/h1.png");
    ASSERT_TRUE(deep.ok());
    EXPECT_EQ(deep.value().type, bumpkit::PixelType::u16) << "--depth 16 took effect";
}

// A file the chain reads besides its input is keyed by content: a changed
// albedo rebuilds, a touched one does not; a changed input rebuilds even
// when its time stamp is older than the output.
TEST(CliBuildSteps, FilesReadAreKeyedByContent) {
    const std::string dir = make_assets("steps_content", 2);
    const std::string albedo = dir + "/albedo.png";
    ASSERT_EQ(run_bumpkit({"from-height", dir + "/in/h2.png", "-o", albedo, "--depth", "8", "-q"})
                  .exit_code,
              0);
    const Args chain{"shade", "--albedo", albedo};
    const std::string tpl = dir + "/o/{stem}.png";
    ASSERT_EQ(written(run_bumpkit(batch_args(dir + "/n", tpl, chain))), 2);
    fs::last_write_time(albedo, fs::file_time_type::clock::now() + std::chrono::seconds(5));
    EXPECT_EQ(written(run_bumpkit(batch_args(dir + "/n", tpl, chain))), 0) << "touched only";
    ASSERT_EQ(run_bumpkit({"from-height", dir + "/in/h1.png", "-o", albedo, "--depth", "8", "-q"})
                  .exit_code,
              0);
    EXPECT_EQ(written(run_bumpkit(batch_args(dir + "/n", tpl, chain))), 2) << "changed";
    // A single run with --if-changed uses the same key: up to date, untouched.
    const auto before = fs::last_write_time(dir + "/o/n1.png");
    const RunResult single = run_bumpkit(
        {"shade", dir + "/n/n1.png", "--albedo", albedo, "-o", dir + "/o/n1.png", "--if-changed"});
    EXPECT_EQ(single.exit_code, 0) << single.err;
    EXPECT_NE(single.out.find("up to date"), std::string::npos) << single.out;
    EXPECT_EQ(fs::last_write_time(dir + "/o/n1.png"), before);
}

// Options declared output-neutral (cli/stage_key.cpp) do not change a byte:
// every chainable subcommand that writes, with each of them.
TEST(CliBuildSteps, OutputNeutralOptionsLeaveTheBytesAlone) {
    const std::string dir = make_assets("steps_neutral", 1);
    const std::string n = dir + "/n/n1.png", h = dir + "/in/h1.png";
    struct Sub {
        Args base;
        Args extra_neutral;
    };
    const std::vector<Sub> subs{
        {{"from-height", h}, {"--stream", "off"}},
        {{"polar", n}, {}},
        {{"convert", n, "--to", "octahedral"}, {}},
        {{"blend", n, n}, {}},
        {{"to-height", n}, {}},
        {{"mip", n, "--filter", "kaiser"}, {}},
        {{"shade", n, "--geometry", "sphere", "--size", "40x40"}, {"--explain"}},
        {{"synth", "--size", "40"}, {}},
    };
    // All of them in one run per subcommand (threads and SIMD alone are
    // also covered by the determinism tests of each subcommand).
    const Args neutral{"--threads",    "3",      "--simd",       "off",  "--quiet",
                       "--max-pixels", "100000", "--max-memory", "4000", "--if-changed",
                       "--timings"};
    int k = 0;
    for (const Sub& s : subs) {
        const std::string ext = s.base.front() == "mip" ? ".exr" : ".png";
        const std::string ref = dir + "/ref" + std::to_string(k) + ext;
        const std::string out = dir + "/neutral" + std::to_string(k++) + ext;
        Args a = s.base;
        a.insert(a.end(), {"-o", ref});
        const RunResult r = run_bumpkit(a);
        ASSERT_EQ(r.exit_code, 0) << s.base.front() << ": " << r.err;
        Args b = s.base;
        b.insert(b.end(), neutral.begin(), neutral.end());
        b.insert(b.end(), s.extra_neutral.begin(), s.extra_neutral.end());
        b.insert(b.end(), {"-o", out});
        const RunResult rv = run_bumpkit(b);
        ASSERT_EQ(rv.exit_code, 0) << s.base.front() << ": " << rv.err;
        EXPECT_TRUE(bumpkit::test::read_bytes(out) == bumpkit::test::read_bytes(ref))
            << s.base.front() << ": an output-neutral option changed the output's bytes";
    }
}

// The Ninja file and batch agree on "up to date", edge by edge, with the real
// ninja: right after a batch, ninja runs every edge once (it has no log yet)
// and each finds its output up to date and leaves it alone; the next ninja
// has no work; a batch after ninja finds everything up to date; a changed
// albedo rebuilds exactly the outputs that read it.
TEST(CliBuildSteps, NinjaEdgesAreCompleteAndAgreeWithBatch) {
    const std::string dir = make_assets("steps_ninja", 3);
    for (int i : {1, 2})
        ASSERT_EQ(run_bumpkit({"from-height", dir + "/in/h" + std::to_string(i) + ".png", "-o",
                               dir + "/alb" + std::to_string(i) + ".png", "--depth", "8", "-q"})
                      .exit_code,
                  0);
    // (Manifest paths are relative to the manifest; option values are not.)
    std::ofstream(dir + "/list.txt")
        << "in/h1.png out/p1.png @shade --albedo " << dir
        << "/alb1.png\nin/h2.png out/p2.png @shade --albedo " << dir
        << "/alb2.png\nin/h3.png out/p3.png @shade --albedo " << dir << "/alb1.png\n";
    const Args batch{"batch", "--manifest", dir + "/list.txt", "--", "from-height",
                     "then",  "shade"};
    Args emit = batch;
    emit.insert(emit.begin() + 3, {"--emit-ninja", dir + "/build.ninja", "--dry-run"});
    ASSERT_EQ(run_bumpkit(emit).exit_code, 0);
    const std::string ninja = bumpkit::test::read_bytes(dir + "/build.ninja");
    EXPECT_NE(ninja.find("restat = 1"), std::string::npos);
    EXPECT_NE(ninja.find("in/h2.png " + dir + "/alb2.png | " + std::string(BUMPKIT_EXE)),
              std::string::npos)
        << ninja;

    const RunResult first = run_bumpkit(batch);
    ASSERT_EQ(written(first), 3) << first.err;
    std::map<std::string, fs::file_time_type> t0;
    for (const char* f : {"p1", "p2", "p3"})
        t0[f] = fs::last_write_time(dir + "/out/" + f + ".png");
    std::string log;
    ASSERT_EQ(shell(dir, "ninja -f build.ninja", &log), 0) << log;
    for (const char* f : {"p1", "p2", "p3"})
        EXPECT_EQ(fs::last_write_time(dir + "/out/" + f + ".png"), t0[f]) << f << " rewritten";
    ASSERT_EQ(shell(dir, "ninja -f build.ninja", &log), 0) << log;
    EXPECT_NE(log.find("no work to do"), std::string::npos) << log;
    RunResult again = run_bumpkit(batch);
    EXPECT_EQ(written(again), 0) << again.err;

    // Change alb2: only p2 reads it.
    ASSERT_EQ(run_bumpkit({"from-height", dir + "/in/h3.png", "-o", dir + "/alb2.png", "--depth",
                           "8", "-q"})
                  .exit_code,
              0);
    const std::string p2_before = bumpkit::test::read_bytes(dir + "/out/p2.png");
    ASSERT_EQ(shell(dir, "ninja -f build.ninja", &log), 0) << log;
    EXPECT_NE(log.find("[1/1]"), std::string::npos) << "one edge ran: " << log;
    EXPECT_NE(log.find("out/p2.png"), std::string::npos) << log;
    EXPECT_NE(bumpkit::test::read_bytes(dir + "/out/p2.png"), p2_before);
    for (const char* f : {"p1", "p3"})
        EXPECT_EQ(fs::last_write_time(dir + "/out/" + f + ".png"), t0[f]) << f;
    ASSERT_EQ(shell(dir, "ninja -f build.ninja", &log), 0) << log;
    EXPECT_NE(log.find("no work to do"), std::string::npos) << log;
    EXPECT_EQ(written(run_bumpkit(batch)), 0);
}

// N shards run at the same time into one tree build exactly the unsharded
// batch, byte for byte, and each output is written by one shard only.
TEST(CliBuildSteps, ConcurrentShardsBuildTheUnshardedBatch) {
    const std::string dir = make_assets("steps_shards", 12);
    const Args chain{"from-height", "--strength", "0.1"};
    ASSERT_EQ(written(run_bumpkit(batch_args(dir + "/in", dir + "/whole/{stem}.png", chain))), 12);
    constexpr int kShards = 3;
    std::vector<RunResult> results(kShards);
    std::vector<std::thread> threads;
    for (int k = 0; k < kShards; ++k)
        threads.emplace_back([&, k] {
            results[static_cast<std::size_t>(k)] = run_bumpkit(
                batch_args(dir + "/in", dir + "/sharded/{stem}.png", chain,
                           {"--shard", std::to_string(k + 1) + "/" + std::to_string(kShards)}));
        });
    for (auto& t : threads)
        t.join();
    int total = 0;
    for (const RunResult& r : results) {
        EXPECT_EQ(r.exit_code, 0) << r.err;
        EXPECT_NE(r.err.find(" of 12 files"), std::string::npos) << r.err;
        total += written(r);
    }
    EXPECT_EQ(total, 12) << "each output written once";
    for (int i = 1; i <= 12; ++i) {
        const std::string f = "/h" + std::to_string(i) + ".png";
        EXPECT_TRUE(bumpkit::test::read_bytes(dir + "/whole" + f) ==
                    bumpkit::test::read_bytes(dir + "/sharded" + f))
            << f;
    }
    // Bad shard specs are usage errors.
    const RunResult bad =
        run_bumpkit(batch_args(dir + "/in", dir + "/x/{stem}.png", chain, {"--shard", "4/3"}));
    EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

// What a batch leaves out is said; the default extensions are in --help; a
// template field that does not exist is refused before any work.
TEST(CliBuildSteps, SkipsAndRefusalsAreSaid) {
    const std::string dir = bumpkit::test::temp_dir("steps_skips");
    fs::create_directories(dir + "/in");
    synth(dir + "/in/a.png", 1);
    std::ofstream(dir + "/in/notes.txt") << "x";
    std::ofstream(dir + "/in/more.txt") << "x";
    RunResult r = run_bumpkit(batch_args(dir + "/in", dir + "/in/{stem}_n.png", {"from-height"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("2 files skipped: .txt is not in --extensions"), std::string::npos)
        << r.err;
    // The output now sits in the input tree: the next run skips it, says so,
    // and finds a.png's output up to date.
    r = run_bumpkit(batch_args(dir + "/in", dir + "/in/{stem}_n.png", {"from-height"}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("1 file skipped: outputs of this batch"), std::string::npos) << r.err;
    EXPECT_EQ(written(r), 0) << r.err;
    const RunResult help = run_bumpkit({"batch", "--help"});
    EXPECT_NE(help.out.find(".png,.tif,.tiff,.exr,.tga,.jpg,.jpeg,.dds"), std::string::npos)
        << help.out;
    const RunResult field =
        run_bumpkit(batch_args(dir + "/in", dir + "/o/{foo}.png", {"from-height"}));
    EXPECT_EQ(field.exit_code, 2);
    EXPECT_NE(field.err.find("unknown field {foo}"), std::string::npos) << field.err;
    EXPECT_FALSE(fs::exists(dir + "/o"));
    const RunResult nan = run_bumpkit(batch_args(dir + "/in/a.png", dir + "/o/{stem}.png",
                                                 {"from-height"}, {"--max-memory", "nan"}));
    EXPECT_EQ(nan.exit_code, 2) << nan.err;
    // --json - is standard output, not a file named '-'.
    const RunResult json = run_bumpkit(
        batch_args(dir + "/in/a.png", dir + "/j/{stem}.png", {"from-height"}, {"--json", "-"}));
    EXPECT_EQ(json.exit_code, 0) << json.err;
    EXPECT_EQ(json.out.rfind("{\"seconds\": ", 0), 0u) << json.out;
    EXPECT_FALSE(fs::exists("-"));
    const RunResult nl = run_bumpkit({"batch", dir + "/in/a.png", "--out", dir + "/o/a\nb.png",
                                      "--emit-ninja", dir + "/b.ninja", "--", "from-height"});
    EXPECT_EQ(nl.exit_code, 2) << nl.err;
    EXPECT_FALSE(fs::exists(dir + "/b.ninja"));
}

// An input replaced while its run is going gives an output made from the old
// bytes; its key holds the hash of the bytes actually read, so the next run
// finds it out of date (time stamps would call it up to date: the output is
// newer than the replaced input).
TEST(CliBuildSteps, AnInputReplacedDuringTheRunIsRebuiltNextTime) {
    const std::string dir = bumpkit::test::temp_dir("steps_replaced");
    const std::string in = dir + "/h.png", mid = dir + "/mid.png", out = dir + "/out.png";
    synth(in, 1, "64");
    synth(dir + "/other.png", 2, "64");
    // The chain reads h.png first, writes mid.png, then renders for a while.
    const Args run{"from-height", in,          "-o",        mid,          "then",
                   "shade",       "--size",    "2048x2048", "--geometry", "sphere",
                   "--method",    "reference", "-o",        out,          "--if-changed"};
    RunResult result;
    std::thread t([&] { result = run_bumpkit(run); });
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!fs::exists(mid) && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const bool replaced_in_time = !fs::exists(out);
    fs::rename(dir + "/other.png", in);  // atomically, as a sync tool would
    t.join();
    ASSERT_EQ(result.exit_code, 0) << result.err;
    ASSERT_TRUE(replaced_in_time) << "the render finished before the input was replaced";
    const RunResult again = run_bumpkit(run);
    ASSERT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(again.out.find("up to date"), std::string::npos)
        << "an output made from the old bytes was taken as up to date";
    const RunResult third = run_bumpkit(run);
    EXPECT_NE(third.out.find("up to date"), std::string::npos) << third.out;
}

// Every file a stage writes counts for "up to date": mip's level files and
// gloss chain, --json reports; a check at the end of a chain always runs
// (its verdict is not stored); options the chain already gives are not given
// twice by batch.
TEST(CliBuildSteps, EveryWrittenFileCountsAndChecksAlwaysRun) {
    const std::string dir = make_assets("steps_written", 1);
    const std::string n = dir + "/n/n1.png", m = dir + "/m.png", g = dir + "/g.png";
    const Args mip{"mip", n, "-o", m, "--gloss", g, "--if-changed"};
    ASSERT_EQ(run_bumpkit(mip).exit_code, 0);
    RunResult r = run_bumpkit(mip);
    EXPECT_NE(r.out.find("up to date"), std::string::npos) << r.out << r.err;
    fs::remove(dir + "/g_mip3.png");
    r = run_bumpkit(mip);
    EXPECT_EQ(r.out.find("up to date"), std::string::npos) << "a missing gloss level";
    EXPECT_TRUE(fs::exists(dir + "/g_mip3.png"));

    const std::string json = dir + "/c.json";
    const Args convert{"convert", n, "-o", dir + "/c.png", "--json", json, "--if-changed"};
    ASSERT_EQ(run_bumpkit(convert).exit_code, 0);
    fs::remove(json);
    r = run_bumpkit(convert);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(json)) << "a missing report is made again";

    const Args check{"from-height", dir + "/in/h1.png", "-o",       dir + "/v.png", "--if-changed",
                     "then",        "validate",         "--strict", "--expect-y",   "down"};
    const int first = run_bumpkit(check).exit_code;
    EXPECT_EQ(first, 1) << "an up-convention map is not confirmed as down";
    EXPECT_EQ(run_bumpkit(check).exit_code, first) << "the check ran again";

    const RunResult threads = run_bumpkit(
        batch_args(dir + "/in", dir + "/t/{stem}.png", {"from-height", "--threads", "1", "-q"}));
    EXPECT_EQ(threads.exit_code, 0) << threads.err;
    EXPECT_EQ(written(threads), 1) << threads.err;
}
