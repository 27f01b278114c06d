// Tier 3: bumpkit mip end to end: both layouts read back level by level,
// chains, depth, the gloss chain, and bad inputs (held to
// tests/support/contract.hpp).
#include <gtest/gtest.h>

#include <filesystem>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

// A 16-bit 64x32 normal map of noise heights, made once.
struct Input {
    std::string dir, normals16;
};
const Input& input() {
    static const Input in = [] {
        Input q;
        q.dir = temp_dir("mip_input");
        q.normals16 = q.dir + "/n16.png";
        const auto r =
            run_bumpkit({"synth", "--pattern", "noise", "--width", "64", "--height", "32", "then",
                         "from-height", "--strength", "0.3", "-o", q.normals16, "-q"});
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return q;
    }();
    return in;
}

}  // namespace

TEST(CliMip, SubimageFileHoldsEveryLevel) {
    const Input& in = input();
    const std::string dir = temp_dir("mip_sub");
    const auto r = run_all({{"mip", in.normals16, "-o", dir + "/m.exr", "--json", dir + "/r.json"},
                            {"mip", in.normals16, "-o", dir + "/m.tif", "--filter", "kaiser"}});
    ASSERT_EQ(r[0].exit_code, 0) << r[0].err;
    ASSERT_EQ(r[1].exit_code, 0) << r[1].err;
    EXPECT_NE(r[0].out.find("level 6: 1x1"), std::string::npos) << r[0].out;
    for (const char* name : {"/m.exr", "/m.tif"}) {
        auto levels = bumpkit::read_image_subimages(dir + name);
        ASSERT_TRUE(levels.ok()) << levels.status().message();
        ASSERT_EQ(levels.value().size(), 7u) << name;  // 64x32 .. 1x1
        for (std::size_t k = 0; k < 7; ++k) {
            EXPECT_EQ(levels.value()[k].info.width, std::max(1, 64 >> k)) << name << k;
            EXPECT_EQ(levels.value()[k].info.height, std::max(1, 32 >> k)) << name << k;
            EXPECT_EQ(levels.value()[k].info.channels, 3);
        }
    }
    // The TIFF keeps 16 bits; EXR stores half (its closest to 16-bit unorm).
    auto tif = bumpkit::read_image_subimages(dir + "/m.tif");
    EXPECT_EQ(tif.value()[3].info.type, bumpkit::PixelType::u16);
    const std::string json = read_bytes(dir + "/r.json");
    EXPECT_NE(json.find("\"width\": 8, \"height\": 4"), std::string::npos) << json;
    EXPECT_NE(json.find("\"mean_length\""), std::string::npos) << json;
}

