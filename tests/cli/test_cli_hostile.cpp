// Tier 3: every subcommand on every file of the malformed-input corpus
// (testdata/bad/, README.md there lists each file), under a memory limit.
//
// For each (file, subcommand) run:
// - no crash: the exit code is below 128 (a signal gives 128 + signal);
// - a failure obeys the contract of tests/support/contract.hpp (one line,
//   exit 2 or 3, nothing on stdout) and leaves the output folder untouched;
// - files that are not valid images fail with exit 3 in every subcommand;
//   valid_* files are converted by from-height; polarmeta_* files are
//   refused by every reader of polar maps;
// - memory stays under an address-space limit (RLIMIT_AS, not under ASan,
//   whose shadow memory makes that limit meaningless).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "contract.hpp"

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

// bumpkit maps ~0.9 GiB of address space at start-up (shared libraries and
// thread stacks); a corpus file must not push it past this.
constexpr rlim_t kAddressSpaceLimit = rlim_t{3} << 29;  // 1.5 GiB

std::vector<std::string> corpus_images() {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(testdata("bad"))) {
        const std::string name = e.path().filename().string();
        if (name == "README.md" || name.rfind("manifest_", 0) == 0) continue;
        names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    return names;
}

bool starts_with(const std::string& s, const char* prefix) {
    return s.rfind(prefix, 0) == 0;
}

struct Command {
    const char* label;
    Args (*make)(const std::string& in, const std::string& dir);
    bool reads_polar;  ///< refuses every polarmeta_* file
};

const std::vector<Command>& commands() {
    static const std::vector<Command> list = {
        {"from-height",
         [](const std::string& in, const std::string& d) -> Args {
             return {"from-height", in, "-o", d + "/o.png"};
         },
         false},
        {"polar",
         [](const std::string& in, const std::string& d) -> Args {
             return {"polar", in, "-o", d + "/o.png"};
         },
         false},
        {"polar --inverse",
         [](const std::string& in, const std::string& d) -> Args {
             return {"polar", "--inverse", in, "-o", d + "/o.png"};
         },
         true},
        {"shade",
         [](const std::string& in, const std::string& d) -> Args {
             return {"shade", in, "-o", d + "/o.png"};
         },
         true},
        {"bench",
         [](const std::string& in, const std::string& d) -> Args {
             return {"bench",  in,  "--repetitions", "1",          "--methods", "tbn",
                     "--bits", "8", "--json",        d + "/o.json"};
         },
         true},
        {"validate",
         [](const std::string& in, const std::string& d) -> Args {
             return {"validate", in, "--json", d + "/o.json"};
         },
         false},
        {"compare",
         [](const std::string& in, const std::string& d) -> Args {
             return {"compare", in, in, "--heatmap", d + "/o.png"};
         },
         false},
        {"convert",
         [](const std::string& in, const std::string& d) -> Args {
             return {"convert", in, "-o", d + "/o.png", "--to", "rg"};
         },
         true},
        {"blend",
         [](const std::string& in, const std::string& d) -> Args {
             return {"blend", in, in, "-o", d + "/o.png"};
         },
         true},
        {"to-height",
         [](const std::string& in, const std::string& d) -> Args {
             return {"to-height", in, "-o", d + "/o.png"};
         },
         false},
        {"mip",
         [](const std::string& in, const std::string& d) -> Args {
             return {"mip", in, "-o", d + "/o.exr", "--gloss", d + "/g.tif"};
         },
         false},
        {"encode",
         [](const std::string& in, const std::string& d) -> Args {
             return {"encode", in, "-o", d + "/o.ktx2", "--supercompression", "zstd"};
         },
         false},
        {"encode astc",
         [](const std::string& in, const std::string& d) -> Args {
             return {"encode", in, "-o", d + "/o.ktx2", "--format", "astc4x4", "--quality", "fast"};
         },
         false},
    };
    return list;
}

}  // namespace

// One test per subcommand, so ctest spreads them over the cores.
class CliHostileCorpus : public ::testing::TestWithParam<std::size_t> {};

