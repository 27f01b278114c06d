// Tier 3: every bad input gets one line on stderr, a documented exit code and
// no output file. Malformed inputs live in testdata/bad/ (see its README;
// scripts/make-bad-inputs.py regenerates them).
//
// The contract each failing run is held to (expect_clean_failure and
// OutputDir::expect_unchanged):
// - the exit code is the documented one: 2 usage (bad options or
//   combinations), 3 input (missing, unreadable or bad content), 4 output
//   (the output cannot be written);
// - stderr is exactly one line, "bumpkit: error: ...", naming the offending
//   file where there is one and a cause; stdout is empty;
// - the output folder is exactly as before the run: no output file, no
//   ".<name>.bumpkit-tmp-*" leftovers, and an output that existed before is
//   byte-identical afterwards.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

namespace fs = std::filesystem;
using bumpkit::test::run_bumpkit;
using bumpkit::test::RunResult;
using namespace bumpkit::test;

namespace {

// --- files -----------------------------------------------------------------

/// A file of the malformed-input corpus. Fails the test when it is missing, so
/// that a lost corpus file never passes as "no such file".
std::string bad(const std::string& name) {
    const std::string path = bumpkit::test::testdata("bad/" + name);
    EXPECT_TRUE(fs::is_regular_file(path)) << "corpus file missing: " << path;
    return path;
}

const std::string& rgb_height_map() {  // 256x256 RGB8, no alpha
    static const std::string path = bumpkit::test::testdata("rock_formation_hm.png");
    return path;
}

/// A fresh output folder, the output path in it and the folder's contents
/// before the run.
struct OutputDir {
    std::string dir;
    std::string out;
    Snapshot before;

    explicit OutputDir(const std::string& name, const std::string& file = "n.png")
        : dir(bumpkit::test::temp_dir(name)), out(dir + "/" + file) {}

    /// Call after preparing the folder (e.g. an existing output), before the run.
    void take_snapshot() { before = snapshot(dir); }

    void expect_unchanged() const { EXPECT_EQ(changes(before, snapshot(dir)), "") << "in " << dir; }
};

// --- runs ------------------------------------------------------------------

/// Runs from-height IN -o OUT (plus extra arguments) in a fresh folder and
/// checks the whole contract.
void expect_input_refused(const std::string& test_name, const std::string& input, const Expected& e,
                          const Args& extra = {}) {
    SCOPED_TRACE(input);
    OutputDir d(test_name);
    d.take_snapshot();
    Args args{"from-height", input, "-o", d.out};
    args.insert(args.end(), extra.begin(), extra.end());
    expect_clean_failure(run_bumpkit(args), e);
    d.expect_unchanged();
}

/// expect_input_refused for several corpus files at once (exit 3, each named
/// on stderr with one of `causes`), each run in its own folder.
void expect_corpus_refused(const std::string& test_name, const std::vector<std::string>& names,
                           const std::vector<std::string>& causes) {
    std::vector<OutputDir> dirs;
    std::vector<std::string> inputs;
    std::vector<Args> runs;
    for (const auto& name : names) {
        inputs.push_back(bad(name));
        dirs.emplace_back(test_name + "_" + name);
        dirs.back().take_snapshot();
        runs.push_back({"from-height", inputs.back(), "-o", dirs.back().out});
    }
    const auto r = run_all(runs);
    for (std::size_t i = 0; i < names.size(); ++i) {
        SCOPED_TRACE(inputs[i]);
        expect_clean_failure(r[i], {{3}, {inputs[i]}, causes});
        dirs[i].expect_unchanged();
    }
}

/// Ignores SIGXFSZ (inherited across exec), so that a write past
/// RLIMIT_FSIZE fails with EFBIG instead of killing the writer.
class ScopedIgnoreSigxfsz {
public:
    ScopedIgnoreSigxfsz() {
        struct sigaction ignore {};
        ignore.sa_handler = SIG_IGN;
        ::sigemptyset(&ignore.sa_mask);
        ::sigaction(SIGXFSZ, &ignore, &saved_);
    }
    ~ScopedIgnoreSigxfsz() { ::sigaction(SIGXFSZ, &saved_, nullptr); }
    ScopedIgnoreSigxfsz(const ScopedIgnoreSigxfsz&) = delete;
    ScopedIgnoreSigxfsz& operator=(const ScopedIgnoreSigxfsz&) = delete;

private:
    struct sigaction saved_ {};
};

/// True when this process can create files in `dir` despite its mode (root,
/// CAP_DAC_OVERRIDE): permission bits then prove nothing.
bool can_write_into(const std::string& dir) {
    const std::string probe = dir + "/.probe";
    {
        std::ofstream f(probe);
        if (!f) return false;
    }
    std::error_code ec;
    fs::remove(probe, ec);
    return true;
}

/// An 8x8 one-channel float EXR height map with a NaN at (3, 2) and +Inf at
/// (6, 5); every other texel finite.
std::string write_nonfinite_exr(const std::string& dir) {
    using namespace bumpkit;
    const std::string path = dir + "/nonfinite.exr";
    PixelBuffer px(PixelType::f32, 8, 8, 1);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            px.row<float>(y)[x] = 0.05f * static_cast<float>(x + y);
    px.row<float>(2)[3] = std::numeric_limits<float>::quiet_NaN();
    px.row<float>(5)[6] = std::numeric_limits<float>::infinity();
    WriteOptions w;
    w.type = PixelType::f32;
    const Status s = write_image(path, px, w);
    EXPECT_TRUE(s.ok()) << s.message();
    return path;
}

}  // namespace

