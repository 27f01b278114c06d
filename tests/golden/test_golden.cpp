// Tier 2: golden images. Each case runs the CLI end to end and compares the
// output with a committed golden by the angle between decoded normals.
//
// Tolerances (stated per case below): 8-bit outputs max 0.5 degrees (one
// 8-bit code is up to 0.45 degrees near +Z) and mean 0.01 degrees; 16-bit
// outputs max 0.01 degrees; half-float EXR max 0.05 degrees.
//
// Update mode: BUMPKIT_UPDATE_GOLDENS=1 rewrites the goldens in
// testdata/golden/ instead of comparing (review and commit them).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "bumpkit/bumpkit.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;

namespace {

struct GoldenCase {
    std::string name;   // golden file name in testdata/golden/
    std::string input;  // testdata-relative input, or "synth:<pattern>:<size>"
    std::vector<std::string> options;
    double max_deg;
    double mean_deg;
};

std::string input_path(const std::string& spec, const std::string& dir) {
    if (spec.rfind("synth:", 0) != 0) return test::testdata(spec);
    const auto a = spec.find(':', 6);
    const std::string pattern = spec.substr(6, a - 6), size = spec.substr(a + 1);
    const std::string path = dir + "/" + pattern + ".png";
    const auto r = test::run_bumpkit(
        {"synth", "--pattern", pattern, "--size", size, "--depth", "16", "-q", "-o", path});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return path;
}

// Decoded signed normals (3 per texel) of a normal-map file.
std::vector<double> decode(const std::string& path) {
    auto img = read_image(path);
    EXPECT_TRUE(img.ok()) << img.status().message();
    if (!img.ok()) return {};
    const auto& info = img.value().info;
    const Image& px = img.value().pixels;
    const bool unorm = !is_float(info.type);
    std::vector<double> n;
    for (int y = 0; y < px.height(); ++y)
        for (int x = 0; x < px.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const double v = px.at(x, y, c);
                n.push_back(unorm ? v * 2.0 - 1.0 : v);
            }
    return n;
}

class Golden : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(Golden, MatchesWithinStatedAngularTolerance) {
    const GoldenCase& g = GetParam();
    const std::string dir = test::temp_dir("golden_" + g.name);
    const std::string golden = test::testdata("golden/" + g.name);
    const std::string out = dir + "/" + g.name;
    std::vector<std::string> args{"from-height", input_path(g.input, dir), "-o", out, "-q"};
    args.insert(args.end(), g.options.begin(), g.options.end());
    const auto r = test::run_bumpkit(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    if (const char* u = std::getenv("BUMPKIT_UPDATE_GOLDENS"); u && std::string(u) == "1") {
        fs::copy_file(out, golden, fs::copy_options::overwrite_existing);
        GTEST_SKIP() << "updated " << golden;
    }
    ASSERT_TRUE(fs::exists(golden)) << "missing golden; run with BUMPKIT_UPDATE_GOLDENS=1";
    const auto a = decode(out), b = decode(golden);
    ASSERT_EQ(a.size(), b.size());
    double worst = 0, sum = 0;
    for (std::size_t i = 0; i < a.size(); i += 3) {
        const double e = angle_between_deg(&a[i], &b[i]);
        worst = std::max(worst, e);
        sum += e;
    }
    const double mean = sum / static_cast<double>(a.size() / 3);
    RecordProperty("max_deg", std::to_string(worst));
    RecordProperty("mean_deg", std::to_string(mean));
    EXPECT_LE(worst, g.max_deg);
    EXPECT_LE(mean, g.mean_deg);
}

INSTANTIATE_TEST_SUITE_P(
    FromHeight, Golden,
    ::testing::Values(
        // The real height map, defaults (sobel, 8-bit, wrap), DirectX green as its artist used.
        GoldenCase{
            "wooden_planks_sobel_dx.png", "wooden_planks_hm.png", {"--y", "down"}, 0.5, 0.01},
        // Multiscale on the rock height map, strong, clamped edges.
        GoldenCase{"rock_multiscale.png",
                   "rock_formation_hm.png",
                   {"--kernel", "multiscale", "--strength", "0.1", "--edge", "clamp"},
                   0.5,
                   0.01},
        // 16-bit synthetic bumps through 16-bit PNG.
        GoldenCase{"bumps_scharr_16.png",
                   "synth:bumps:128",
                   {"--kernel", "scharr", "--strength", "0.2"},
                   0.01,
                   0.002},
        // Half-float EXR with signed components, mirror edges.
        GoldenCase{"steep_sobel5_half.exr",
                   "synth:steep:128",
                   {"--kernel", "sobel5", "--edge", "mirror", "--strength", "0.05"},
                   0.05,
                   0.01}),
    [](const auto& param_info) {
        std::string n = param_info.param.name;
        for (char& c : n)
            if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        return n;
    });

}  // namespace