TEST_P(CliHostileCorpus, EveryFile) {
    auto names = corpus_images();
    ASSERT_GE(names.size(), 60u) << "the corpus in testdata/bad/ is incomplete";
    const Command& c = commands()[GetParam()];
    // Under ASan (CI's second stage, where these shards cost the most) the
    // undecodable files run through from-height only: they fail in the reader
    // every subcommand shares, which that shard covers. The other subcommands
    // get the decodable files (valid_*, polarmeta_*), where their own code runs.
    const bool decodable_only = under_address_sanitizer() && GetParam() != 0;
    if (decodable_only)
        std::erase_if(names, [](const std::string& n) {
            return !starts_with(n, "valid_") && !starts_with(n, "polarmeta_");
        });
    struct Run {
        std::string file, label, dir;
        bool reads_polar;
        Snapshot before;
    };
    std::vector<Run> runs;
    std::vector<Args> argv;
    for (const auto& name : names) {
        Run r{name,
              c.label,
              temp_dir("hostile_" + std::to_string(GetParam()) + "_" + name),
              c.reads_polar,
              {}};
        r.before = snapshot(r.dir);
        argv.push_back(c.make(testdata("bad/" + name), r.dir));
        runs.push_back(std::move(r));
    }
    std::vector<RunResult> results;
    {
        const bool limit = !under_address_sanitizer();
        ScopedLimit as(RLIMIT_AS, limit ? kAddressSpaceLimit : RLIM_INFINITY);
        ASSERT_TRUE(!limit || as.ok());
        // A few at a time: the limit is per process, the machine has 2 cores.
        for (std::size_t i = 0; i < argv.size(); i += 8) {
            const std::vector<Args> batch(
                argv.begin() + static_cast<std::ptrdiff_t>(i),
                argv.begin() + static_cast<std::ptrdiff_t>(std::min(i + 8, argv.size())));
            for (auto& r : run_all(batch))
                results.push_back(std::move(r));
        }
    }
    int failures = 0, successes = 0;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        const Run& run = runs[i];
        const RunResult& r = results[i];
        SCOPED_TRACE(run.label + " " + run.file);
        EXPECT_LT(r.exit_code, 128) << "crashed: " << r.err;
        const bool valid = starts_with(run.file, "valid_");
        const bool polar_meta = starts_with(run.file, "polarmeta_");
        if (!valid && !polar_meta) {
            // Not a decodable image at all: every subcommand refuses it as input.
            EXPECT_EQ(contract_problems(r, {{3}, {run.file}, {}}), "") << r.err;
        } else if (polar_meta && run.reads_polar) {
            EXPECT_EQ(contract_problems(r, {{3}, {run.file}, {}}), "") << r.err;
        } else if (valid && run.label == std::string("from-height")) {
            EXPECT_EQ(r.exit_code, 0) << r.err;
        } else if (r.exit_code != 0) {
            // Valid image, wrong kind for this subcommand: usage or input error.
            EXPECT_EQ(contract_problems(r, {{2, 3}, {run.file}, {}}), "") << r.err;
        }
        if (r.exit_code == 0) {
            ++successes;
        } else {
            ++failures;
            EXPECT_EQ(changes(run.before, snapshot(run.dir)), "") << "in " << run.dir;
        }
    }
    // Both outcomes happen, so neither branch above passes vacuously.
    EXPECT_GE(failures, decodable_only ? 0 : 40);
    EXPECT_GE(successes, 2);
}

INSTANTIATE_TEST_SUITE_P(Subcommands, CliHostileCorpus,
                         ::testing::Range(std::size_t{0}, commands().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& p) {
                             std::string name = commands()[p.param].label;
                             std::replace(name.begin(), name.end(), ' ', '_');
                             name.erase(std::unique(name.begin(), name.end()), name.end());
                             std::replace(name.begin(), name.end(), '-', '_');
                             return name;
                         });

