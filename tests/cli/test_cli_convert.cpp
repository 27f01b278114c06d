// Tier 3: bumpkit convert and bumpkit blend end to end: round trips through
// every encoding, depth kept, chains equal to separate runs, and bad inputs
// (held to tests/support/contract.hpp, output folder untouched).
#include <gtest/gtest.h>
#include <algorithm>

#include <filesystem>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

const std::string& nm() {
    static const std::string p = testdata("wooden_planks_nm.png");  // 8-bit RGBA, 600x600
    return p;
}

// A 16-bit normal map and a noise detail map of the same size, made once.
struct Maps {
    std::string dir, n16, detail, grey;
};
const Maps& maps() {
    static const Maps m = [] {
        Maps q;
        q.dir = temp_dir("convert_maps");
        q.n16 = q.dir + "/n16.png";
        q.detail = q.dir + "/detail.png";
        q.grey = q.dir + "/grey.png";
        const auto r = run_all(
            {{"from-height", testdata("wooden_planks_hm.png"), "-o", q.n16, "--depth", "16", "-q"},
             {"synth", "--pattern", "noise", "--width", "600", "--height", "600", "then",
              "from-height", "-o", q.detail, "-q"},
             {"synth", "--width", "600", "--height", "600", "-o", q.grey, "-q"}});
        for (const auto& x : r)
            EXPECT_EQ(x.exit_code, 0) << x.err;
        return q;
    }();
    return m;
}

bumpkit::ImageInfo header(const std::string& path) {
    auto img = bumpkit::read_image(path);
    EXPECT_TRUE(img.ok()) << path;
    return img.ok() ? img.value().info : bumpkit::ImageInfo{};
}

}  // namespace

// Flipping Y twice without renormalizing gives the same samples back; the
// DirectX file differs from the OpenGL one in green only.
TEST(CliConvert, FlipYTwiceIsLossless) {
    const std::string dir = temp_dir("convert_flip");
    const std::string dx = dir + "/dx.png", gl = dir + "/gl.png";
    const auto a = run_bumpkit({"convert", nm(), "-o", dx, "--flip-y", "--keep-length"});
    ASSERT_EQ(a.exit_code, 0) << a.err;
    EXPECT_NE(a.out.find("y down"), std::string::npos) << a.out;
    const auto b =
        run_bumpkit({"convert", dx, "--y", "down", "--flip-y", "--keep-length", "-o", gl, "-q"});
    ASSERT_EQ(b.exit_code, 0) << b.err;
    const auto r = run_all({{"compare", nm(), gl, "--as", "image", "--tolerance", "0"},
                            {"compare", nm(), dx, "--as", "image", "--json", dir + "/d.json"}});
    EXPECT_EQ(r[0].exit_code, 0) << r[0].out << r[0].err;
    // Channels R, B and A unchanged; G flipped.
    const std::string json = read_bytes(dir + "/d.json");
    std::vector<double> max_levels;
    for (auto at = json.find("{\"max_levels\": "); at != std::string::npos;
         at = json.find("{\"max_levels\": ", at + 1))
        max_levels.push_back(std::stod(json.substr(at + 15)));
    ASSERT_EQ(max_levels.size(), 4u) << json;
    EXPECT_EQ(max_levels[0], 0) << json;
    EXPECT_GT(max_levels[1], 100) << json;
    EXPECT_EQ(max_levels[2], 0) << json;
    EXPECT_EQ(max_levels[3], 0) << json;
}

