// Tier 1 for the command line's own logic: batch's scheduler and plan, and
// the output keys generated from every subcommand's option list. Linked with
// the CLI's objects; no bumpkit process is started.
#include <gtest/gtest.h>
#include <link.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "batch_plan.hpp"
#include "batch_report.hpp"
#include "batch_scheduler.hpp"
#include "bumpkit/io.hpp"
#include "bumpkit/shade.hpp"
#include "common.hpp"
#include "parse_chain.hpp"
#include "run.hpp"
#include "scoped_env.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using namespace bumpkit::cli;

namespace {

// --- scheduler -----------------------------------------------------------------

struct Watch {
    std::mutex m;
    int running = 0, max_running = 0;
    std::uint64_t bytes = 0, max_bytes = 0;
    bool exclusive_overlap = false;
    std::vector<std::size_t> order;
};

void run_watched(const std::vector<JobCost>& jobs, const SchedulerOptions& o, Watch& w,
                 std::vector<int>& runs, std::size_t stop_at = SIZE_MAX) {
    run_jobs(jobs, o, [&](std::size_t i) {
        {
            std::lock_guard<std::mutex> lock(w.m);
            ++runs[i];
            w.order.push_back(i);
            ++w.running;
            w.bytes += jobs[i].bytes;
            w.max_running = std::max(w.max_running, w.running);
            if (w.running > 1) w.max_bytes = std::max(w.max_bytes, w.bytes);
            if (jobs[i].exclusive && w.running > 1) w.exclusive_overlap = true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2 + static_cast<int>(i % 3)));
        {
            std::lock_guard<std::mutex> lock(w.m);
            --w.running;
            w.bytes -= jobs[i].bytes;
        }
        return i != stop_at;
    });
}

}  // namespace

TEST(BatchScheduler, EveryJobOnceInOrderWithinWorkersAndBudget) {
    std::vector<JobCost> jobs;
    for (int i = 0; i < 40; ++i)
        jobs.push_back({static_cast<std::uint64_t>(10 + (i * 37) % 50), false});
    SchedulerOptions o;
    o.workers = 4;
    o.budget = 100;
    Watch w;
    std::vector<int> runs(jobs.size());
    run_watched(jobs, o, w, runs);
    for (std::size_t i = 0; i < jobs.size(); ++i)
        EXPECT_EQ(runs[i], 1) << i;
    EXPECT_LE(w.max_running, 4);
    EXPECT_GE(w.max_running, 2) << "the budget leaves room for two at least";
    EXPECT_LE(w.max_bytes, 100u) << "jobs beside each other stay within the budget";
    // Started in index order. The work records a job after the scheduler let
    // go, so a preempted worker's job may be recorded late by any amount
    // (CI under load: 4 places); but when job j records, every earlier job
    // has started, and at most workers - 1 of them are still running
    // unrecorded: j is recorded at place j - 3 or later, never earlier.
    for (std::size_t k = 0; k < w.order.size(); ++k)
        EXPECT_LE(static_cast<long>(w.order[k]), static_cast<long>(k) + 3) << k;
    // One worker: exactly index order.
    o.workers = 1;
    Watch one;
    std::vector<int> runs_one(jobs.size());
    run_watched(jobs, o, one, runs_one);
    ASSERT_EQ(one.order.size(), jobs.size());
    for (std::size_t k = 0; k < one.order.size(); ++k)
        EXPECT_EQ(one.order[k], k);
}

TEST(BatchScheduler, AJobOverTheBudgetRunsAloneAndExclusiveJobsAlone) {
    std::vector<JobCost> jobs{{10, false}, {500, false}, {10, false}, {10, true},
                              {10, false}, {10, false},  {10, true},  {10, false}};
    SchedulerOptions o;
    o.workers = 3;
    o.budget = 100;
    Watch w;
    std::vector<int> runs(jobs.size());
    run_watched(jobs, o, w, runs);
    for (int r : runs)
        EXPECT_EQ(r, 1);
    EXPECT_FALSE(w.exclusive_overlap);
    EXPECT_LE(w.max_bytes, 100u) << "the 500-byte job never shares";
}

