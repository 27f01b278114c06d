// Tier 3: values that reach an output or a limit: no Inf/NaN in any written
// texel (half and float outputs are clamped to their largest finite value and
// the clamp is counted), ranged options refuse NaN/Inf, size options and the
// per-subcommand memory estimate hold (checked under RLIMIT_AS), --json -
// means standard output, --keep-alpha into JPEG is refused, --nan-as takes any
// finite value, SOURCE_DATE_EPOCH is validated.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <limits>
#include <regex>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

extern char** environ;

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

// Samples of a written file that are not finite, and its largest |sample|.
struct Finite {
    long nonfinite = 0;
    double largest = 0;
};
Finite scan(const std::string& path) {
    Finite f;
    auto img = bumpkit::read_image(path);
    EXPECT_TRUE(img.ok()) << path << ": " << (img.ok() ? "" : img.status().message());
    if (!img.ok()) return f;
    const bumpkit::Image& px = img.value().pixels;
    for (std::size_t i = 0; i < px.sample_count(); ++i) {
        const float v = px.data()[i];
        if (!std::isfinite(v))
            ++f.nonfinite;
        else
            f.largest = std::max(f.largest, std::fabs(static_cast<double>(v)));
    }
    return f;
}

// Writes a float EXR of w x h x c samples, each `value(x, y, c)`.
template <class F>
std::string write_exr(const std::string& path, int w, int h, int c, F value) {
    bumpkit::PixelBuffer px(bumpkit::PixelType::f32, w, h, c);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k)
                px.row<float>(y)[x * c + k] = value(x, y, k);
    bumpkit::WriteOptions o;
    o.type = bumpkit::PixelType::f32;
    EXPECT_TRUE(bumpkit::write_image(path, px, o).ok()) << path;
    return path;
}

// A 64x64 16-bit normal map of steep bumps, made once.
const std::string& steep_map() {
    static const std::string p = [] {
        const std::string dir = temp_dir("values_maps");
        const std::string n = dir + "/steep.png";
        const auto r = run_bumpkit({"synth", "--pattern", "steep", "--size", "64", "then",
                                    "from-height", "--strength", "4", "-o", n, "-q"});
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return n;
    }();
    return p;
}

struct Spawned : RunResult {};

// Runs bumpkit with extra environment variables and, when `as_limit` is not
// 0, under `prlimit --as` (the limit applies to the bumpkit process only, not
// to this test process). Output goes through files, read back.
Spawned spawn(const Args& args, const std::vector<std::string>& env = {},
              unsigned long long as_limit = 0) {
    static std::atomic<int> counter{0};
    const std::string dir = temp_dir("values_spawn_" + std::to_string(counter++));
    const std::string out = dir + "/out", err = dir + "/err";
    std::vector<std::string> argv_s;
    if (as_limit > 0) {
        argv_s = {"/usr/bin/prlimit", "--core=0", "--as=" + std::to_string(as_limit), "--"};
    }
    argv_s.push_back(BUMPKIT_EXE);
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> env_s;
    for (char** e = environ; *e; ++e)
        env_s.emplace_back(*e);
    env_s.insert(env_s.end(), env.begin(), env.end());
    std::vector<char*> envp;
    for (auto& e : env_s)
        envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = -1;
    const int rc = ::posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    Spawned r;
    if (rc != 0) return r;
    int status = 0;
    ::waitpid(pid, &status, 0);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = read_bytes(out);
    r.err = read_bytes(err);
    return r;
}

}  // namespace