// Manifests with absurd contents: refused with the manifest and line named,
// nothing written.
TEST(CliHostile, AbsurdManifests) {
    const std::string dir = temp_dir("hostile_manifest");
    // Copies next to the one valid input they name, so the outputs would land here.
    fs::copy_file(testdata("bad/valid_1x1.png"), dir + "/valid_1x1.png");
    std::vector<std::string> names;
    for (const char* n :
         {"manifest_binary.txt", "manifest_quote.txt", "manifest_stage.txt", "manifest_nul.txt"}) {
        fs::copy_file(testdata(std::string("bad/") + n), dir + "/" + n);
        names.push_back(n);
    }
    // Made here: they exceed the corpus's 4 KB per file.
    write_bytes(dir + "/manifest_long_line.txt",
                "valid_1x1.png " + std::string(100000, 'x') + ".png\n");
    std::string many = "valid_1x1.png out_many.png";
    for (int i = 0; i < 10000; ++i)
        many += " --strength 0.1";
    write_bytes(dir + "/manifest_many_options.txt", many + "\n");
    names.push_back("manifest_long_line.txt");
    names.push_back("manifest_many_options.txt");
    const Snapshot before = snapshot(dir);
    std::vector<Args> argv;
    for (const auto& n : names)
        argv.push_back({"batch", "--manifest", dir + "/" + n, "--", "from-height"});
    const auto r = run_all(argv);
    for (std::size_t i = 0; i < names.size(); ++i) {
        SCOPED_TRACE(names[i]);
        EXPECT_LT(r[i].exit_code, 128);
        EXPECT_NE(r[i].exit_code, 0) << r[i].err;
        EXPECT_TRUE(contains(r[i].err, names[i])) << r[i].err;
    }
    EXPECT_EQ(changes(before, snapshot(dir)), "");

    // Absurd option values in a manifest entry: refused, the entry named.
    fs::copy_file(testdata("bad/manifest_options.txt"), dir + "/manifest_options.txt");
    const auto o =
        run_bumpkit({"batch", "--manifest", dir + "/manifest_options.txt", "--", "from-height"});
    EXPECT_LT(o.exit_code, 128);
    EXPECT_NE(o.exit_code, 0) << o.err;
    EXPECT_TRUE(contains(o.err, "manifest_options.txt")) << o.err;
    EXPECT_FALSE(fs::exists(dir + "/out_a.png"));

    // 10000 repeats of a single-valued option: the entry is refused as a usage
    // error, on one line naming the manifest line and the option.
    const auto m = run_bumpkit(
        {"batch", "--manifest", dir + "/manifest_many_options.txt", "--", "from-height"});
    EXPECT_EQ(m.exit_code, 2) << m.err;
    EXPECT_TRUE(
        contains(m.err, "manifest_many_options.txt:1: bad options for this entry: --strength"))
        << m.err;
    EXPECT_EQ(line_count(m.err), 2) << "the entry's error and the summary: " << m.err;
    EXPECT_FALSE(fs::exists(dir + "/out_many.png"));
}

// --max-memory and --max-pixels are checked from the header: a file whose
// header claims a huge image is refused before anything large is allocated,
// here with the address space capped far below what the image would need.
TEST(CliHostile, DecompressionBombIsRefusedFromTheHeader) {
    const std::string dir = temp_dir("hostile_bomb");
    // 32768x32767 (just under the default --max-pixels) in a 100-byte file.
    const std::string bomb = testdata("bad/bomb_header.png");
    const std::string real = testdata("wooden_planks_hm.png");  // 600x600
    std::vector<RunResult> r;
    {
        const bool limit = !under_address_sanitizer();
        ScopedLimit as(RLIMIT_AS, limit ? kAddressSpaceLimit : RLIM_INFINITY);
        r = run_all({
            {"from-height", bomb, "-o", dir + "/a.png", "--max-memory", "512", "--stream", "off"},
            {"from-height", bomb, "-o", dir + "/b.png", "--max-memory", "100000"},
            {"from-height", real, "-o", dir + "/c.png", "--max-memory", "1"},
            {"from-height", real, "-o", dir + "/d.png", "--max-pixels", "1000"},
            {"batch", real, "--out", dir + "/{stem}_e.png", "--max-memory", "1", "--",
             "from-height"},
            // Streamed, from-height needs only a few rows of it: the run goes
            // ahead within 512 MiB and finds the data missing.
            {"from-height", bomb, "-o", dir + "/f.png", "--max-memory", "512"},
        });
    }
    // 32768 x 32767 x 40 B = 40 GiB, over a 512 MiB limit (the default, half
    // the RAM, depends on the machine).
    EXPECT_EQ(contract_problems(r[0], {{3}, {bomb, "32768x32767"}, {"--max-memory"}}), "");
    // Raised past the image, the decode itself must fail cleanly (exit 3).
    EXPECT_LT(r[1].exit_code, 128) << r[1].err;
    EXPECT_EQ(r[1].exit_code, 3) << r[1].err;
    EXPECT_EQ(contract_problems(r[2], {{3}, {real, "600x600", "--max-memory 1 MiB"}, {}}), "");
    EXPECT_EQ(contract_problems(r[3], {{3}, {real, "--max-pixels 1000"}, {}}), "");
    EXPECT_EQ(r[4].exit_code, 3) << r[4].err;
    EXPECT_TRUE(contains(r[4].err, "--max-memory")) << r[4].err;
    EXPECT_EQ(contract_problems(r[5], {{3}, {bomb}, {"corrupt or truncated"}}), "");
    EXPECT_TRUE(fs::is_empty(dir)) << "a refused run wrote something";
}

// Every corpus file has its line in testdata/bad/README.md.
TEST(CliHostile, ReadmeListsEveryCorpusFile) {
    const std::string readme = read_bytes(testdata("bad/README.md"));
    ASSERT_FALSE(readme.empty());
    int files = 0;
    for (const auto& e : fs::directory_iterator(testdata("bad"))) {
        const std::string name = e.path().filename().string();
        if (name == "README.md" || name[0] == '.') continue;
        ++files;
        EXPECT_NE(readme.find("| " + name + " |"), std::string::npos)
            << name << " is not described";
    }
    EXPECT_GT(files, 60);
}

