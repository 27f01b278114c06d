// Tier 3: reading what encode ships. ASTC 4x4/5x5/6x6 KTX2 files and BC5
// DDS/KTX2 files read back through the codec rows: every MIP level, compare
// against the source reports the compression's angular error, validate
// knows the maps are two-channel (Z rebuilt); 1 and 2 threads write the
// same bytes; truncated and corrupt files fail cleanly (contract.hpp).
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

// A 64x64 normal map from a smooth noise height field.
const std::string& source() {
    static const std::string path = [] {
        const std::string p = temp_dir("astc_input") + "/n.png";
        const auto r =
            run_bumpkit({"synth", "--pattern", "noise", "--width", "64", "--height", "64", "then",
                         "from-height", "--strength", "0.3", "-o", p, "-q"});
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return p;
    }();
    return path;
}

struct Angles {
    double max = -1, mean = -1, p99 = -1;
};

// compare's first line: "... (normals): max M deg, mean A, rms R, p99 P over N texels".
Angles parse_compare(const std::string& out) {
    static const std::regex re(R"(max (\S+) deg, mean (\S+), rms \S+, p99 (\S+) over)");
    std::smatch m;
    Angles a;
    if (std::regex_search(out, m, re)) {
        a.max = std::stod(m[1]);
        a.mean = std::stod(m[2]);
        a.p99 = std::stod(m[3]);
    }
    return a;
}

}  // namespace

TEST(CliAstc, EachBlockSizeReadsBackAndComparesWithinItsError) {
    const std::string dir = temp_dir("astc_blocks");
    // Measured on this map (mean, p99, max in degrees): 4x4 0.55/1.69/2.41,
    // 5x5 0.97/2.75/4.37, 6x6 1.37/3.65/5.38; BC5 (default) 0.72/1.88/2.82.
    // Bounds: about 1.3 times those, so a wrong swizzle, a lost channel or a
    // weaker encoder fails.
    struct Case {
        const char* format;
        const char* file;
        double mean, p99, max;
    };
    const Case cases[] = {{"astc4x4", "/a4.ktx2", 0.75, 2.3, 3.3},
                          {"astc5x5", "/a5.ktx2", 1.3, 3.6, 5.7},
                          {"astc6x6", "/a6.ktx2", 1.8, 4.8, 7.0},
                          {"bc5", "/b.ktx2", 0.95, 2.5, 3.7},
                          {"bc5", "/b.dds", 0.95, 2.5, 3.7}};
    std::vector<Args> encodes;
    for (const Case& c : cases)
        encodes.push_back({"encode", source(), "-o", dir + c.file, "--format", c.format});
    for (const auto& r : run_all(encodes))
        ASSERT_EQ(r.exit_code, 0) << r.err;
    std::vector<Args> reads;
    for (const Case& c : cases) {
        reads.push_back({"compare", source(), dir + c.file});
        reads.push_back({"validate", dir + c.file});
    }
    const auto r = run_all(reads);
    for (std::size_t i = 0; i < std::size(cases); ++i) {
        const Case& c = cases[i];
        const RunResult& cmp = r[2 * i];
        const RunResult& val = r[2 * i + 1];
        ASSERT_EQ(cmp.exit_code, 0) << c.file << ": " << cmp.err;
        const Angles a = parse_compare(cmp.out);
        EXPECT_GT(a.mean, 0.0) << c.file << ": lossless? " << cmp.out;
        EXPECT_LT(a.mean, c.mean) << c.file << ": " << cmp.out;
        EXPECT_LT(a.p99, c.p99) << c.file << ": " << cmp.out;
        EXPECT_LT(a.max, c.max) << c.file << ": " << cmp.out;
        EXPECT_NE(cmp.out.find("Z rebuilt"), std::string::npos) << c.file << ": " << cmp.out;
        ASSERT_EQ(val.exit_code, 0) << c.file << ": " << val.err;
        EXPECT_NE(val.out.find("two-channel, 4096 texels: 0 zero, 0 NaN/Inf, 0 Z<0, 0 non-unit"),
                  std::string::npos)
            << c.file << ": " << val.out;
    }
    // Every level of the ASTC files: 64 down to 1, X and Y, the format named.
    for (const char* file : {"/a4.ktx2", "/a5.ktx2", "/a6.ktx2"}) {
        auto levels = bumpkit::read_image_subimages(dir + file);
        ASSERT_TRUE(levels.ok()) << file << ": " << levels.status().message();
        ASSERT_EQ(levels.value().size(), 7u) << file;
        for (std::size_t k = 0; k < 7; ++k) {
            EXPECT_EQ(levels.value()[k].info.width, 64 >> k) << file << k;
            EXPECT_EQ(levels.value()[k].pixels.channels(), 2) << file << k;
        }
        EXPECT_EQ(levels.value()[0].info.attribute("bumpkit:texture_format"),
                  std::string("astc") + (file + 2)[0] + "x" + (file + 2)[0])
            << file;
    }
    // Bytes per texel: 16-byte blocks of 4x4, 5x5, 6x6 (64x64 needs 256, 169, 121).
    EXPECT_LT(fs::file_size(dir + "/a6.ktx2"), fs::file_size(dir + "/a5.ktx2"));
    EXPECT_LT(fs::file_size(dir + "/a5.ktx2"), fs::file_size(dir + "/a4.ktx2"));
}

