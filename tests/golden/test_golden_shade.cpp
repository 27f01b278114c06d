// Tier 2: golden previews of `bumpkit shade`. Each case runs the CLI end to
// end and compares the output with a committed golden in testdata/golden/
// (shade_*; see testdata/golden/SHADE.md).
//
// Metric: the largest absolute difference of any sample (every channel),
// in the output's own units:
//   8-bit PNG    levels of 255,   tolerance <= 1 level
//   16-bit PNG   levels of 65535, tolerance <= 16 levels (1/16 of an 8-bit
//                level: room for float rounding across compilers and libm)
//   half EXR     linear value,    tolerance <= 0.002 (two half-float steps
//                at 1.0; the previews are at most about 1)
// plus the same size, channel count and sample type. The output is
// deterministic on one machine (byte-identical), so these tolerances only
// absorb platform float differences; a changed shading model, framing,
// colour conversion or method choice fails them.
//
// Update mode: BUMPKIT_UPDATE_GOLDENS=1 rewrites the goldens instead of
// comparing (review the images and commit them with the reason).
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;

namespace {

struct ShadeGolden {
    std::string name;  // golden file name in testdata/golden/
    std::vector<std::string> options;
    PixelType type;    // the stored sample type the golden has
    double tolerance;  // max |difference|: levels of 255 / 65535, or linear value
    double scale;      // one unit of the metric in read_image's samples: 255, 65535 or 1
};

class GoldenShade : public ::testing::TestWithParam<ShadeGolden> {};

TEST_P(GoldenShade, MatchesWithinStatedTolerance) {
    const ShadeGolden& g = GetParam();
    const std::string dir = test::temp_dir("golden_" + g.name);
    const std::string golden = test::testdata("golden/" + g.name);
    const std::string out = dir + "/" + g.name;
    std::vector<std::string> args{
        "shade", test::testdata("wooden_planks_nm.png"), "--y", "down", "-o", out, "-q"};
    for (const std::string& o : g.options)  // testdata files as "@name"
        args.push_back(o.rfind('@', 0) == 0 ? test::testdata(o.substr(1)) : o);
    const auto r = test::run_bumpkit(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    if (const char* u = std::getenv("BUMPKIT_UPDATE_GOLDENS"); u && std::string(u) == "1") {
        fs::copy_file(out, golden, fs::copy_options::overwrite_existing);
        GTEST_SKIP() << "updated " << golden;
    }
    ASSERT_TRUE(fs::exists(golden)) << "missing golden; run with BUMPKIT_UPDATE_GOLDENS=1";
    auto a = read_image(out), b = read_image(golden);
    ASSERT_TRUE(a.ok()) << a.status().message();
    ASSERT_TRUE(b.ok()) << b.status().message();
    const Image& pa = a.value().pixels;
    const Image& pb = b.value().pixels;
    EXPECT_EQ(a.value().info.type, g.type);
    EXPECT_EQ(b.value().info.type, g.type);
    ASSERT_EQ(pa.width(), pb.width());
    ASSERT_EQ(pa.height(), pb.height());
    ASSERT_EQ(pa.channels(), pb.channels());
    double worst = 0, sum = 0;
    long nonfinite = 0;
    for (int y = 0; y < pa.height(); ++y)
        for (int x = 0; x < pa.width(); ++x)
            for (int c = 0; c < pa.channels(); ++c) {
                const double va = pa.at(x, y, c), vb = pb.at(x, y, c);
                if (!std::isfinite(va)) ++nonfinite;
                const double e = std::abs(va - vb) * g.scale;
                worst = std::max(worst, e);
                sum += e;
            }
    const double mean = sum / (static_cast<double>(pa.width()) * pa.height() * pa.channels());
    RecordProperty("max_diff", std::to_string(worst));
    RecordProperty("mean_diff", std::to_string(mean));
    EXPECT_EQ(nonfinite, 0);
    EXPECT_LE(worst, g.tolerance) << "mean difference " << mean;
}

INSTANTIATE_TEST_SUITE_P(
    Shade, GoldenShade,
    ::testing::Values(
        // The plane (the map as the image) under one directional light,
        // default method (auto), 8-bit sRGB.
        ShadeGolden{"shade_plane_wood.png",
                    {"--size", "256x256", "--light", "-0.5,0.6,1"},
                    PixelType::u8,
                    1.0,
                    255.0},
        // A sphere with the Cube 2 albedo (sRGB) and gloss (data), the float64
        // reference method, 8-bit sRGB.
        ShadeGolden{"shade_sphere_albedo_reference.png",
                    {"--geometry", "sphere", "--size", "256x256", "--albedo",
                     "@wooden_planks_albedo.png", "--gloss", "@wooden_planks_gloss.png", "--method",
                     "reference", "--light", "-0.6,0.5,1", "--tile", "2,1"},
                    PixelType::u8,
                    1.0,
                    255.0},
        // A cylinder under a point light, default method, 16-bit sRGB.
        ShadeGolden{"shade_cylinder_point_16.png",
                    {"--geometry", "cylinder", "--size", "256x256", "--light-type", "point",
                     "--light", "2,1,3", "--depth", "16"},
                    PixelType::u16,
                    16.0,
                    65535.0},
        // A sphere, two coloured lights, perspective view, default method,
        // linear half-float EXR.
        ShadeGolden{"shade_sphere_linear_half.exr",
                    {"--geometry", "sphere", "--size", "192x192", "--light", "-1,0.5,1", "--light",
                     "1,-0.2,0.8", "--light-color", "1,0.85,0.7", "--light-color", "0.4,0.5,1",
                     "--projection", "perspective"},
                    PixelType::f16,
                    0.002,
                    1.0}),
    [](const auto& param_info) {
        std::string n = param_info.param.name;
        for (char& c : n)
            if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        return n;
    });

}  // namespace