// --- the corpus itself -----------------------------------------------------

// Cheap structural checks that testdata/bad/ holds what its README says, so a
// regenerated or damaged corpus cannot make the tests below pass vacuously.
TEST(CliBadInput, CorpusFilesAreWhatTheReadmeSays) {
    const std::string png_sig("\x89PNG\r\n\x1a\n", 8);
    const char* pngs[] = {"truncated.png",    "bitflip_crc.png", "bitflip_idat.png",
                          "bitflip_zlib.png", "zero_width.png",  "huge_header.png"};
    for (const char* name : pngs) {
        const std::string data = read_bytes(bad(name));
        EXPECT_EQ(data.substr(0, 8), png_sig) << name;
        EXPECT_EQ(data.substr(12, 4), "IHDR") << name;
    }
    EXPECT_EQ(read_bytes(bad("signature_only.png")), png_sig);
    EXPECT_EQ(fs::file_size(bad("empty.png")), 0u);
    const std::string ihdr_zero = read_bytes(bad("zero_width.png")).substr(16, 4);
    EXPECT_EQ(ihdr_zero, std::string(4, '\0')) << "IHDR width must be 0";
    const std::string ihdr_huge = read_bytes(bad("huge_header.png")).substr(16, 8);
    EXPECT_EQ(ihdr_huge, std::string("\x00\x01\x86\xa0\x00\x01\x86\xa0", 8)) << "100000x100000";
    EXPECT_EQ(read_bytes(bad("truncated.tif")).substr(0, 4), std::string("II*\0", 4));
    EXPECT_EQ(read_bytes(bad("bitflip.tif")).substr(0, 4), std::string("II*\0", 4));
    EXPECT_EQ(read_bytes(bad("truncated.exr")).substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
    EXPECT_EQ(read_bytes(bad("bitflip.exr")).substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
    EXPECT_EQ(read_bytes(bad("text.png")).substr(0, 4), "This");
    for (const auto& e : fs::directory_iterator(bumpkit::test::testdata("bad"))) {
        if (e.path().extension() == ".md") continue;
        EXPECT_LE(e.file_size(), 4096u) << e.path() << ": corpus files stay tiny";
    }
}

// --- input errors (exit 3) -------------------------------------------------

TEST(CliBadInput, MissingFileIsInputError) {
    const std::string dir = bumpkit::test::temp_dir("bad_missing_input");
    expect_input_refused(
        "bad_missing", dir + "/does-not-exist.png",
        {{3}, {"does-not-exist.png"}, {"no such file", "not found", "does not exist", "missing"}});
}

TEST(CliBadInput, DirectoryOrDeviceAsInputIsInputError) {
    const std::string dir = bumpkit::test::temp_dir("bad_dir_input") + "/height.png";
    fs::create_directory(dir);
    OutputDir d1("bad_dir"), d2("bad_devnull");
    d1.take_snapshot();
    d2.take_snapshot();
    const auto r =
        run_all({{"from-height", dir, "-o", d1.out}, {"from-height", "/dev/null", "-o", d2.out}});
    expect_clean_failure(r[0], {{3}, {dir}, {"directory"}});
    expect_clean_failure(r[1],
                         {{3}, {"/dev/null"}, {"not a regular file", "not an image", "device"}});
    d1.expect_unchanged();
    d2.expect_unchanged();
}

TEST(CliBadInput, UnreadableFileIsInputError) {
    const std::string dir = bumpkit::test::temp_dir("bad_unreadable_input");
    const std::string in = dir + "/locked.png";
    fs::copy_file(rgb_height_map(), in);
    fs::permissions(in, fs::perms::none);
    if (std::ifstream(in).good()) {
        fs::permissions(in, fs::perms::owner_all);
        GTEST_SKIP() << "running with privileges that ignore file modes (root?): mode 0000 "
                        "does not stop this process reading";
    }
    expect_input_refused("bad_unreadable", in,
                         {{3}, {in}, {"permission", "denied", "cannot open", "could not open"}});
    fs::permissions(in, fs::perms::owner_all);
}

TEST(CliBadInput, ZeroByteFileIsInputError) {
    const std::string in = bad("empty.png");
    expect_input_refused("bad_empty", in, {{3}, {in}, {"empty", "0 bytes"}});
}

TEST(CliBadInput, TruncatedPngIsInputError) {
    expect_corpus_refused("bad_truncated_png", {"truncated.png", "signature_only.png"},
                          {"truncated", "end of file", "corrupt"});
}

TEST(CliBadInput, TextFileNamedPngIsInputError) {
    const std::string in = bad("text.png");
    expect_input_refused("bad_text_png", in,
                         {{3}, {in}, {"not a png", "not a readable image", "not an image"}});
}

TEST(CliBadInput, BitFlippedPngIsInputError) {
    expect_corpus_refused("bad_bitflip_png",
                          {"bitflip_crc.png", "bitflip_idat.png", "bitflip_zlib.png"},
                          {"corrupt", "crc", "truncated"});
}

TEST(CliBadInput, ZeroWidthPngIsInputError) {
    const std::string in = bad("zero_width.png");
    expect_input_refused("bad_zero_width", in,
                         {{3}, {in}, {"ihdr", "width", "no pixels", "0x32", "header"}});
}

TEST(CliBadInput, ImageLargerThanMaxPixelsIsInputError) {
    const std::string in = rgb_height_map();
    expect_input_refused("bad_max_pixels", in, {{3}, {in, "256x256", "--max-pixels"}, {}},
                         {"--max-pixels", "100"});
}

// The header claims 10^10 texels (40 GB as floats): refused from the header,
// before any pixel memory exists, so quickly. The run's address space is
// capped at 4 GiB, so an attempt to allocate would show as "out of memory".
// With the limit raised past the image (--max-pixels 2^40) the allocation
// itself must then fail cleanly: exit 3, one line, no crash or hang.
TEST(CliBadInput, HugeHeaderIsRefusedFromTheHeaderQuickly) {
    const std::string in = bad("huge_header.png");
    OutputDir d1("bad_huge_header"), d2("bad_huge_raised");
    d1.take_snapshot();
    d2.take_snapshot();
    std::vector<RunResult> r;
    const auto start = std::chrono::steady_clock::now();
    {
        // Under ASan the shadow memory alone exceeds any address-space limit.
        const bool limit = !under_address_sanitizer();
        ScopedLimit as(RLIMIT_AS, limit ? rlim_t{4} << 30 : RLIM_INFINITY);
        ASSERT_TRUE(!limit || as.ok());
        r = run_all({{"from-height", in, "-o", d1.out},
                     {"from-height", in, "-o", d2.out, "--max-pixels", "1099511627776"}});
    }
    const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
    expect_clean_failure(r[0], {{3}, {in, "100000x100000", "--max-pixels"}, {}});
    expect_clean_failure(r[1], {{3}, {in}, {"memory", "truncated", "corrupt", "too large"}});
    EXPECT_LT(took.count(), 5.0) << "seconds; the header alone decides";
    d1.expect_unchanged();
    d2.expect_unchanged();
}

TEST(CliBadInput, TruncatedTgaIsInputError) {
    expect_corpus_refused("bad_truncated_tga", {"truncated.tga", "truncated_rle.tga"},
                          {"truncated", "end of file", "corrupt"});
}

TEST(CliBadInput, TruncatedTiffIsInputError) {
    const std::string in = bad("truncated.tif");
    expect_input_refused("bad_truncated_tif", in,
                         {{3}, {in}, {"truncated", "end of file", "corrupt", "read error"}});
}

TEST(CliBadInput, BitFlippedTiffIsInputError) {
    const std::string in = bad("bitflip.tif");
    expect_input_refused("bad_bitflip_tif", in, {{3}, {in}, {"corrupt", "decod", "invalid"}});
}

TEST(CliBadInput, TruncatedOrBitFlippedExrIsInputError) {
    expect_corpus_refused("bad_exr", {"truncated.exr", "bitflip.exr"},
                          {"truncated", "end of file", "corrupt", "decompression"});
}

// NaN/Inf heights: an input error by default; --nan-as VALUE replaces them;
// a non-finite --nan-as is a usage error.
TEST(CliBadInput, NonFiniteExrHeightsAreInputErrorUnlessNanAs) {
    const std::string src = bumpkit::test::temp_dir("bad_nan_src");
    const std::string in = write_nonfinite_exr(src);
    OutputDir refused("bad_nan_refused", "n.exr");
    OutputDir replaced("bad_nan_replaced", "n.exr");
    refused.take_snapshot();
    const auto r = run_all({{"from-height", in, "-o", refused.out},
                            {"from-height", in, "-o", replaced.out, "--nan-as", "0"},
                            {"from-height", in, "-o", refused.out, "--nan-as", "nan"}});
    expect_clean_failure(r[0], {{3}, {in, "--nan-as"}, {"nan"}});
    expect_clean_failure(r[2], {{2}, {"--nan-as"}, {"finite", "number"}});
    refused.expect_unchanged();

    EXPECT_EQ(r[1].exit_code, 0) << r[1].err;
    EXPECT_EQ(r[1].err, "");
    auto img = bumpkit::read_image(replaced.out);
    ASSERT_TRUE(img.ok()) << img.status().message();
    const bumpkit::Image& px = img.value().pixels;
    EXPECT_EQ(px.width(), 8);
    EXPECT_EQ(px.height(), 8);
    long nonfinite = 0;
    for (std::size_t i = 0; i < px.sample_count(); ++i)
        nonfinite += std::isfinite(px.data()[i]) ? 0 : 1;
    EXPECT_EQ(nonfinite, 0) << "NaN/Inf samples in the --nan-as output";
    EXPECT_EQ(snapshot(replaced.dir).size(), 1u) << "only the output, no temp files";
}

// --- output errors (exit 4) ------------------------------------------------

TEST(CliBadInput, MissingOutputFolderIsOutputError) {
    OutputDir d("bad_out_missing_dir");
    d.take_snapshot();
    const std::string out = d.dir + "/no-such-folder/n.png";
    expect_clean_failure(run_bumpkit({"from-height", rgb_height_map(), "-o", out}),
                         {{4}, {out}, {"folder", "directory", "no such"}});
    d.expect_unchanged();
    EXPECT_FALSE(fs::exists(d.dir + "/no-such-folder"));
}

TEST(CliBadInput, ReadOnlyOutputFolderIsOutputError) {
    OutputDir d("bad_out_readonly");
    const std::string ro = d.dir + "/ro";
    fs::create_directory(ro);
    fs::permissions(ro, fs::perms(0555));
    if (can_write_into(ro)) {
        fs::permissions(ro, fs::perms(0755));
        GTEST_SKIP() << "running with privileges that ignore folder modes (root?): a 0555 "
                        "folder does not stop this process writing";
    }
    const Snapshot before = snapshot(ro);
    const std::string out = ro + "/n.png";
    expect_clean_failure(
        run_bumpkit({"from-height", rgb_height_map(), "-o", out}),
        {{4}, {out}, {"permission", "denied", "read-only", "cannot", "could not"}});
    EXPECT_EQ(changes(before, snapshot(ro)), "");
    fs::permissions(ro, fs::perms(0755));
}

// Outputs that cannot be created: the path is a folder; its parent is a file;
// its folder is one where even root cannot create files (procfs), so the
// failure comes from opening the temporary file, not from a check beforehand.
TEST(CliBadInput, UncreatableOutputIsOutputError) {
    OutputDir d("bad_out_is_dir");
    fs::create_directory(d.out);  // n.png is a folder
    write_bytes(d.dir + "/plain", "not a folder\n");
    d.take_snapshot();
    const std::string under_file = d.dir + "/plain/n.png";
    const std::string in_proc = "/proc/bumpkit-test-n.png";
    const auto r = run_all({{"from-height", rgb_height_map(), "-o", d.out},
                            {"from-height", rgb_height_map(), "-o", under_file},
                            {"from-height", rgb_height_map(), "-o", in_proc}});
    expect_clean_failure(r[0], {{4}, {d.out}, {"directory", "folder"}});
    expect_clean_failure(r[1], {{4}, {under_file}, {"directory", "folder", "not a"}});
    expect_clean_failure(
        r[2], {{4}, {in_proc}, {"could not", "cannot", "permission", "denied", "read-only"}});
    EXPECT_FALSE(fs::exists(in_proc));
    d.expect_unchanged();
}

// The write itself fails part way (file size limit, as a full disk would):
// exit 4, no partial output, no temp file, the previous output untouched.
TEST(CliBadInput, WriteFailingMidFileLeavesNoPartialOutput) {
    struct Case {
        std::string ext;
        Args extra;
    };
    const std::vector<Case> cases = {
        {"png", {}}, {"tif", {}}, {"tga", {}}, {"jpg", {}}, {"exr", {"--depth", "float"}}};
    std::vector<OutputDir> dirs;
    std::vector<Args> runs;
    for (const Case& c : cases) {
        dirs.emplace_back("bad_write_fails_" + c.ext, "n." + c.ext);
        write_bytes(dirs.back().out, "previous output, must survive\n");
        dirs.back().take_snapshot();
        Args a{"from-height", rgb_height_map(), "-o", dirs.back().out};
        a.insert(a.end(), c.extra.begin(), c.extra.end());
        runs.push_back(a);
    }
    std::vector<RunResult> r;
    {
        ScopedIgnoreSigxfsz ignore;
        ScopedLimit fsize(RLIMIT_FSIZE, 4096);  // every output is far larger
        ASSERT_TRUE(fsize.ok());
        r = run_all(runs);
    }
    for (std::size_t i = 0; i < cases.size(); ++i) {
        SCOPED_TRACE("output ." + cases[i].ext);
        expect_clean_failure(r[i], {{4}, {dirs[i].out}, {}});
        dirs[i].expect_unchanged();
    }
}

// An output naming the input (the same path, a hard link, a symlink) is
// refused before anything is read or written; the input is untouched.
TEST(CliBadInput, OutputEqualToInputIsRefused) {
    OutputDir d("bad_out_is_in", "height.png");
    fs::copy_file(rgb_height_map(), d.out);
    fs::create_hard_link(d.out, d.dir + "/hardlink.png");
    fs::create_symlink("height.png", d.dir + "/symlink.png");
    d.take_snapshot();
    const std::vector<std::string> outs = {d.out, d.dir + "/hardlink.png", d.dir + "/symlink.png"};
    std::vector<Args> runs;
    for (const auto& o : outs)
        runs.push_back({"from-height", d.out, "-o", o});
    const auto r = run_all(runs);
    for (std::size_t i = 0; i < outs.size(); ++i) {
        SCOPED_TRACE("-o " + outs[i]);
        // Documented in the README: an output that is an input is an output error.
        expect_clean_failure(r[i], {{4}, {}, {"overwrite", "same file", "is the input"}});
        EXPECT_TRUE(contains(r[i].err, outs[i]) || contains(r[i].err, d.out)) << r[i].err;
    }
    d.expect_unchanged();
}

// An output that exists before a failed run is byte-identical afterwards:
// a bad file, bad content (NaN), and a usage error found only after reading.
TEST(CliBadInput, ExistingOutputSurvivesFailedRuns) {
    const std::string src = bumpkit::test::temp_dir("bad_survive_src");
    const std::string nan_exr = write_nonfinite_exr(src);
    struct Case {
        std::string name;
        Args args;  // after "-o OUT"
        std::string input;
        int exit_code;
    };
    const std::vector<Case> cases = {
        {"truncated", {}, bad("truncated.tga"), 3},
        {"nan", {}, nan_exr, 3},
        {"channel_a", {"--channel", "a"}, rgb_height_map(), 2},
    };
    std::vector<OutputDir> dirs;
    std::vector<Args> runs;
    for (const Case& c : cases) {
        dirs.emplace_back("bad_survive_" + c.name);
        fs::copy_file(bumpkit::test::testdata("wooden_planks_nm.png"), dirs.back().out);
        dirs.back().take_snapshot();
        Args a{"from-height", c.input, "-o", dirs.back().out};
        a.insert(a.end(), c.args.begin(), c.args.end());
        runs.push_back(a);
    }
    const auto r = run_all(runs);
    for (std::size_t i = 0; i < cases.size(); ++i) {
        SCOPED_TRACE(cases[i].name);
        expect_clean_failure(r[i], {{cases[i].exit_code}, {}, {}});
        dirs[i].expect_unchanged();
    }
}

// --- usage errors (exit 2) -------------------------------------------------

TEST(CliBadInput, UnknownOptionOrMissingOperandIsUsageError) {
    OutputDir d("bad_unknown_option");
    d.take_snapshot();
    const auto r = run_all({{"from-height", rgb_height_map(), "-o", d.out, "--no-such-option"},
                            {"from-height", rgb_height_map()}});
    expect_clean_failure(r[0], {{2}, {"--no-such-option"}, {}});
    expect_clean_failure(r[1], {{2}, {"--output"}, {"required"}});
    d.expect_unchanged();
}

TEST(CliBadInput, StrengthOutOfRangeIsUsageError) {
    OutputDir d("bad_strength");
    d.take_snapshot();
    const std::string in = rgb_height_map();
    const auto r = run_all({{"from-height", in, "-o", d.out, "--strength", "-1"},
                            {"from-height", in, "-o", d.out, "--strength", "1e9"},
                            {"from-height", in, "-o", d.out, "--texel-strength", "-1"}});
    expect_clean_failure(r[0], {{2}, {"--strength", "-1"}, {"range"}});
    expect_clean_failure(r[1], {{2}, {"--strength", "1e9"}, {"range"}});
    expect_clean_failure(r[2], {{2}, {"--texel-strength", "-1"}, {"range"}});
    d.expect_unchanged();
}

TEST(CliBadInput, ThreadsOutOfRangeIsUsageError) {
    OutputDir d("bad_threads");
    d.take_snapshot();
    const std::string in = rgb_height_map();
    const auto r = run_all({{"from-height", in, "-o", d.out, "--threads", "-1"},
                            {"from-height", in, "-o", d.out, "--threads", "100000"}});
    expect_clean_failure(r[0], {{2}, {"--threads", "-1"}, {"range"}});
    expect_clean_failure(r[1], {{2}, {"--threads", "100000"}, {"range"}});
    d.expect_unchanged();
}

TEST(CliBadInput, StrengthWithTexelStrengthIsUsageError) {
    expect_input_refused("bad_strength_both", rgb_height_map(),
                         {{2}, {"--strength", "--texel-strength"}, {}},
                         {"--strength", "0.1", "--texel-strength", "2"});
}

TEST(CliBadInput, UnknownEnumValuesAreUsageErrors) {
    const std::vector<std::string> options = {"--kernel", "--edge", "--y", "--channel", "--depth"};
    OutputDir d("bad_enums");
    d.take_snapshot();
    std::vector<Args> runs;
    for (const auto& o : options)
        runs.push_back({"from-height", rgb_height_map(), "-o", d.out, o, "bogus"});
    const auto r = run_all(runs);
    for (std::size_t i = 0; i < options.size(); ++i) {
        SCOPED_TRACE(options[i]);
        expect_clean_failure(r[i], {{2}, {options[i], "bogus"}, {}});
    }
    d.expect_unchanged();
}

TEST(CliBadInput, HalfDepthToPngIsUsageError) {
    OutputDir d("bad_depth_png");
    d.take_snapshot();
    expect_clean_failure(
        run_bumpkit({"from-height", rgb_height_map(), "-o", d.out, "--depth", "half"}),
        {{2}, {d.out, "--depth", "half"}, {}});
    d.expect_unchanged();
}

TEST(CliBadInput, UnsupportedOutputExtensionIsUsageError) {
    OutputDir d("bad_out_ext");
    d.take_snapshot();
    const std::string xyz = d.dir + "/n.xyz";
    const std::string none = d.dir + "/normals";
    const auto r = run_all({{"from-height", rgb_height_map(), "-o", xyz},
                            {"from-height", rgb_height_map(), "-o", none}});
    expect_clean_failure(r[0], {{2}, {xyz}, {"unsupported", "format"}});
    expect_clean_failure(r[1], {{2}, {none}, {"unsupported", "format"}});
    d.expect_unchanged();
}

// --channel a needs an alpha channel; --keep-alpha keeps one when present
// (an RGB input gets an RGB output and a line that says so, whole-image and
// streamed alike: issue 17, item 8).
TEST(CliBadInput, AlphaChannelOnImageWithoutAlphaIsAUsageError) {
    OutputDir d("bad_no_alpha");
    d.take_snapshot();
    const std::string in = rgb_height_map();
    const auto r = run_bumpkit({"from-height", in, "-o", d.out, "--channel", "a"});
    expect_clean_failure(r, {{2}, {in, "--channel a", "alpha"}, {}});
    d.expect_unchanged();
    const std::string gray = d.dir + "/gray.png";  // a PNG the row decoder streams
    ASSERT_EQ(run_bumpkit({"synth", "--size", "64", "-o", gray, "-q"}).exit_code, 0);
    for (const std::string stream : {"off", "on"}) {
        const std::string out = d.dir + "/kept_" + stream + ".png";
        const auto k =
            run_bumpkit({"from-height", gray, "-o", out, "--keep-alpha", "--stream", stream});
        ASSERT_EQ(k.exit_code, 0) << k.err;
        EXPECT_NE(k.out.find("has no alpha channel: --keep-alpha kept none"), std::string::npos)
            << k.out;
        auto info = bumpkit::read_image_info(out);
        ASSERT_TRUE(info) << info.status().message();
        EXPECT_EQ(info.value().channels, 3);
    }
}

// Denormal heights (and normals) are finite data: converted, never NaN,
// and every subcommand that reads them either succeeds or refuses cleanly.
TEST(CliBadInput, DenormalExrDataIsFiniteData) {
    using namespace bumpkit;
    const std::string dir = bumpkit::test::temp_dir("bad_denormal");
    PixelBuffer h(PixelType::f32, 8, 8, 1), n(PixelType::f32, 8, 8, 3);
    const float tiny = std::numeric_limits<float>::denorm_min();
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            h.row<float>(y)[x] = tiny * static_cast<float>(x * 8 + y);
            float* p = n.row<float>(y) + 3 * x;
            p[0] = tiny * static_cast<float>(x);
            p[1] = -tiny;
            p[2] = (x + y) % 2 ? tiny : 1.0f;  // some normals are denormal-length
        }
    WriteOptions w;
    w.type = PixelType::f32;
    ASSERT_TRUE(write_image(dir + "/h.exr", h, w).ok());
    ASSERT_TRUE(write_image(dir + "/n.exr", n, w).ok());
    const auto r = run_all({{"from-height", dir + "/h.exr", "-o", dir + "/a.exr"},
                            {"shade", dir + "/n.exr", "-o", dir + "/b.exr", "--depth", "float"},
                            {"polar", dir + "/n.exr", "--bits", "float", "-o", dir + "/c.exr"},
                            {"validate", dir + "/n.exr"}});
    for (std::size_t i = 0; i < 3; ++i) {
        ASSERT_EQ(r[i].exit_code, 0) << r[i].err;
        auto img = read_image(dir + "/" + std::string(1, static_cast<char>('a' + i)) + ".exr");
        ASSERT_TRUE(img.ok()) << img.status().message();
        const Image& px = img.value().pixels;
        for (std::size_t k = 0; k < px.sample_count(); ++k)
            ASSERT_TRUE(std::isfinite(px.data()[k])) << "output " << i << " sample " << k;
    }
    EXPECT_EQ(r[3].exit_code, 0) << r[3].err;
    // Denormal-length normals are zero for validate (below 1e-6): half of them.
    EXPECT_NE(r[3].out.find("32 zero"), std::string::npos) << r[3].out;
}