// SIGKILL while bumpkit writes a large output: the previous output is intact,
// the temporary file is the only trace, and later runs neither mistake it for
// an output nor trip over it.
TEST(CliHostile, KilledWhileWritingLeavesThePreviousOutputIntact) {
    const std::string dir = temp_dir("hostile_kill");
    const std::string out = dir + "/n.exr";
    const auto first = run_bumpkit({"synth", "--size", "64", "--depth", "float", "-o", out, "-q"});
    ASSERT_EQ(first.exit_code, 0) << first.err;
    const std::string previous = read_bytes(out);
    ASSERT_FALSE(previous.empty());

    // 4096x4096 float EXR (192 MiB of samples): the write takes long enough to
    // be caught in the act; the kill comes as soon as the temporary file exists.
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1);
        ::dup2(null, 2);
        ::execl(BUMPKIT_EXE, BUMPKIT_EXE, "synth", "--size", "4096", "--depth", "float",
                "--pattern", "noise", "-o", out.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    bool caught = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
        if (!temp_files(dir).empty()) {
            // Stopped at once (the write of 192 MiB takes a while, but the
            // rename must not slip in before the kill), then killed mid-write
            // if the temporary file is still there.
            ::kill(pid, SIGSTOP);
            caught = ::waitpid(pid, &status, WUNTRACED) == pid && WIFSTOPPED(status) &&
                     !temp_files(dir).empty();
            ::kill(pid, SIGKILL);
            break;
        }
        if (::waitpid(pid, &status, WNOHANG) == pid) break;  // finished before we looked
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (caught) ::waitpid(pid, &status, 0);
    ASSERT_TRUE(caught) << "the writer was not caught while writing";
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    EXPECT_EQ(read_bytes(out), previous) << "the previous output changed";
    const auto leftovers = temp_files(dir);
    ASSERT_EQ(leftovers.size(), 1u) << "expected the killed run's temporary file";

    // A batch over the folder does not take the leftover for an input, and an
    // incremental run does not take it for an output.
    const std::string mirror = temp_dir("hostile_kill_batch");
    const auto b =
        run_bumpkit({"batch", dir, "--out", mirror + "/{stem}_n.png", "--", "from-height"});
    EXPECT_EQ(b.exit_code, 0) << b.err;
    std::vector<std::string> made;
    for (const auto& e : fs::directory_iterator(mirror))
        made.push_back(e.path().filename().string());
    EXPECT_EQ(made, std::vector<std::string>{"n_n.png"}) << b.err;
    // Writing the same output again works and removes nothing it does not own.
    const auto again = run_bumpkit({"synth", "--size", "64", "--depth", "float", "-o", out, "-q"});
    EXPECT_EQ(again.exit_code, 0) << again.err;
    EXPECT_EQ(read_bytes(out), previous) << "deterministic: the same bytes again";
    EXPECT_EQ(temp_files(dir), leftovers);
    // A batch that writes into the folder keeps a recent leftover (a shard on
    // another host may own it) and removes it once it is old enough.
    const auto recent =
        run_bumpkit({"batch", out, "--out", dir + "/{stem}_x.png", "--", "from-height"});
    EXPECT_EQ(recent.exit_code, 0) << recent.err;
    EXPECT_EQ(temp_files(dir), leftovers);
    ::setenv("BUMPKIT_STALE_TEMP_SECONDS", "0", 1);
    const auto clean =
        run_bumpkit({"batch", out, "--out", dir + "/{stem}_y.png", "--", "from-height"});
    ::unsetenv("BUMPKIT_STALE_TEMP_SECONDS");
    EXPECT_EQ(clean.exit_code, 0) << clean.err;
    EXPECT_NE(clean.err.find("removed 1 temporary files left by runs that were killed"),
              std::string::npos)
        << clean.err;
    EXPECT_TRUE(temp_files(dir).empty());
}

// The harness itself: a run past its deadline is killed and named, so a hang
// fails one test with its command line instead of stalling the suite.
TEST(CliHostile, HarnessKillsARunPastItsDeadline) {
    const std::string dir = temp_dir("hostile_deadline");
    ::setenv("BUMPKIT_TEST_RUN_TIMEOUT", "1", 1);
    const auto r = run_bumpkit({"synth", "--size", "4096", "--depth", "float", "--pattern", "noise",
                                "-o", dir + "/n.exr"});
    ::unsetenv("BUMPKIT_TEST_RUN_TIMEOUT");
    EXPECT_EQ(r.exit_code, 128 + SIGKILL) << r.err;
    EXPECT_NE(r.err.find("killed after 1 s: bumpkit synth --size 4096"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(dir + "/n.exr"));
}