// .exr and .tif outputs are MIP-mapped files (levels of one image, as
// texture tools read them) unless asked for subimages; an OpenEXR MIP file
// holds the full chain, so a partial chain in auto layout becomes parts.
TEST(CliMip, ExrAndTiffOutputsAreMipMapped) {
    const Input& in = input();
    const std::string dir = temp_dir("mip_mapped");
    const auto r = run_all({
        {"mip", in.normals16, "-o", dir + "/a.exr"},
        {"mip", in.normals16, "-o", dir + "/b.tif", "--levels", "3"},
        {"mip", in.normals16, "-o", dir + "/c.exr", "--levels", "3"},
        {"mip", in.normals16, "-o", dir + "/d.exr", "--layout", "subimages"},
        {"mip", in.normals16, "-o", dir + "/e.exr", "--layout", "mipmap", "--levels", "3"},
        {"mip", in.normals16, "-o", dir + "/f.png", "--layout", "mipmap"},
    });
    for (int i = 0; i < 4; ++i)
        ASSERT_EQ(r[static_cast<std::size_t>(i)].exit_code, 0)
            << i << r[static_cast<std::size_t>(i)].err;
    EXPECT_NE(r[0].out.find("(MIP-mapped,"), std::string::npos) << r[0].out;
    EXPECT_NE(r[2].out.find("(subimages,"), std::string::npos) << r[2].out;
    const std::pair<const char*, int> mips[] = {
        {"/a.exr", 7}, {"/b.tif", 3}, {"/c.exr", 1}, {"/d.exr", 1}};
    for (const auto& [name, count] : mips) {
        auto info = bumpkit::read_image_info(dir + name);
        ASSERT_TRUE(info.ok()) << name;
        EXPECT_EQ(info.value().mip_levels, count) << name;
    }
    // Every layout holds the same levels.
    auto a = bumpkit::read_image_subimages(dir + "/a.exr");
    auto d = bumpkit::read_image_subimages(dir + "/d.exr");
    ASSERT_TRUE(a.ok() && d.ok());
    ASSERT_EQ(a.value().size(), 7u);
    ASSERT_EQ(d.value().size(), 7u);
    for (std::size_t k = 0; k < 7; ++k) {
        ASSERT_EQ(a.value()[k].pixels.width(), d.value()[k].pixels.width());
        EXPECT_EQ(a.value()[k].pixels.at(0, 0, 0), d.value()[k].pixels.at(0, 0, 0)) << k;
    }
    expect_clean_failure(r[4], {{2}, {"e.exr", "full chain"}, {}});
    expect_clean_failure(r[5], {{2}, {"f.png", "mipmap"}, {}});
}

TEST(CliMip, FilesLayoutWritesOneFilePerLevel) {
    const Input& in = input();
    const std::string dir = temp_dir("mip_files");
    const auto r = run_bumpkit({"mip", in.normals16, "-o", dir + "/n.png", "--levels", "3",
                                "--gloss", dir + "/g.png", "--length-in-alpha"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int k = 0; k < 3; ++k) {
        auto n = bumpkit::read_image(dir + "/n_mip" + std::to_string(k) + ".png");
        auto g = bumpkit::read_image(dir + "/g_mip" + std::to_string(k) + ".png");
        ASSERT_TRUE(n.ok() && g.ok()) << k;
        EXPECT_EQ(n.value().info.width, 64 >> k);
        EXPECT_EQ(n.value().info.channels, 4);  // |Na| in alpha
        EXPECT_EQ(n.value().info.type, bumpkit::PixelType::u16) << "16-bit stays 16-bit";
        EXPECT_EQ(g.value().info.channels, 1);
        // Gloss = Toksvig factor of the length stored in alpha (s = 32).
        const float len = n.value().pixels.view().row(1)[4 * 2 + 3];
        EXPECT_NEAR(g.value().pixels.view().row(1)[2], bumpkit::toksvig_factor(len, 32),
                    2.0 / 65535 * 32);
        if (k == 0) {
            EXPECT_EQ(len, 1.0f);
        }
    }
    EXPECT_FALSE(fs::exists(dir + "/n_mip3.png"));
    auto last = bumpkit::read_image(dir + "/n_mip2.png");
    double mean = 0;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 16; ++x)
            mean += double{last.value().pixels.view().row(y)[4 * x + 3]} / 128.0;
    EXPECT_LT(mean, 0.999) << "a noise map loses length when averaged";
    EXPECT_GT(mean, 0.5);
}

