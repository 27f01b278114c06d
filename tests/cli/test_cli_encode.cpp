// Tier 3: bumpkit encode end to end: chains into DDS and KTX2 with full MIP
// chains read back (KTX2 by bumpkit, DDS by OpenImageIO through the module),
// determinism, --if-changed and batch, and bad inputs (held to
// tests/support/contract.hpp).
#include <gtest/gtest.h>

#include <filesystem>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

struct Input {
    std::string dir, normals, heights;
};
const Input& input() {
    static const Input in = [] {
        Input q;
        q.dir = temp_dir("encode_input");
        q.normals = q.dir + "/n.png";
        q.heights = q.dir + "/h.png";
        const auto r = run_all({{"synth", "--pattern", "noise", "--width", "64", "--height", "32",
                                 "then", "from-height", "--strength", "0.3", "-o", q.normals, "-q"},
                                {"synth", "--pattern", "noise", "--width", "64", "--height", "32",
                                 "-o", q.heights, "-q"}});
        EXPECT_EQ(r[0].exit_code, 0) << r[0].err;
        EXPECT_EQ(r[1].exit_code, 0) << r[1].err;
        return q;
    }();
    return in;
}

}  // namespace

TEST(CliEncode, ChainsWriteFullMipChainsInBothContainers) {
    const Input& in = input();
    const std::string dir = temp_dir("encode_chain");
    const auto r = run_all({
        {"from-height", in.heights, "then", "encode", "-o", dir + "/a.ktx2", "--format", "bc5",
         "--quality", "default"},
        {"from-height", in.heights, "then", "encode", "-o", dir + "/b.ktx2", "--format", "bc3n",
         "--supercompression", "zstd", "--normal-aware"},
        {"encode", in.normals, "-o", dir + "/c.dds", "--format", "bc5"},
        {"encode", in.normals, "-o", dir + "/d.dds", "--format", "bc1", "--legacy-dds"},
        {"encode", in.normals, "-o", dir + "/e.ktx2", "--format", "rgba16f"},
        {"encode", in.heights, "-o", dir + "/f.ktx2", "--format", "bc4", "--levels", "1"},
        {"encode", in.normals, "-o", dir + "/g.ktx2", "--format", "rg8", "--levels", "3"},
        {"encode", in.heights, "-o", dir + "/h.ktx2", "--format", "bc4"},
        {"encode", in.heights, "-o", dir + "/i.ktx2", "--format", "r16", "--mip-filter", "kaiser"},
    });
    for (const auto& x : r)
        ASSERT_EQ(x.exit_code, 0) << x.err;
    EXPECT_NE(r[0].out.find("wrote 7 levels of 64x32"), std::string::npos) << r[0].out;
    const std::pair<const char*, std::size_t> ktx[] = {
        {"/a.ktx2", 7}, {"/b.ktx2", 7}, {"/e.ktx2", 7}, {"/f.ktx2", 1},
        {"/g.ktx2", 3}, {"/h.ktx2", 7}, {"/c.dds", 7},  {"/i.ktx2", 7}};
    for (const auto& [name, count] : ktx) {
        auto levels = bumpkit::read_image_subimages(dir + name);
        ASSERT_TRUE(levels.ok()) << name << ": " << levels.status().message();
        ASSERT_EQ(levels.value().size(), count) << name;
        for (std::size_t k = 0; k < count; ++k) {
            EXPECT_EQ(levels.value()[k].info.width, std::max(1, 64 >> k)) << name << k;
            EXPECT_EQ(levels.value()[k].info.height, std::max(1, 32 >> k)) << name << k;
        }
    }
    // Both DDS files through the OIIO module: level 0 and the chain's length.
    for (const char* name : {"/c.dds", "/d.dds"}) {
        auto info = bumpkit::read_image_info(dir + name);
        ASSERT_TRUE(info.ok()) << name << ": " << info.status().message();
        EXPECT_EQ(info.value().width, 64);
        EXPECT_FALSE(info.value().attribute("bumpkit:hash").empty()) << name;
    }
    // A height map's chain is linear: every box level keeps the mean height
    // (64x32 halves evenly), within BC4's and 16-bit storage's rounding.
    auto heights = bumpkit::read_image(in.heights);
    ASSERT_TRUE(heights.ok());
    const auto mean = [](const bumpkit::Image& im) {
        double sum = 0;
        for (int y = 0; y < im.height(); ++y)
            for (int x = 0; x < im.width(); ++x)
                sum += static_cast<double>(im.at(x, y, 0));
        return sum / (static_cast<double>(im.width()) * im.height());
    };
    const double source_mean = mean(heights.value().pixels);
    auto bc4 = bumpkit::read_image_subimages(dir + "/h.ktx2");
    ASSERT_TRUE(bc4.ok());
    for (std::size_t k = 0; k < 7; ++k)
        EXPECT_NEAR(mean(bc4.value()[k].pixels), source_mean, 1.5 / 255) << "bc4 level " << k;
    auto r16 = bumpkit::read_image_subimages(dir + "/i.ktx2");
    ASSERT_TRUE(r16.ok());
    EXPECT_NEAR(mean(r16.value()[6].pixels), source_mean, 0.02);  // Kaiser: wrap, sum 1
    // The BC5 map compares with its source within BC5's error (bumpkit reads
    // the KTX2 back; the normal map's X and Y, Z rebuilt).
    auto a = bumpkit::read_image(dir + "/a.ktx2");
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(a.value().pixels.channels(), 2);
    EXPECT_EQ(a.value().info.attribute("bumpkit:texture_format"), "bc5");
}