TEST(CliAstc, OneAndTwoThreadsWriteTheSameFile) {
    const std::string dir = temp_dir("astc_threads");
    // 256x256: enough blocks in the top levels for two threads.
    const std::string big = dir + "/big.png";
    const auto made = run_bumpkit({"synth", "--pattern", "noise", "--width", "256", "--height",
                                   "256", "then", "from-height", "-o", big, "-q"});
    ASSERT_EQ(made.exit_code, 0) << made.err;
    std::vector<Args> runs;
    for (const char* f : {"astc4x4", "astc6x6"})
        for (const char* t : {"1", "2"})
            runs.push_back({"encode", big, "-o", dir + "/" + f + "_" + t + ".ktx2", "--format", f,
                            "--quality", "fast", "--threads", t});
    for (const auto& r : run_all(runs))
        ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"astc4x4", "astc6x6"}) {
        const std::string one = read_bytes(dir + "/" + f + "_1.ktx2");
        EXPECT_FALSE(one.empty());
        EXPECT_TRUE(one == read_bytes(dir + "/" + f + "_2.ktx2")) << f;
    }
}

TEST(CliAstc, TruncatedAndCorruptFilesFailCleanly) {
    const std::string dir = temp_dir("astc_bad");
    const std::string good = dir + "/good.ktx2";
    const auto made = run_bumpkit({"encode", source(), "-o", good, "--format", "astc4x4", "-q"});
    ASSERT_EQ(made.exit_code, 0) << made.err;
    const std::string bytes = read_bytes(good);
    ASSERT_GT(bytes.size(), 4096u);
    // Cut inside the level data; blocks of all ones (a reserved block mode)
    // over the whole of level 0 (stored last); an unknown VkFormat.
    write_bytes(dir + "/cut.ktx2", bytes.substr(0, bytes.size() - 100));
    std::string corrupt = bytes;
    std::fill(corrupt.end() - 4096, corrupt.end(), '\xff');
    write_bytes(dir + "/blocks.ktx2", corrupt);
    std::string vk = bytes;
    vk[12] = '\x9e';  // 158: ASTC_4x4_SRGB_BLOCK, which bumpkit does not write
    write_bytes(dir + "/srgb.ktx2", vk);
    fs::remove(good);
    const Snapshot before = snapshot(dir);
    const auto r = run_all({
        {"validate", dir + "/cut.ktx2"},
        {"compare", source(), dir + "/cut.ktx2"},
        {"validate", dir + "/blocks.ktx2"},
        {"compare", source(), dir + "/blocks.ktx2"},
        {"convert", dir + "/blocks.ktx2", "-o", dir + "/out.png"},
        {"validate", dir + "/srgb.ktx2"},
        {"encode", source(), "-o", dir + "/out.dds", "--format", "astc5x5"},
        {"encode", source(), "-o", dir + "/out.ktx2", "--format", "astc5x5", "--normal-aware"},
    });
    expect_clean_failure(r[0], {{3}, {"cut.ktx2"}, {"outside the file", "truncated"}});
    expect_clean_failure(r[1], {{3}, {"cut.ktx2"}, {"outside the file", "truncated"}});
    expect_clean_failure(r[2], {{3}, {"blocks.ktx2"}, {"invalid ASTC block"}});
    expect_clean_failure(r[3], {{3}, {"blocks.ktx2"}, {"invalid ASTC block"}});
    expect_clean_failure(r[4], {{3}, {"blocks.ktx2"}, {"invalid ASTC block"}});
    expect_clean_failure(r[5], {{3}, {"srgb.ktx2"}, {"VkFormat 158"}});
    expect_clean_failure(r[6], {{2}, {"out.dds", "astc5x5", ".ktx2"}, {}});
    expect_clean_failure(r[7], {{2}, {"--normal-aware"}, {}});
    EXPECT_EQ(changes(before, snapshot(dir)), "");
}