TEST(CliMip, LastStageOfAChain) {
    const std::string dir = temp_dir("mip_chain");
    const auto r =
        run_bumpkit({"synth", "--pattern", "bumps", "--size", "32", "then", "from-height", "then",
                     "mip", "-o", dir + "/n_mips.exr", "--filter", "kaiser", "--edge", "clamp"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto levels = bumpkit::read_image_subimages(dir + "/n_mips.exr");
    ASSERT_TRUE(levels.ok());
    EXPECT_EQ(levels.value().size(), 6u);
    EXPECT_NE(
        levels.value()[0].info.attribute("bumpkit:chain").find("mip --edge clamp --filter kaiser"),
        std::string::npos);
}

TEST(CliMip, NonPowerOfTwoUsesTheFloorConvention) {
    const std::string dir = temp_dir("mip_npot");
    const auto r = run_bumpkit({"from-height", testdata("wooden_planks_hm.png"), "then", "mip",
                                "-o", dir + "/p.tif", "--levels", "4", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "");  // --quiet
    auto levels = bumpkit::read_image_subimages(dir + "/p.tif");
    ASSERT_TRUE(levels.ok());
    ASSERT_EQ(levels.value().size(), 4u);
    const int sizes[] = {600, 300, 150, 75};
    for (int k = 0; k < 4; ++k)
        EXPECT_EQ(levels.value()[static_cast<std::size_t>(k)].info.width, sizes[k]);
    EXPECT_EQ(levels.value()[0].info.type, bumpkit::PixelType::u8);
}

TEST(CliMip, BadInputsFailCleanly) {
    const Input& in = input();
    const std::string dir = temp_dir("mip_bad");
    const std::string text = dir + "/text.png", grey = dir + "/grey.png";
    write_bytes(text, "not an image\n");
    auto g = run_bumpkit({"synth", "--size", "8", "-o", grey});  // 1 channel
    ASSERT_EQ(g.exit_code, 0) << g.err;
    const Snapshot before = snapshot(dir);
    const std::string out = dir + "/o.exr";
    const auto r = run_all({
        {"mip", dir + "/missing.png", "-o", out},
        {"mip", grey, "-o", out},
        {"mip", text, "-o", out},
        {"mip", in.normals16, "-o", out, "--filter", "lanczos"},
        {"mip", in.normals16, "-o", out, "--levels", "9"},
        {"mip", in.normals16, "-o", dir + "/o.png", "--layout", "subimages"},
        {"mip", in.normals16, "-o", dir + "/nofolder/o.exr"},
        {"mip", in.normals16, "-o", "-"},
        {"mip", in.normals16, "-o", dir + "/f.png", "--gloss", dir + "/nofolder/g.png"},
    });
    expect_clean_failure(r[0], {{3}, {"missing.png"}, {"not found", "no such", "does not exist"}});
    expect_clean_failure(r[1], {{2, 3}, {"grey.png", "channel"}, {}});
    expect_clean_failure(r[2], {{3}, {"text.png"}, {"not a readable image"}});
    expect_clean_failure(r[3], {{2}, {"--filter", "lanczos"}, {}});
    expect_clean_failure(r[4], {{2}, {"n16.png", "--levels 9"}, {}});
    expect_clean_failure(r[5], {{2}, {"o.png", ".exr or .tif"}, {}});
    expect_clean_failure(r[6], {{4}, {"nofolder"}, {"folder does not exist"}});
    expect_clean_failure(r[7], {{2}, {"standard output"}, {}});
    // The gloss chain cannot be written: none of the normal levels are left either.
    expect_clean_failure(r[8], {{4}, {"nofolder"}, {"folder does not exist"}});
    EXPECT_EQ(changes(before, snapshot(dir)), "");
}

TEST(CliMip, BatchSeesASubimageOutputAsUpToDate) {
    const Input& in = input();
    const std::string dir = temp_dir("mip_batch");
    fs::copy_file(in.normals16, dir + "/a.png");
    const Args batch = {"batch", dir + "/a.png", "--out", "{dir}/{stem}_mips.tif", "--", "mip"};
    const auto first = run_bumpkit(batch);
    ASSERT_EQ(first.exit_code, 0) << first.err;
    EXPECT_NE((first.out + first.err).find("1 written"), std::string::npos) << first.err;
    const auto second = run_bumpkit(batch);
    ASSERT_EQ(second.exit_code, 0) << second.err;
    EXPECT_NE((second.out + second.err).find("1 up to date"), std::string::npos) << second.err;
    auto levels = bumpkit::read_image_subimages(dir + "/a_mips.tif");
    ASSERT_TRUE(levels.ok());
    EXPECT_EQ(levels.value().size(), 7u);
}