// Every encoding there and back, 16-bit, within the figures docs/accuracy.md
// states; the depth follows the input.
TEST(CliConvert, EncodingsRoundTrip) {
    const Maps& m = maps();
    struct Case {
        std::vector<std::string> to, back;
        const char* ext;
        const char* tolerance;  // degrees
    };
    const std::vector<Case> cases = {
        {{"--to", "rg"}, {"--from", "rg"}, "png", "0.01"},
        {{"--to", "octahedral"}, {"--from", "octahedral"}, "png", "0.01"},
        {{"--to", "octahedral", "--depth", "float"}, {"--from", "octahedral"}, "exr", "0.002"},
        {{"--to", "polar", "--bits", "16"}, {}, "png", "0.01"},
        {{"--z-range", "positive"}, {"--input-z-range", "positive"}, "png", "0.01"},
        {{"--swizzle", "1g0r", "--to", "rg"},
         {"--from", "rg", "--input-swizzle", "ag"},
         "png",
         "0.01"},
    };
    std::vector<Args> there, back, checks;
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const std::string mid = m.dir + "/mid" + std::to_string(i) + "." + cases[i].ext;
        const std::string end = m.dir + "/back" + std::to_string(i) + ".png";
        Args t{"convert", m.n16, "-o", mid, "-q"}, b{"convert", mid, "-o", end, "-q"};
        t.insert(t.end(), cases[i].to.begin(), cases[i].to.end());
        b.insert(b.end(), cases[i].back.begin(), cases[i].back.end());
        if (std::string(cases[i].ext) == "exr") b.insert(b.end(), {"--depth", "16"});
        there.push_back(t);
        back.push_back(b);
        checks.push_back({"compare", m.n16, end, "--tolerance", cases[i].tolerance});
    }
    for (const auto& r : run_all(there))
        ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const auto& r : run_all(back))
        ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto r = run_all(checks);
    for (std::size_t i = 0; i < cases.size(); ++i) {
        EXPECT_EQ(r[i].exit_code, 0) << "case " << i << ": " << r[i].out << r[i].err;
        EXPECT_EQ(header(m.dir + "/back" + std::to_string(i) + ".png").type,
                  bumpkit::PixelType::u16)
            << "case " << i;
    }
    EXPECT_EQ(header(m.dir + "/mid0.png").channels, 2) << "rg stores two channels";
    EXPECT_EQ(header(m.dir + "/mid5.png").channels, 4) << "1g0r stores four";
}

// In a chain, convert gets the previous stage's float normals: the same as
// converting that stage's float EXR output.
TEST(CliConvert, ChainEqualsSeparateRuns) {
    const std::string dir = temp_dir("convert_chain");
    const std::string h = testdata("rock_formation_hm.png");
    const auto r = run_all({{"from-height", h, "then", "convert", "--to", "octahedral", "--depth",
                             "16", "-o", dir + "/chain.png", "-q"},
                            {"from-height", h, "-o", dir + "/n.exr", "--depth", "float", "-q"}});
    ASSERT_EQ(r[0].exit_code, 0) << r[0].err;
    ASSERT_EQ(r[1].exit_code, 0) << r[1].err;
    const auto s = run_bumpkit({"convert", dir + "/n.exr", "--to", "octahedral", "--depth", "16",
                                "-o", dir + "/steps.png", "-q"});
    ASSERT_EQ(s.exit_code, 0) << s.err;
    const auto c = run_bumpkit(
        {"compare", dir + "/chain.png", dir + "/steps.png", "--as", "image", "--tolerance", "0"});
    EXPECT_EQ(c.exit_code, 0) << c.out << c.err;
}