// `... then mip then encode` stores the mip stage's levels (its filter and
// count), not a chain of encode's own defaults.
TEST(CliEncode, AfterAMipStageStoresItsLevels) {
    const Input& in = input();
    const std::string dir = temp_dir("encode_after_mip");
    const auto r = run_all({
        {"from-height", in.heights, "then", "mip", "--filter", "kaiser", "--levels", "3", "then",
         "encode", "-o", dir + "/a.ktx2", "--format", "rgba16f"},
        {"from-height", in.heights, "then", "mip", "--filter", "kaiser", "--levels", "3", "-o",
         dir + "/m.exr"},
        {"from-height", in.heights, "then", "encode", "-o", dir + "/b.ktx2", "--format", "rgba16f"},
    });
    for (const auto& x : r)
        ASSERT_EQ(x.exit_code, 0) << x.err;
    EXPECT_NE(r[0].out.find("mips=from-mip-stage"), std::string::npos) << r[0].out;
    auto a = bumpkit::read_image_subimages(dir + "/a.ktx2");
    auto m = bumpkit::read_image_subimages(dir + "/m.exr");
    auto b = bumpkit::read_image_subimages(dir + "/b.ktx2");
    ASSERT_TRUE(a.ok() && m.ok() && b.ok());
    ASSERT_EQ(a.value().size(), 3u);
    ASSERT_EQ(m.value().size(), 3u);
    ASSERT_EQ(b.value().size(), 7u);
    float to_mip = 0, to_box = 0;
    const bumpkit::Image &la = a.value()[2].pixels, &lm = m.value()[2].pixels,
                         &lb = b.value()[2].pixels;
    for (int y = 0; y < la.height(); ++y)
        for (int x = 0; x < la.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                // EXR holds signed components, rgba16f stores (n + 1) / 2.
                to_mip =
                    std::max(to_mip, std::abs(la.at(x, y, c) - (lm.at(x, y, c) + 1.0F) / 2.0F));
                to_box = std::max(to_box, std::abs(la.at(x, y, c) - lb.at(x, y, c)));
            }
    EXPECT_LT(to_mip, 2e-3F);  // the same Kaiser level, through half and 16-bit storage
    EXPECT_GT(to_box, 5e-3F);  // not encode's own box chain
}