TEST(BatchScheduler, StopStartsNoLaterJob) {
    std::vector<JobCost> jobs(30, JobCost{1, false});
    SchedulerOptions o;
    o.workers = 1;
    Watch w;
    std::vector<int> runs(jobs.size());
    run_watched(jobs, o, w, runs, 5);
    for (std::size_t i = 0; i < jobs.size(); ++i)
        EXPECT_EQ(runs[i], i <= 5 ? 1 : 0) << i;
    for (std::size_t k = 0; k < w.order.size(); ++k)
        EXPECT_EQ(w.order[k], k) << "one worker: strictly in order";
}

// --- plan ----------------------------------------------------------------------------

TEST(BatchPlan, TemplatesExpandKnownFieldsAndRefuseOthers) {
    auto out = expand_template("o/{reldir}/{stem}_n.{ext}", "in/sub/a.png", "in");
    ASSERT_TRUE(out.ok());
    EXPECT_EQ(out.value(), "o/sub/a_n.png");
    EXPECT_EQ(expand_template("{dir}/{name}.x", "in/a.png", "").value(), "in/a.png.x");
    EXPECT_EQ(expand_template("o/{{x}}_{stem}", "a.png", "").value(), "o/{x}_a");
    for (const char* bad : {"o/{foo}.png", "o/{stem", "o/}x", "o/{}.png"}) {
        auto r = expand_template(bad, "a.png", "");
        ASSERT_FALSE(r.ok()) << bad;
        EXPECT_EQ(r.status().code(), bumpkit::ErrorCode::usage);
    }
}

TEST(BatchPlan, ShardsPartitionByOutputAndAddingAFileMovesNoOther) {
    std::vector<std::string> outs;
    for (int i = 0; i < 400; ++i)
        outs.push_back("out/t" + std::to_string(i) + ".png");
    std::map<int, int> count;
    for (const std::string& o : outs) {
        const int k = shard_of(o, 4);
        ASSERT_GE(k, 1);
        ASSERT_LE(k, 4);
        ++count[k];
        EXPECT_EQ(shard_of(o, 4), k) << "deterministic";
    }
    for (int k = 1; k <= 4; ++k)
        EXPECT_GT(count[k], 60) << "shard " << k << " gets a fair share";
    int index = 0, n = 0;
    EXPECT_TRUE(parse_shard("2/8", index, n).ok());
    EXPECT_EQ(index, 2);
    EXPECT_EQ(n, 8);
    for (const char* bad : {"0/4", "5/4", "x/4", "2", "2/0", "-1/3", "1/3/4", ""})
        EXPECT_FALSE(parse_shard(bad, index, n).ok()) << bad;
}

TEST(BatchPlan, SaysWhatItSkippedSkipsItsOwnOutputsAndRefusesCollisions) {
    const std::string dir = bumpkit::test::temp_dir("plan_walk");
    fs::create_directories(dir + "/in/sub");
    for (const char* f : {"/in/a.png", "/in/a_n.png", "/in/b.dds", "/in/c.xyz", "/in/d.xyz",
                          "/in/.a.png.bumpkit-tmp-1-0", "/in/sub/e.png"})
        std::ofstream(dir + f) << "x";
    PlanOptions o;
    o.inputs = {dir + "/in"};
    o.out_template = dir + "/in/{reldir}/{stem}_n.png";  // outputs inside the input tree
    o.extensions = {".png"};
    Plan plan;
    ASSERT_TRUE(make_plan(o, {"from-height"}, plan).ok());
    // a.png -> a_n.png (a_n.png itself is an output: skipped), sub/e.png.
    ASSERT_EQ(plan.entries.size(), 2u);
    EXPECT_EQ(fs::path(plan.entries[0].input).filename(), "a.png");
    EXPECT_EQ(fs::path(plan.entries[1].input).filename(), "e.png");
    std::string said;
    for (const std::string& s : plan.skipped)
        said += s + "\n";
    EXPECT_NE(said.find("1 file skipped: .dds is not in --extensions"), std::string::npos) << said;
    EXPECT_NE(said.find("2 files skipped: .xyz is not in --extensions"), std::string::npos) << said;
    EXPECT_NE(said.find("1 hidden file skipped"), std::string::npos) << said;
    EXPECT_NE(said.find("1 file skipped: outputs of this batch"), std::string::npos) << said;

    // Only .dds files: the error says why nothing was taken.
    PlanOptions d;
    d.inputs = {dir + "/in"};
    d.out_template = dir + "/o/{stem}.png";
    d.extensions = {".tga"};
    Plan none;
    const bumpkit::Status s = make_plan(d, {"from-height"}, none);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.cause().find("is not in --extensions"), std::string::npos) << s.message();

    // Two inputs to one output: refused, naming both.
    PlanOptions c;
    c.inputs = {dir + "/in/a.png", dir + "/in/sub/e.png"};
    c.out_template = dir + "/o/same.png";
    Plan clash;
    const bumpkit::Status cs = make_plan(c, {"from-height"}, clash);
    ASSERT_FALSE(cs.ok());
    EXPECT_NE(cs.message().find("a.png"), std::string::npos) << cs.message();
    EXPECT_NE(cs.message().find("e.png"), std::string::npos) << cs.message();
    // An output that is an input named on the command line: exit 4.
    PlanOptions self;
    self.inputs = {dir + "/in/a.png", dir + "/in/a_n.png"};
    self.out_template = dir + "/in/{stem}_n.png";
    Plan p2;
    EXPECT_EQ(make_plan(self, {"from-height"}, p2).code(), bumpkit::ErrorCode::output);
}