TEST(CliConvert, ReportCountsWhatWasFixed) {
    const std::string dir = temp_dir("convert_report");
    const auto r = run_bumpkit({"convert", nm(), "-o", dir + "/n.png", "--json", dir + "/r.json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("renormalized"), std::string::npos) << r.out;
    const std::string json = read_bytes(dir + "/r.json");
    EXPECT_NE(json.find("\"texels\": 360000"), std::string::npos) << json;
    // The 8-bit source has texels far from unit length (validate counts them).
    EXPECT_EQ(json.find("\"renormalized\": 0,"), std::string::npos) << json;
    EXPECT_EQ(header(dir + "/n.png").channels, 4) << "alpha is kept";
}

TEST(CliConvert, BadInputsAreRefused) {
    const std::string dir = temp_dir("convert_bad");
    const std::string out = dir + "/o.png";
    const std::string grey = maps().grey;  // 1 channel
    write_bytes(dir + "/text.png", "not an image\n");
    const Snapshot before = snapshot(dir);
    const auto r = run_all({
        {"convert", dir + "/missing.png", "-o", out},
        {"convert", dir + "/text.png", "-o", out},
        {"convert", grey, "-o", out},
        {"convert", nm(), "-o", out, "--swizzle", "rgbq"},
        {"convert", nm(), "-o", out, "--to", "rg", "--drop-alpha", "--swizzle", "rgb"},
        {"convert", nm(), "-o", dir + "/p.tif", "--to", "polar"},
        {"convert", nm(), "-o", out, "--to", "spherical"},
        {"convert", grey, "-o", out, "--from", "rg", "--input-swizzle", "ra"},
        {"convert", nm(), "-o", out, "--flip-y", "--output-y", "down"},
        {"convert", nm(), "-o", nm()},
        {"convert", testdata("bad/polarmeta_version.png"), "-o", out},
    });
    expect_clean_failure(r[0], {{3}, {"missing.png"}, {}});
    expect_clean_failure(r[1], {{3}, {"text.png"}, {}});
    expect_clean_failure(r[2], {{3}, {"grey.png"}, {"channel"}});
    expect_clean_failure(r[3], {{2}, {"--swizzle"}, {}});
    expect_clean_failure(r[4], {{2}, {"swizzle"}, {"reads channel b"}});
    expect_clean_failure(r[5], {{2}, {"p.tif"}, {".png"}});
    expect_clean_failure(r[6], {{2}, {"--to"}, {}});
    expect_clean_failure(r[7], {{3}, {"grey.png"}, {"reads channel"}});
    expect_clean_failure(r[8], {{2}, {"--flip-y"}, {}});
    expect_clean_failure(r[9], {{4}, {"wooden_planks_nm.png"}, {"input"}});
    expect_clean_failure(r[10], {{3}, {"polarmeta_version.png"}, {}});
    EXPECT_EQ(changes(before, snapshot(dir)), "");
}

// blend: modes differ, strength 0 gives the base back, a chain blends onto
// the previous stage's normals.
TEST(CliBlend, ModesStrengthAndChain) {
    const Maps& m = maps();
    std::vector<Args> runs;
    for (const char* mode : {"rnm", "udn", "whiteout", "linear"})
        runs.push_back({"blend", m.n16, m.detail, "--mode", mode, "-o",
                        m.dir + "/b_" + std::string(mode) + ".png", "-q"});
    runs.push_back(
        {"blend", m.n16, m.detail, "--detail-strength", "0", "-o", m.dir + "/s0.png", "-q"});
    runs.push_back({"from-height", testdata("wooden_planks_hm.png"), "--depth", "16", "then",
                    "blend", m.detail, "--depth", "16", "-o", m.dir + "/chain.png", "-q"});
    for (const auto& r : run_all(runs))
        ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto c = run_all({
        {"compare", m.n16, m.dir + "/s0.png", "--tolerance", "0.01"},
        {"compare", m.dir + "/b_rnm.png", m.dir + "/chain.png", "--tolerance", "0.01"},
        {"compare", m.dir + "/b_rnm.png", m.dir + "/b_linear.png", "--tolerance", "1"},
        {"compare", m.n16, m.dir + "/b_rnm.png", "--tolerance", "1"},
    });
    EXPECT_EQ(c[0].exit_code, 0) << c[0].out << c[0].err;
    EXPECT_EQ(c[1].exit_code, 0) << c[1].out << c[1].err;
    EXPECT_EQ(c[2].exit_code, 1) << "rnm and linear differ: " << c[2].out;
    EXPECT_EQ(c[3].exit_code, 1) << "the detail shows: " << c[3].out;
    EXPECT_EQ(header(m.dir + "/b_rnm.png").type, bumpkit::PixelType::u16);
}

// A detail smaller than the base is tiled (issue 17, item 9): 128^2 over
// 256^2 repeats 2 x 2 by itself; 100^2 needs --detail-tile.
TEST(CliBlend, TilesASmallerDetail) {
    const std::string dir = temp_dir("blend_tile");
    const auto made = run_all({
        {"synth", "--size", "256", "then", "from-height", "-o", dir + "/base.png", "-q"},
        {"synth", "--size", "128", "--pattern", "noise", "then", "from-height", "-o",
         dir + "/d128.png", "-q"},
        {"synth", "--size", "100", "--pattern", "noise", "then", "from-height", "-o",
         dir + "/d100.png", "-q"},
    });
    for (const auto& r : made)
        ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto r = run_all({
        {"blend", dir + "/base.png", dir + "/d128.png", "-o", dir + "/auto.png"},
        {"blend", dir + "/base.png", dir + "/d128.png", "-o", dir + "/given.png", "--detail-tile",
         "2,2"},
        {"blend", dir + "/base.png", dir + "/d100.png", "-o", dir + "/no.png"},
        {"blend", dir + "/base.png", dir + "/d100.png", "-o", dir + "/odd.png", "--detail-tile",
         "2.56,2.56"},
        {"blend", dir + "/base.png", dir + "/d100.png", "-o", dir + "/neg.png", "--detail-tile",
         "-1,2"},
    });
    ASSERT_EQ(r[0].exit_code, 0) << r[0].err;
    ASSERT_EQ(r[1].exit_code, 0) << r[1].err;
    EXPECT_EQ(header(dir + "/auto.png").width, 256);
    auto a = bumpkit::read_image(dir + "/auto.png"), g = bumpkit::read_image(dir + "/given.png");
    ASSERT_TRUE(a && g);
    const bumpkit::Image &ai = a.value().pixels, &gi = g.value().pixels;
    ASSERT_EQ(ai.sample_count(), gi.sample_count());
    EXPECT_TRUE(std::equal(ai.data(), ai.data() + ai.sample_count(), gi.data()))
        << "automatic 2x2 tiling and --detail-tile 2,2 differ";
    expect_clean_failure(r[2], {{3}, {"d100.png"}, {"--detail-tile"}});
    ASSERT_EQ(r[3].exit_code, 0) << r[3].err;
    expect_clean_failure(r[4], {{2}, {"--detail-tile"}, {}});
}

TEST(CliBlend, BadInputsAreRefused) {
    const Maps& m = maps();
    const std::string dir = temp_dir("blend_bad");
    const std::string out = dir + "/o.png";
    const std::string small = testdata("rock_formation_hm.png");  // 256x256 grey
    const Snapshot before = snapshot(dir);
    const auto r = run_all({
        {"blend", m.n16, small, "-o", out},
        {"blend", m.n16, dir + "/missing.png", "-o", out},
        {"blend", m.n16, testdata("bad/truncated.png"), "-o", out},
        {"blend", m.n16, m.detail, "-o", out, "--mode", "overlay"},
        {"blend", m.n16, m.detail, "-o", out, "--detail-strength", "-1"},
        {"blend", m.n16, "-o", out},
        {"blend", m.n16, m.detail, "-o", m.detail},
        {"from-height", small, "then", "blend", m.detail, "-o", out},
    });
    expect_clean_failure(r[0], {{3}, {"rock_formation_hm.png"}, {"channel", "size"}});
    expect_clean_failure(r[1], {{3}, {"missing.png"}, {}});
    expect_clean_failure(r[2], {{3}, {"truncated.png"}, {}});
    expect_clean_failure(r[3], {{2}, {"--mode"}, {}});
    expect_clean_failure(r[4], {{2}, {"--detail-strength"}, {}});
    expect_clean_failure(r[5], {{2}, {"detail"}, {"required"}});
    expect_clean_failure(r[6], {{4}, {"detail.png"}, {"input"}});
    expect_clean_failure(r[7], {{3}, {"detail.png"}, {"--detail-tile"}});
    EXPECT_EQ(changes(before, snapshot(dir)), "");
}