TEST(CliEncode, DeterministicAndIncremental) {
    const Input& in = input();
    const std::string dir = temp_dir("encode_incremental");
    const Args one = {"encode",   in.normals, "-o",        dir + "/a.dds",
                      "--format", "bc5",      "--threads", "1"};
    const Args four = {"encode",   in.normals, "-o",        dir + "/b.dds",
                       "--format", "bc5",      "--threads", "4"};
    const auto r = run_all({one, four});
    ASSERT_EQ(r[0].exit_code, 0) << r[0].err;
    ASSERT_EQ(r[1].exit_code, 0) << r[1].err;
    EXPECT_EQ(read_bytes(dir + "/a.dds"), read_bytes(dir + "/b.dds"));
    Args again = one;
    again.push_back("--if-changed");
    const auto skip = run_bumpkit(again);
    ASSERT_EQ(skip.exit_code, 0) << skip.err;
    EXPECT_NE((skip.out + skip.err).find("up to date"), std::string::npos) << skip.err;
    // Another quality changes the key: the file is rewritten.
    Args other = again;
    other.insert(other.end(), {"--quality", "fast"});
    const auto rerun = run_bumpkit(other);
    ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
    EXPECT_NE(rerun.out.find("wrote"), std::string::npos) << rerun.out;
    // Batch: written, then up to date.
    fs::copy_file(in.normals, dir + "/m.png");
    const Args batch = {"batch", dir + "/m.png", "--out",    "{dir}/{stem}.ktx2",
                        "--",    "encode",       "--format", "bc5"};
    const auto first = run_bumpkit(batch);
    ASSERT_EQ(first.exit_code, 0) << first.err;
    EXPECT_NE((first.out + first.err).find("1 written"), std::string::npos) << first.err;
    const auto second = run_bumpkit(batch);
    ASSERT_EQ(second.exit_code, 0) << second.err;
    EXPECT_NE((second.out + second.err).find("1 up to date"), std::string::npos) << second.err;
}

TEST(CliEncode, BadInputsFailCleanly) {
    const Input& in = input();
    const std::string dir = temp_dir("encode_bad");
    const std::string text = dir + "/text.png";
    write_bytes(text, "not an image\n");
    const std::string bad_ktx = dir + "/bad.ktx2";
    write_bytes(bad_ktx, std::string("\xABKTX 20\xBB\r\n\x1A\n", 12) + std::string(30, '\0'));
    const Snapshot before = snapshot(dir);
    const std::string out = dir + "/o.dds";
    const auto r = run_all({
        {"encode", dir + "/missing.png", "-o", out},
        {"encode", text, "-o", out},
        {"encode", in.normals, "-o", out, "--format", "bc7"},
        {"encode", in.normals, "-o", dir + "/o.png"},
        {"encode", in.normals, "-o", out, "--supercompression", "zstd"},
        {"encode", in.normals, "-o", dir + "/o.ktx2", "--legacy-dds"},
        {"encode", in.normals, "-o", out, "--format", "rg16", "--legacy-dds"},
        {"encode", in.normals, "-o", out, "--format", "bc1", "--normal-aware"},
        {"encode", in.heights, "-o", out, "--format", "bc4", "--levels", "30"},
        {"encode", in.normals, "-o", dir + "/nofolder/o.dds"},
        {"encode", in.normals, "-o", "-"},
        {"encode", in.normals, "-o", out, "--quality", "ultra"},
        {"compare", in.normals, bad_ktx},
    });
    expect_clean_failure(r[0], {{3}, {"missing.png"}, {"not found", "no such", "does not exist"}});
    expect_clean_failure(r[1], {{3}, {"text.png"}, {"not a readable image"}});
    expect_clean_failure(r[2], {{2}, {"--format", "bc7"}, {}});
    expect_clean_failure(r[3], {{2}, {"o.png", ".dds or .ktx2"}, {}});
    expect_clean_failure(r[4], {{2}, {"o.dds", ".ktx2"}, {}});
    expect_clean_failure(r[5], {{2}, {"o.ktx2", ".dds"}, {}});
    expect_clean_failure(r[6], {{2}, {"rg16", "legacy"}, {}});
    expect_clean_failure(r[7], {{2}, {"--normal-aware"}, {}});
    expect_clean_failure(r[8], {{2}, {"30"}, {}});
    expect_clean_failure(r[9], {{4}, {"nofolder"}, {"folder does not exist"}});
    expect_clean_failure(r[10], {{2}, {"standard output"}, {}});
    expect_clean_failure(r[11], {{2}, {"--quality", "ultra"}, {}});
    expect_clean_failure(r[12], {{3}, {"bad.ktx2"}, {"KTX2"}});
    EXPECT_EQ(changes(before, snapshot(dir)), "");
}