// --- ninja ---------------------------------------------------------------------------

TEST(BatchNinja, EdgesListEveryInputAndTheBinaryAndRefuseInexpressiblePaths) {
    auto text = ninja_file({{"o/a b.png", {"in/a.png", "alb$.png"}, "bumpkit x", {"o/a b.json"}}},
                           "/bin/bk");
    ASSERT_TRUE(text.ok());
    EXPECT_NE(text.value().find("restat = 1"), std::string::npos);
    EXPECT_NE(
        text.value().find("build o/a$ b.png | o/a$ b.json: bumpkit in/a.png alb$$.png | /bin/bk"),
        std::string::npos)
        << text.value();
    // The OpenImageIO module is an implicit input too (a rebuilt one can
    // change the outputs).
    auto with_module = ninja_file({{"o.png", {"in.png"}, "x", {}}}, "/bin/bk", "/lib/bk_oiio.so");
    ASSERT_TRUE(with_module.ok());
    EXPECT_NE(with_module.value().find("build o.png: bumpkit in.png | /bin/bk /lib/bk_oiio.so\n"),
              std::string::npos)
        << with_module.value();
    for (const char* bad : {"o/a\nb.png", "o/a|b.png", "o/a\rb.png"}) {
        auto r = ninja_file({{bad, {"in.png"}, "x", {}}}, "/bin/bk");
        EXPECT_FALSE(r.ok()) << bad;
        auto r2 = ninja_file({{"o.png", {bad}, "x", {}}}, "/bin/bk");
        EXPECT_FALSE(r2.ok()) << bad;
    }
}

// --- keys generated from the option lists ------------------------------------------

namespace {

const char* const kChainable[] = {"from-height", "polar", "convert", "blend",   "to-height",
                                  "mip",         "shade", "synth",   "compare", "validate"};

// Values tried, in order, for an option that takes one; the first the
// option accepts flips it. An option none fits fails the test: add a value.
std::vector<std::string> candidates(const std::string& file) {
    return {"2",
            "0.5",
            "1,0,1",
            "3x5",
            "down",
            "16",
            "sphere",
            "rnm",
            "kaiser",
            "point",
            "rgb",
            "1g0r",
            "raw",
            "wrap,clamp",  // --edge per axis (issue 17, item 10)
            "wrap",
            "files",
            "polar-lut",
            "linear",
            "full",
            "sobel",
            "blue",
            "scene-linear",
            "sRGB texture",
            "perspective",
            "normalize",
            "positive",
            "unsigned",
            "8",
            "octahedral",
            "1:4",
            "angle",
            "noise",
            "a",
            "u16",
            "exr",
            "off",
            "2,3",
            "360",
            "normals",
            "transparent",
            "whiteout",
            file};
}

struct Parsed {
    bool ok = false;
    std::string key;
};

Parsed key_of(const std::string& sub, const std::vector<std::string>& extra,
              const std::string& input, const std::string& out) {
    std::vector<std::string> seg{sub};
    const auto opts = subcommand_options(sub);
    const bool has_input = std::any_of(opts.begin(), opts.end(), [](const OptionInfo& o) {
        return o.positional && (o.name == "input" || o.name == "base" || o.name == "a");
    });
    if (has_input && sub != "synth") seg.push_back(input);
    if (sub == "blend" || sub == "compare") seg.push_back(input);  // detail / b
    seg.insert(seg.end(), extra.begin(), extra.end());
    if (sub != "compare" && sub != "validate") seg.insert(seg.end(), {"-o", out});
    ParsedCommand p = parse_command({seg}, true);
    Parsed r;
    if (p.exit_code >= 0 || p.stages.empty()) return r;
    r.ok = true;
    r.key = chain_key_text(p.stages);
    return r;
}

}  // namespace