// Item 9. shade into half EXR: --intensity 100000 and --ambient 70000 render
// linear values beyond 65504, which half stores as Inf. They are clamped to
// 65504 and counted on the summary line; float outputs keep them.
TEST(CliValues, ShadeHalfOutputHasNoInf) {
    const std::string dir = temp_dir("values_shade");
    for (const Args& extra : {Args{"--intensity", "100000"}, Args{"--ambient", "70000"}}) {
        Args a{"shade", steep_map(), "-o", dir + "/o.exr"};
        a.insert(a.end(), extra.begin(), extra.end());
        const auto r = run_bumpkit(a);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_TRUE(contains(r.out, "texels clamped to the largest half value")) << r.out;
        const Finite f = scan(dir + "/o.exr");
        EXPECT_EQ(f.nonfinite, 0) << extra[0];
        EXPECT_EQ(f.largest, 65504.0) << extra[0];
    }
    const auto r = run_bumpkit(
        {"shade", steep_map(), "-o", dir + "/f.exr", "--ambient", "70000", "--depth", "float"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_FALSE(contains(r.out, "clamped")) << r.out;
    EXPECT_GT(scan(dir + "/f.exr").largest, 65504.0);
}

// Item 9. to-height --range raw with a tiny gain gives heights in the
// millions: half storage clamps them (and the report counts them).
TEST(CliValues, ToHeightRawHalfHasNoInf) {
    const std::string dir = temp_dir("values_to_height");
    const auto r =
        run_bumpkit({"to-height", steep_map(), "--range", "raw", "--texel-strength", "0.0001",
                     "--depth", "half", "-o", dir + "/h.exr", "--json", dir + "/h.json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "texels clamped to the largest half value")) << r.out;
    const Finite f = scan(dir + "/h.exr");
    EXPECT_EQ(f.nonfinite, 0);
    EXPECT_EQ(f.largest, 65504.0);
    const std::string json = read_bytes(dir + "/h.json");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(json, m, std::regex("\"clamped_to_largest\": ([0-9]+)"))) << json;
    EXPECT_GT(std::stol(m[1]), 0);
}

// Item 9. convert --keep-length keeps vectors of length 1e6: half clamps
// them to 65504 instead of writing Inf.
TEST(CliValues, ConvertKeepLengthHalfHasNoInf) {
    const std::string dir = temp_dir("values_convert");
    const std::string in = write_exr(dir + "/long.exr", 16, 16, 3, [](int x, int, int k) {
        return k == 2 ? 1e6f : (x % 2 ? 0.5f : -0.5f);
    });
    const auto r =
        run_bumpkit({"convert", in, "--keep-length", "--depth", "half", "-o", dir + "/o.exr"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(contains(r.out, "256 texels clamped to the largest half value")) << r.out;
    const Finite f = scan(dir + "/o.exr");
    EXPECT_EQ(f.nonfinite, 0);
    EXPECT_EQ(f.largest, 65504.0);
}

// Item 7. An option that makes an image of a given size is held to
// --max-pixels and --max-memory before anything is allocated: a usage error.
TEST(CliValues, SizeOptionsRespectLimits) {
    const std::string dir = temp_dir("values_size");
    const std::string out = dir + "/o.png";
    const Snapshot before = snapshot(dir);
    const std::vector<Args> runs{
        {"shade", steep_map(), "--size", "65536x65536", "-o", out},
        {"shade", steep_map(), "--size", "1000x1000", "--max-pixels", "999999", "-o", out},
        {"shade", steep_map(), "--size", "4096x4096", "--max-memory", "100", "-o", out},
        {"synth", "--size", "65536", "-o", out},
        {"synth", "--width", "4096", "--height", "4096", "--max-memory", "100", "-o", out},
    };
    const auto results = run_all(runs);
    for (std::size_t i = 0; i < runs.size(); ++i) {
        SCOPED_TRACE(runs[i][0] + " " + runs[i][runs[i][0] == "shade" ? 3 : 2]);
        expect_clean_failure(results[i], {{2}, {}, {"--max-pixels", "--max-memory"}});
    }
    EXPECT_EQ(changes(before, snapshot(dir)), "");
}

// Item 7 and 11. Ranged floating options refuse NaN and Inf (CLI::Range lets
// NaN through: its comparisons are false); --max-memory nan would disable the
// limit, --shininess nan made an all-zero gloss chain.
TEST(CliValues, NonFiniteOptionValuesRefused) {
    const std::string dir = temp_dir("values_nonfinite");
    const std::vector<Args> runs{
        {"from-height", testdata("wooden_planks_hm.png"), "-o", dir + "/a.png", "--max-memory",
         "nan"},
        {"polar", steep_map(), "-o", dir + "/b.png", "--max-memory", "inf"},
        {"mip", steep_map(), "-o", dir + "/c.exr", "--gloss", dir + "/g.exr", "--shininess", "nan"},
        {"lut", "-o", dir + "/l.h", "--shininess", "nan"},
        {"shade", steep_map(), "-o", dir + "/d.png", "--intensity", "nan"},
        {"shade", steep_map(), "-o", dir + "/d.png", "--kd", "-nan"},
        {"from-height", testdata("wooden_planks_hm.png"), "-o", dir + "/e.png", "--strength",
         "nan"},
        {"from-height", testdata("wooden_planks_hm.png"), "-o", dir + "/e.png", "--nan-as", "inf"},
    };
    const auto results = run_all(runs);
    for (std::size_t i = 0; i < runs.size(); ++i) {
        SCOPED_TRACE(runs[i][0] + " " + runs[i][runs[i].size() - 2]);
        expect_clean_failure(results[i], {{2}, {runs[i][runs[i].size() - 2]}, {"finite"}});
    }
    EXPECT_TRUE(fs::is_empty(dir));
}

// Item 7. Each subcommand's estimate (the refusal's "needs about N MiB" at
// 1024x1024) holds: --max-memory N - 1 refuses it before reading pixels; its
// peak RSS less a 256x256 run's (the start-up) is at most N; and under
// RLIMIT_AS = start-up address space + N MiB it succeeds.
TEST(CliValues, MemoryEstimateHoldsForEverySubcommand) {
    if (under_address_sanitizer()) GTEST_SKIP() << "RLIMIT_AS is meaningless under ASan";
    const std::string dir = temp_dir("values_mem");
    for (const auto& x :
         run_all({{"synth", "--pattern", "bumps", "--size", "1024", "-o", dir + "/h.png", "then",
                   "from-height", "-o", dir + "/n.png", "-q"},
                  {"synth", "--pattern", "bumps", "--size", "256", "-o", dir + "/hs.png", "then",
                   "from-height", "-o", dir + "/ns.png", "-q"}}))
        ASSERT_EQ(x.exit_code, 0) << x.err;
    // A subcommand on the 1024x1024 map ("s": on the 256x256 one, large
    // enough for the worker threads to start, whose stacks and malloc arenas
    // are part of the start-up address space).
    auto command = [&](const std::string& sub, const std::string& s) -> Args {
        const std::string h = dir + "/h" + s + ".png", n = dir + "/n" + s + ".png";
        const std::string o = dir + "/o_" + sub + s;
        // (Whole image: under a limit only its stream fits, from-height
        // streams instead; CliFromHeight.Stream* hold that path.)
        if (sub == "from-height")
            return {"from-height", h, "--stream", "off", "-o", o + ".png", "-q"};
        if (sub == "polar") return {"polar", n, "-o", o + ".png", "-q"};
        if (sub == "shade") return {"shade", n, "-o", o + ".png", "-q"};
        if (sub == "convert") return {"convert", n, "-o", o + ".png", "-q"};
        if (sub == "blend") return {"blend", n, n, "-o", o + ".png", "-q"};
        // (PNG level files: an EXR write starts OpenEXR's thread pool, whose
        // stacks are address space, not the working set estimated here.)
        if (sub == "mip-box") return {"mip", n, "--layout", "files", "-o", o + ".png", "-q"};
        if (sub == "mip-kaiser")
            return {"mip", n, "--filter", "kaiser", "--layout", "files", "-o", o + ".png", "-q"};
        if (sub == "mip-gloss")
            return {"mip", n, "--layout", "files", "--gloss", o + "_g.png", "-o", o + ".png", "-q"};
        if (sub == "to-height") return {"to-height", n, "-o", o + ".png", "-q"};
        if (sub == "compare") return {"compare", n, n, "-q"};
        return {"validate", n, "-q"};
    };
    auto with = [](Args a, const std::string& v) {
        a.insert(a.begin() + 1, {"--max-memory", v});
        return a;
    };
    const std::vector<std::string> subs{"from-height", "polar",   "shade",      "convert",
                                        "blend",       "mip-box", "mip-kaiser", "mip-gloss",
                                        "to-height",   "compare", "validate"};
    // N from the refusal under a small limit (larger than the files, which
    // are read whole before their header is judged).
    std::vector<Args> probes;
    for (const auto& sub : subs)
        probes.push_back(with(command(sub, ""), "16"));
    const auto probed = run_all(probes);
    std::vector<long> need;
    for (std::size_t i = 0; i < subs.size(); ++i) {
        std::smatch m;
        ASSERT_TRUE(std::regex_search(probed[i].err, m, std::regex("needs about ([0-9]+) MiB")))
            << subs[i] << ": " << probed[i].err;
        need.push_back(std::stol(m[1]));
        ASSERT_GT(need.back(), 16) << subs[i];
    }
    std::vector<Args> below;
    for (std::size_t i = 0; i < subs.size(); ++i)
        below.push_back(with(command(subs[i], ""), std::to_string(need[i] - 1)));
    const auto refused = run_all(below);
    for (std::size_t i = 0; i < subs.size(); ++i) {
        SCOPED_TRACE(subs[i]);
        expect_clean_failure(refused[i], {{3}, {"over --max-memory"}, {}});
    }
    // The start-up address space: the smallest limit a 256x256 run passes
    // under, to 4 MiB (bisection; a 16x16 run measured the same, 511 MiB, for
    // every subcommand here).
    const Args small = command("validate", "s");
    unsigned long long lo = 64, hi = 2048;  // MiB
    ASSERT_EQ(spawn(small, {}, hi << 20).exit_code, 0);
    while (hi - lo > 4) {
        const unsigned long long mid = (lo + hi) / 2;
        (spawn(small, {}, mid << 20).exit_code == 0 ? hi : lo) = mid;
    }
    // The start-up RSS: the 256x256 run's peak (16x16 runs are within 2 MiB
    // of one another for every subcommand here). The large runs two at a time (two cores).
    // Peak RSS as bumpkit reports it (--timings: VmHWM of its own memory
    // after exec). wait4's ru_maxrss is no use here: posix_spawn's child
    // shares this test's memory until it execs, and Linux keeps that larger
    // peak in the child's maxrss, so every run measured the same.
    const auto peak_mib = [](const Spawned& r) {
        std::smatch m;
        return std::regex_search(r.err, m, std::regex("peak_rss_mib=([0-9.]+)"))
                   ? std::stod(m[1].str())
                   : -1.0;
    };
    Args small_timed = small;
    small_timed.push_back("--timings");
    const Spawned start = spawn(small_timed);
    ASSERT_EQ(start.exit_code, 0) << start.err;
    ASSERT_GT(peak_mib(start), 0.0) << start.err;
    // The estimate is of resident memory; address space also holds each
    // worker thread's stack (8 MiB) and glibc malloc arena (up to 64 MiB
    // reserved), and how many are alive at once depends on the machine's
    // load (the PNG encoder's band workers overlapping the kernel's): one
    // extra thread's worth is allowed (CI on a loaded machine, 2026-12-18:
    // mip --gloss ran out in the encoder under start-up + estimate alone).
    constexpr unsigned long long kThreadAllowance = 72;  // MiB
    for (std::size_t i = 0; i < subs.size(); i += 2) {
        std::vector<std::future<Spawned>> runs;
        for (std::size_t k = i; k < std::min(i + 2, subs.size()); ++k)
            runs.push_back(std::async(std::launch::async, [&, k] {
                Args timed = command(subs[k], "");
                timed.push_back("--timings");
                return spawn(timed, {},
                             (hi + kThreadAllowance + static_cast<unsigned long long>(need[k]))
                                 << 20);
            }));
        for (std::size_t k = i; k < std::min(i + 2, subs.size()); ++k) {
            const Spawned big = runs[k - i].get();
            SCOPED_TRACE(subs[k] + ": estimate " + std::to_string(need[k]) + " MiB, start-up " +
                         std::to_string(hi) + " MiB of address space");
            EXPECT_EQ(big.exit_code, 0) << big.err;
            ASSERT_GT(peak_mib(big), 0.0) << big.err;
            const long grown_mib = std::lround(peak_mib(big) - peak_mib(start));
            EXPECT_GT(grown_mib, 0) << "a 1024x1024 run holds more than a 256x256 one";
            EXPECT_LE(grown_mib, need[k]) << "peak RSS " << peak_mib(big) << " MiB";
            std::cout << "[memory] " << subs[k] << " 1024x1024: peak RSS over start-up "
                      << grown_mib << " MiB, estimate " << need[k] << " MiB\n";
        }
    }
}

// Item 11. --json - writes the report on standard output (progress lines go
// to stderr then); with the image on standard output too it is refused.
TEST(CliValues, JsonDashIsStandardOutput) {
    const std::string dir = temp_dir("values_json");
    fs::current_path(dir);
    const auto r = run_bumpkit({"convert", steep_map(), "-o", dir + "/o.png", "--json", "-"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.rfind("{\"input\": ", 0), 0u) << r.out;
    EXPECT_EQ(line_count(r.out), 1) << r.out;
    EXPECT_TRUE(contains(r.err, "bumpkit: convert: wrote")) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/-"));
    const auto v = run_bumpkit({"validate", steep_map(), "--json", "-"});
    EXPECT_NE(v.out.find("{"), std::string::npos) << v.out;
    EXPECT_FALSE(fs::exists(dir + "/-"));
    const auto b = run_bumpkit({"bench", steep_map(), "--repetitions", "1", "--json", "-"});
    ASSERT_EQ(b.exit_code, 0) << b.err;
    EXPECT_EQ(b.out.rfind("{\"machine\": ", 0), 0u) << b.out.substr(0, 200);
    EXPECT_TRUE(contains(b.err, "bumpkit bench:")) << b.err;  // the table, off stdout
    EXPECT_FALSE(fs::exists(dir + "/-"));
    const Snapshot before = snapshot(dir);
    const auto both = run_bumpkit({"convert", steep_map(), "-o", "-", "--json", "-"});
    expect_clean_failure(both, {{2}, {"--json -"}, {"standard output"}});
    EXPECT_EQ(changes(before, snapshot(dir)), "");
}

// Item 11. --keep-alpha into a JPEG would drop the alpha without a word.
TEST(CliValues, KeepAlphaIntoJpegRefused) {
    const std::string dir = temp_dir("values_jpeg");
    const std::string rgba = write_exr(dir + "/rgba.exr", 8, 8, 4,
                                       [](int x, int y, int) { return 0.1f * float(x + y); });
    const Snapshot before = snapshot(dir);
    const auto r =
        run_bumpkit({"from-height", rgba, "--keep-alpha", "-o", dir + "/o.jpg", "--depth", "8"});
    expect_clean_failure(r, {{2}, {"--keep-alpha", "o.jpg"}, {"JPEG"}});
    EXPECT_EQ(changes(before, snapshot(dir)), "");
    const auto ok = run_bumpkit({"from-height", rgba, "--keep-alpha", "-o", dir + "/o.png"});
    EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

// Item 11. --nan-as takes any finite value: 1e308 was refused as "not
// finite". It is beyond float and stored as the largest float; where the
// replaced heights then overflow the slopes, the error says so (not "use
// --nan-as", which was given). A value the slopes hold makes a flat map.
TEST(CliValues, NanAsAnyFiniteValue) {
    const std::string dir = temp_dir("values_nan_as");
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::string all =
        write_exr(dir + "/all.exr", 8, 8, 1, [&](int, int, int) { return nan; });
    const std::string some =
        write_exr(dir + "/some.exr", 8, 8, 1, [&](int x, int, int) { return x == 3 ? nan : 0.0f; });
    const auto flat = run_bumpkit({"from-height", all, "--nan-as", "1e30", "-o", dir + "/f.exr"});
    ASSERT_EQ(flat.exit_code, 0) << flat.err;
    const Finite f = scan(dir + "/f.exr");
    EXPECT_EQ(f.nonfinite, 0);
    EXPECT_EQ(f.largest, 1.0);  // (0, 0, 1) everywhere
    const Snapshot before = snapshot(dir);
    for (const std::string& in : {some, all}) {
        const auto r = run_bumpkit({"from-height", in, "--nan-as", "1e308", "-o", dir + "/s.exr"});
        expect_clean_failure(r, {{3}, {"overflow", "after --nan-as 3.40282e+38", in}, {}});
        EXPECT_FALSE(contains(r.err, "use --nan-as")) << r.err;
    }
    EXPECT_EQ(changes(before, snapshot(dir)), "");
}

// Item 11. SOURCE_DATE_EPOCH stamps DateTime: beyond 9999-12-31T23:59:59Z
// (253402300799), negative or not a number it is an error naming it.
TEST(CliValues, SourceDateEpochValidated) {
    const std::string dir = temp_dir("values_epoch");
    const std::string out = dir + "/o.png";
    for (const char* bad : {"253402300800", "-1", "12abc", "abc", "99999999999999999999", " 5"}) {
        SCOPED_TRACE(bad);
        const auto r =
            spawn({"synth", "--size", "8", "-o", out}, {std::string("SOURCE_DATE_EPOCH=") + bad});
        expect_clean_failure(r, {{2}, {"SOURCE_DATE_EPOCH"}, {}});
        EXPECT_FALSE(fs::exists(out));
        const auto lut =
            spawn({"lut", "-o", dir + "/l.exr"}, {std::string("SOURCE_DATE_EPOCH=") + bad});
        expect_clean_failure(lut, {{2}, {"SOURCE_DATE_EPOCH"}, {}});
        EXPECT_FALSE(fs::exists(dir + "/l.exr"));
    }
    const auto ok =
        spawn({"synth", "--size", "8", "-o", out, "-q"}, {"SOURCE_DATE_EPOCH=253402300799"});
    ASSERT_EQ(ok.exit_code, 0) << ok.err;
    auto img = bumpkit::read_image(out);
    ASSERT_TRUE(img.ok());
    EXPECT_EQ(img.value().info.attribute("DateTime"), "9999:12:31 23:59:59");
}

// Errors that teach (issue 17, item 4): a mistyped subcommand or option is
// named with the nearest real one; a word far from every subcommand lists
// them; text that is no number says so instead of "not in range".
TEST(CliValues, MistakesNameTheWordAndTheNearestFix) {
    const std::string dir = temp_dir("values_teach");
    const std::string h = testdata("wooden_planks_hm.png");
    struct Case {
        Args args;
        std::vector<std::string> says;
    };
    const std::vector<Case> cases{
        {{"frm-height", h, "-o", dir + "/a.png"}, {"'frm-height'", "did you mean 'from-height'"}},
        {{"curvature", h}, {"unknown subcommand 'curvature'", "subcommands: from-height"}},
        {{"from-height", h, "--strenght", "2", "-o", dir + "/a.png"},
         {"no option '--strenght'", "did you mean '--strength'"}},
        {{"shade", h, "--shinyness", "8", "-o", dir + "/a.png"}, {"did you mean '--shininess'"}},
        {{"from-height", h, "--strength", "1/32", "-o", dir + "/a.png"},
         {"'1/32' is not a number"}},
        {{"from-height", h, "--threads", "2.5", "-o", dir + "/a.png"},
         {"'2.5' is not a whole number"}},
        {{"from-height", h, "then", "polr", "-o", dir + "/a.png"}, {"did you mean 'polar'"}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.args[0] + " " + c.args[1]);
        const RunResult r = run_bumpkit(c.args);
        EXPECT_EQ(r.exit_code, 2) << r.err;
        for (const std::string& s : c.says)
            EXPECT_NE(r.err.find(s), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    EXPECT_TRUE(fs::is_empty(dir));
}

// --y takes what other tools call the conventions: gl/opengl = up,
// dx/directx = down, with the same bytes as the canonical names.
TEST(CliValues, YConventionAliases) {
    const std::string dir = temp_dir("values_yalias");
    const std::string h = testdata("wooden_planks_hm.png");
    for (const auto& [canonical, alias] : std::vector<std::pair<std::string, std::string>>{
             {"up", "gl"}, {"up", "opengl"}, {"down", "dx"}, {"down", "directx"}}) {
        const std::string a = dir + "/" + canonical + ".png", b = dir + "/" + alias + ".png";
        ASSERT_EQ(run_bumpkit({"from-height", h, "--y", canonical, "-o", a, "-q"}).exit_code, 0);
        ASSERT_EQ(run_bumpkit({"from-height", h, "--y", alias, "-o", b, "-q"}).exit_code, 0);
        // The key holds the options as given, so only the pixels are compared.
        const RunResult r = run_bumpkit({"compare", a, b, "--tolerance", "0"});
        EXPECT_EQ(r.exit_code, 0) << alias << ": " << r.out << r.err;
    }
    const RunResult help = run_bumpkit({"from-height", "--help"});
    EXPECT_NE(help.out.find("dx, directx = down"), std::string::npos) << help.out;
}

// One vocabulary (issue 17, item 8): --max-memory 0 means "no limit" for
// every subcommand as it does for batch; between 0 and 1 MiB is refused.
TEST(CliValues, MaxMemoryZeroIsNoLimitEverywhere) {
    const std::string dir = temp_dir("values_mem0");
    const std::string h = testdata("wooden_planks_hm.png");
    EXPECT_EQ(
        run_bumpkit({"from-height", h, "--max-memory", "0", "-o", dir + "/a.png", "-q"}).exit_code,
        0);
    EXPECT_EQ(run_bumpkit({"validate", dir + "/a.png", "--max-memory", "0", "-q"}).exit_code, 0);
    EXPECT_EQ(run_bumpkit({"batch", h, "--out", dir + "/b.png", "--max-memory", "0", "-q", "--",
                           "from-height", "--max-memory", "0"})
                  .exit_code,
              0);
    const RunResult r =
        run_bumpkit({"from-height", h, "--max-memory", "0.5", "-o", dir + "/c.png"});
    expect_clean_failure(r, {{2}, {"--max-memory"}, {"0 (no limit) or at least 1"}});
    EXPECT_FALSE(fs::exists(dir + "/c.png"));
}

// One vocabulary (issue 17, item 8): batch takes -o like every subcommand
// (--out still works), compare's B convention is --b-y like blend's
// --detail-y (--y-b still works).
TEST(CliValues, BatchDashOAndCompareBY) {
    const std::string dir = temp_dir("values_vocab");
    const std::string h = testdata("wooden_planks_hm.png");
    ASSERT_EQ(
        run_bumpkit({"batch", h, "-o", dir + "/a_{stem}.png", "-q", "--", "from-height"}).exit_code,
        0);
    ASSERT_EQ(run_bumpkit({"batch", h, "--out", dir + "/b_{stem}.png", "-q", "--", "from-height"})
                  .exit_code,
              0);
    EXPECT_TRUE(read_bytes(dir + "/a_wooden_planks_hm.png") ==
                read_bytes(dir + "/b_wooden_planks_hm.png"));
    const std::string up = dir + "/a_wooden_planks_hm.png", down = dir + "/down.png";
    ASSERT_EQ(run_bumpkit({"from-height", h, "--y", "down", "-o", down, "-q"}).exit_code, 0);
    for (const char* name : {"--b-y", "--y-b"}) {
        // Rounding the flipped green to 8 bits again differs by under 1 degree.
        const RunResult r = run_bumpkit({"compare", up, down, name, "down", "--tolerance", "1"});
        EXPECT_EQ(r.exit_code, 0) << name << ": " << r.out << r.err;
    }
    EXPECT_EQ(run_bumpkit({"compare", up, down, "--tolerance", "1"}).exit_code, 1);
    EXPECT_NE(run_bumpkit({"compare", "--help"}).out.find("--b-y"), std::string::npos);
}

// Item 5. from-height on a normal map warns; batch --skip-normal-maps leaves
// the normal maps of a folder out (and says how many), files named on the
// command line stay.
TEST(CliValues, FromHeightOnANormalMapWarnsAndBatchCanSkipIt) {
    const std::string dir = temp_dir("values_nm_warn");
    const std::string nm = testdata("wooden_planks_nm.png"), hm = testdata("wooden_planks_hm.png");
    const RunResult warned = run_bumpkit({"from-height", nm, "-o", dir + "/x.png"});
    EXPECT_EQ(warned.exit_code, 0) << warned.err;
    EXPECT_NE(warned.err.find("wooden_planks_nm.png looks like a tangent-space normal map"),
              std::string::npos)
        << warned.err;
    const RunResult quiet = run_bumpkit({"from-height", hm, "-o", dir + "/y.png"});
    EXPECT_EQ(quiet.err.find("normal map"), std::string::npos) << quiet.err;
    fs::create_directories(dir + "/mixed");
    fs::copy_file(nm, dir + "/mixed/nm.png");
    fs::copy_file(hm, dir + "/mixed/hm.png");
    const RunResult batch = run_bumpkit({"batch", dir + "/mixed", "-o", dir + "/out/{stem}_n.png",
                                         "--skip-normal-maps", "--", "from-height"});
    EXPECT_EQ(batch.exit_code, 0) << batch.err;
    EXPECT_NE(batch.err.find("1 file skipped: tangent-space normal maps"), std::string::npos)
        << batch.err;
    EXPECT_TRUE(fs::exists(dir + "/out/hm_n.png"));
    EXPECT_FALSE(fs::exists(dir + "/out/nm_n.png"));
    const RunResult named =
        run_bumpkit({"batch", dir + "/mixed/nm.png", "-o", dir + "/named/{stem}_n.png",
                     "--skip-normal-maps", "-q", "--", "from-height"});
    EXPECT_EQ(named.exit_code, 0) << named.err;
    EXPECT_TRUE(fs::exists(dir + "/named/nm_n.png")) << "a file named on the command line is built";
}

// Item 1. Two-channel (BC5-like) and DXT5nm maps are read by every
// subcommand with Z rebuilt, and each says so on a line.
TEST(CliValues, TwoChannelAndDxt5nmMapsAreReadEverywhere) {
    const std::string dir = temp_dir("values_two_channel");
    const std::string n = dir + "/n.png", rg = dir + "/rg.png", d5 = dir + "/d5.png";
    ASSERT_EQ(
        run_bumpkit({"synth", "--size", "64", "then", "from-height", "-o", n, "-q"}).exit_code, 0);
    ASSERT_EQ(run_bumpkit({"convert", n, "-o", rg, "--to", "rg", "-q"}).exit_code, 0);
    ASSERT_EQ(run_bumpkit({"convert", n, "-o", d5, "--swizzle", "1g0r", "-q"}).exit_code, 0);
    for (const auto& [map, says] :
         {std::pair{rg, "read as X and Y"}, std::pair{d5, "read as DXT5nm (X in alpha"}}) {
        SCOPED_TRACE(map);
        const auto r = run_all({
            {"shade", map, "-o", dir + "/s.png"},
            {"compare", n, map, "--tolerance", "0.5"},
            {"blend", map, n, "-o", dir + "/b.png"},
            {"mip", map, "-o", dir + "/m.exr"},
            {"polar", map, "-o", dir + "/p.png"},
        });
        for (const RunResult& x : r) {
            EXPECT_EQ(x.exit_code, 0) << x.out << x.err;
            EXPECT_NE(x.out.find(says), std::string::npos) << x.out;
        }
        const auto v = run_bumpkit({"validate", map, "--strict"});
        EXPECT_EQ(v.exit_code, 1) << "two-channel is a finding under --strict";
        EXPECT_NE(v.out.find("two-channel"), std::string::npos) << v.out;
        EXPECT_NE(v.out.find(" 0 Z<0"), std::string::npos) << v.out;
    }
}

// Item 7. --progress prints "bumpkit: STAGE: PHASE N s" lines on stderr
// once a run passes 1 s (forced: a line per second, for logs); without it,
// and with stderr not a terminal (as here), nothing is added.
TEST(CliValues, ProgressLineWhenForced) {
    const std::string dir = temp_dir("values_progress");
    const auto start = std::chrono::steady_clock::now();
    const RunResult forced = run_bumpkit({"synth", "--pattern", "noise", "--size", "4096",
                                          "--depth", "16", "-o", dir + "/a.png", "--progress"});
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(forced.exit_code, 0) << forced.err;
    if (seconds > 1.5) {
        EXPECT_TRUE(std::regex_search(forced.err, std::regex("bumpkit: synth: [a-z]+ [0-9.]+ s")))
            << seconds << " s: " << forced.err;
    }
    const RunResult plain = run_bumpkit(
        {"synth", "--pattern", "noise", "--size", "4096", "--depth", "16", "-o", dir + "/b.png"});
    ASSERT_EQ(plain.exit_code, 0) << plain.err;
    EXPECT_EQ(plain.err, "") << "no progress when stderr is not a terminal";
}