TEST(StageKeys, EveryOptionOfEverySubcommandChangesTheKeyOrIsDeclaredNeutral) {
    const std::string dir = bumpkit::test::temp_dir("keys_flip");
    const std::string input = dir + "/in.png", other = dir + "/other.png", out = dir + "/o.png";
    std::ofstream(input) << "x";
    std::ofstream(other) << "y";
    std::size_t checked = 0;
    for (const std::string sub : kChainable) {
        const Parsed base = key_of(sub, {}, input, out);
        ASSERT_TRUE(base.ok) << sub;
        for (const OptionInfo& o : subcommand_options(sub)) {
            const OptionRole role = option_role(sub, o.name);
            if (o.positional || o.name == "--help") continue;
            Parsed flipped;
            std::string used;
            if (o.name == "--output") {
                if (sub == "compare" || sub == "validate") continue;
                flipped = key_of(sub, {}, input, dir + "/elsewhere.png");
            } else if (o.flag) {
                flipped = key_of(sub, {o.name}, input, out);
            } else {
                for (const std::string& v : candidates(other)) {
                    flipped = key_of(sub, {o.name, v}, input, out);
                    if (flipped.ok) {
                        used = v;
                        break;
                    }
                }
            }
            ASSERT_TRUE(flipped.ok)
                << sub << " " << o.name << ": no candidate value parses; add one to candidates()";
            ++checked;
            if (role == OptionRole::neutral)
                EXPECT_EQ(flipped.key, base.key) << sub << " " << o.name << " " << used;
            else
                EXPECT_NE(flipped.key, base.key)
                    << sub << " " << o.name << " " << used
                    << " does not change the key and is not declared output-neutral";
        }
    }
    EXPECT_GT(checked, 150u);
}

// Issue 17, item 10: the per-axis --edge form is in the key (the options as
// given), in its order, and a bad half is refused.
TEST(StageKeys, PerAxisEdgesAreInTheKey) {
    const std::string dir = bumpkit::test::temp_dir("keys_edges");
    const std::string input = dir + "/in.png", out = dir + "/o.png";
    std::ofstream(input) << "x";
    for (const std::string sub : {"from-height", "to-height", "mip"}) {
        const Parsed base = key_of(sub, {}, input, out);
        const Parsed both = key_of(sub, {"--edge", "wrap,clamp"}, input, out);
        const Parsed flipped = key_of(sub, {"--edge", "clamp,wrap"}, input, out);
        const Parsed clamp = key_of(sub, {"--edge", "clamp"}, input, out);
        ASSERT_TRUE(base.ok && both.ok && flipped.ok && clamp.ok) << sub;
        EXPECT_NE(both.key, base.key) << sub;
        EXPECT_NE(both.key, clamp.key) << sub;
        EXPECT_NE(both.key, flipped.key) << sub;
        EXPECT_NE(both.key.find("wrap,clamp"), std::string::npos) << sub << ": " << both.key;
        EXPECT_FALSE(key_of(sub, {"--edge", "wrap,bogus"}, input, out).ok) << sub;
    }
}

TEST(StageKeys, FileOptionsAreKeyedByContentAndTheBuildIsInTheKey) {
    const std::string dir = bumpkit::test::temp_dir("keys_files");
    const std::string input = dir + "/in.png", albedo = dir + "/albedo.png";
    std::ofstream(input) << "x";
    std::ofstream(albedo) << "one";
    const Parsed a = key_of("shade", {"--albedo", albedo}, input, dir + "/o.png");
    std::ofstream(albedo) << "two";
    const Parsed b = key_of("shade", {"--albedo", albedo}, input, dir + "/o.png");
    ASSERT_TRUE(a.ok && b.ok);
    EXPECT_NE(a.key, b.key) << "same path, other content";
    EXPECT_NE(a.key.find(build_id()), std::string::npos);
    EXPECT_GE(build_id().size(), 16u);
    // The input's content enters through output_key.
    EXPECT_NE(output_key(a.key, 1), output_key(a.key, 2));
    // $OCIO is read by shade when no --ocio-config is given.
    const std::string config = dir + "/config.ocio";
    std::ofstream(config) << "ocio_profile_version: 2\n";
    ::setenv("OCIO", config.c_str(), 1);
    const Parsed c = key_of("shade", {}, input, dir + "/o.png");
    std::ofstream(config) << "ocio_profile_version: 2\n# changed\n";
    const Parsed d = key_of("shade", {}, input, dir + "/o.png");
    const Parsed fh1 = key_of("from-height", {}, input, dir + "/o.png");
    ::unsetenv("OCIO");
    const Parsed fh2 = key_of("from-height", {}, input, dir + "/o.png");
    EXPECT_NE(c.key, d.key);
    EXPECT_EQ(fh1.key, fh2.key) << "from-height reads no colour config";
}

// Issue 14: the OpenImageIO module is loaded only by runs that need it, so
// the build ID must not depend on whether it was loaded yet, and it names
// the module by its file: another module file is another key.
TEST(StageKey, BuildIdIsTheSameBeforeAndAfterTheModuleLoads) {
    auto module_loaded = [] {
        bool found = false;
        dl_iterate_phdr(
            [](dl_phdr_info* info, std::size_t, void* out) -> int {
                if (info->dlpi_name != nullptr && std::strstr(info->dlpi_name, "bumpkit_oiio"))
                    *static_cast<bool*>(out) = true;
                return 0;
            },
            &found);
        return found;
    };
    const std::string dir = bumpkit::test::temp_dir("build_id_module");
    const std::string before = compute_build_id();
    ASSERT_FALSE(module_loaded()) << "loaded before any TGA was read";
    bumpkit::WriteOptions w;
    w.type = bumpkit::PixelType::u8;
    ASSERT_TRUE(bumpkit::write_image(dir + "/a.tga", bumpkit::PixelBuffer(w.type, 4, 4, 3), w));
    ASSERT_TRUE(bumpkit::read_image(dir + "/a.tga").ok());
    ASSERT_TRUE(module_loaded());
    EXPECT_EQ(compute_build_id(), before);
    EXPECT_NE(bumpkit::codec_module_identity(), "none");
    {
        // Another file where the module is looked for: another key (the
        // test program itself stands in for a rebuilt module).
        const bumpkit::test::ScopedEnv env("BUMPKIT_OIIO_MODULE", "/proc/self/exe");
        EXPECT_NE(compute_build_id(), before);
    }
    const bumpkit::test::ScopedEnv none("BUMPKIT_OIIO_MODULE", dir + "/missing.so");
    EXPECT_EQ(bumpkit::codec_module_identity(), "none");
}

// Issue 17, item 13: library errors name option fields; the CLI prints the
// flag that sets each.
TEST(FieldFlags, LibraryFieldNamesBecomeFlags) {
    EXPECT_EQ(flags_for_fields("shade: ShadeScene::view needs a non-zero, finite direction"),
              "shade: --view needs a non-zero, finite direction");
    EXPECT_EQ(flags_for_fields("ShadeScene::kd and ShadeScene::ks must be finite and >= 0"),
              "--kd and --ks must be finite and >= 0");
    EXPECT_EQ(flags_for_fields("x: 9x9 exceeds ReadOptions::max_pixels 80"),
              "x: 9x9 exceeds --max-pixels 80");
    EXPECT_EQ(flags_for_fields("no field here"), "no field here");
    // The library's own message names the field, never a flag.
    ShadeScene s;
    s.view = {0, 0, 0};
    Image n(4, 4, 3);
    for (int i = 0; i < 16; ++i)
        n.data()[3 * i + 2] = 1.0f;
    ShadeInputs in;
    in.normals = &n;
    auto r = plan_shade(in, s, ShadeOptions{});
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("ShadeScene::view"), std::string::npos)
        << r.status().message();
    EXPECT_EQ(r.status().message().find("--"), std::string::npos) << r.status().message();
    EXPECT_NE(cli_message(r.status()).find("--view needs"), std::string::npos);
}
