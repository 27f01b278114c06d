// Tier 3: bumpkit to-height end to end: alone and in chains both ways, depth
// kept, round trips on the real texture set, the report, and bad inputs
// (held to tests/support/contract.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"
#include "fit.hpp"

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

bumpkit::LoadedImage load(const std::string& path) {
    auto r = bumpkit::read_image(path);
    EXPECT_TRUE(r.ok()) << path << ": " << r.status().message();
    return r.ok() ? std::move(r).value() : bumpkit::LoadedImage{};
}

// The round-trip error up to offset and scale (tests/support/fit.hpp), of
// channel 0 of each; the scale goes to `scale` when given, else it must be
// positive (heights not inverted).
double misfit(const bumpkit::Image& want_image, const bumpkit::Image& got_image,
              double* scale = nullptr) {
    EXPECT_EQ(got_image.width(), want_image.width());
    EXPECT_EQ(got_image.height(), want_image.height());
    if (got_image.width() != want_image.width() || got_image.height() != want_image.height())
        return 1.0;
    std::vector<double> want, got;
    for (int y = 0; y < want_image.height(); ++y)
        for (int x = 0; x < want_image.width(); ++x) {
            want.push_back(want_image.at(x, y, 0));
            got.push_back(got_image.at(x, y, 0));
        }
    const Fit f = fit_offset_scale(want, got);
    if (scale)
        *scale = f.scale;
    else
        EXPECT_GT(f.scale, 0.0) << "heights came back inverted";
    return f.error;
}

double mean_angle(const std::string& a, const std::string& b, bumpkit::YConvention y) {
    const auto la = load(a), lb = load(b);
    bumpkit::Image na, nb;
    EXPECT_TRUE(bumpkit::decode_normals(la.pixels.view(), la.info.type, {y, false}, na).ok());
    EXPECT_TRUE(bumpkit::decode_normals(lb.pixels.view(), lb.info.type, {y, false}, nb).ok());
    return bumpkit::angular_error(na.view(), nb.view()).mean_deg;
}

// 16-bit normals of each real height map, made once.
struct Normals {
    std::string dir, planks, rock;
};
const Normals& normals() {
    static const Normals n = [] {
        Normals m;
        m.dir = temp_dir("to_height_normals");
        m.planks = m.dir + "/planks_n16.png";
        m.rock = m.dir + "/rock_n16.png";
        const auto r = run_all({{"from-height", testdata("wooden_planks_hm.png"), "-o", m.planks,
                                 "--depth", "16", "-q"},
                                {"from-height", testdata("rock_formation_hm.png"), "-o", m.rock,
                                 "--depth", "16", "-q"}});
        EXPECT_EQ(r[0].exit_code, 0) << r[0].err;
        EXPECT_EQ(r[1].exit_code, 0) << r[1].err;
        return m;
    }();
    return n;
}

}  // namespace

// The real texture set: height -> 16-bit normals -> height, alone, recovers
// the original up to offset and scale within 2% (planks) and 1.5% (rock) of
// its range, rms (measured 1.35% and 0.89%). What is lost is the detail near
// Nyquist that from-height's Sobel kernel cannot see.
TEST(CliToHeight, RealTexturesRoundTrip) {
    const Normals& n = normals();
    const std::string hp = n.dir + "/planks_h.png", hr = n.dir + "/rock_h.png";
    const auto r = run_all({{"to-height", n.planks, "-o", hp}, {"to-height", n.rock, "-o", hr}});
    ASSERT_EQ(r[0].exit_code, 0) << r[0].err;
    ASSERT_EQ(r[1].exit_code, 0) << r[1].err;
    EXPECT_TRUE(r[0].err.empty()) << r[0].err;
    EXPECT_NE(r[0].out.find("wrote " + hp + " (600x600, 16-bit grey"), std::string::npos)
        << r[0].out;
    EXPECT_NE(r[0].out.find("solver: fft-periodic"), std::string::npos) << r[0].out;
    EXPECT_NE(r[0].out.find("residual: rms "), std::string::npos) << r[0].out;
    const auto planks = load(hp), rock = load(hr);
    EXPECT_EQ(planks.info.channels, 1);
    EXPECT_EQ(planks.info.type, bumpkit::PixelType::u16);
    EXPECT_LT(misfit(load(testdata("wooden_planks_hm.png")).pixels, planks.pixels), 0.02);
    EXPECT_LT(misfit(load(testdata("rock_formation_hm.png")).pixels, rock.pixels), 0.015);
}

// from-height then to-height in one chain: float EXR heights, the same as the
// two stages run one by one through a float file (stage.hpp).
TEST(CliToHeight, ChainFromHeightThenToHeight) {
    const std::string dir = temp_dir("to_height_chain");
    const std::string rock = testdata("rock_formation_hm.png");
    const std::string exr = dir + "/h2.exr", n = dir + "/n.exr", two = dir + "/two.exr";
    const auto r = run_bumpkit({"from-height", rock, "then", "to-height", "-o", exr});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("bumpkit: to-height: wrote " + exr), std::string::npos) << r.out;
    ASSERT_EQ(run_bumpkit({"from-height", rock, "-o", n, "--depth", "float", "-q"}).exit_code, 0);
    ASSERT_EQ(run_bumpkit({"to-height", n, "-o", two, "-q"}).exit_code, 0);
    const auto h2 = load(exr), h1 = load(two);
    EXPECT_EQ(h2.info.type, bumpkit::PixelType::f32);
    EXPECT_EQ(h2.info.channels, 1);
    EXPECT_LT(misfit(load(rock).pixels, h2.pixels), 0.015);
    ASSERT_EQ(h1.pixels.sample_count(), h2.pixels.sample_count());
    double worst = 0;
    for (std::size_t i = 0; i < h1.pixels.sample_count(); ++i)
        worst = std::max(worst,
                         static_cast<double>(std::abs(h1.pixels.data()[i] - h2.pixels.data()[i])));
    EXPECT_LT(worst, 1e-5);
}

// to-height then from-height: with --range raw the heights keep from-height's
// units, so the normals come back up to the fine detail the solve attenuates
// (cos^2(w / 2), to_height.hpp): mean angle below 3 deg, measured 2.29.
TEST(CliToHeight, ChainToHeightThenFromHeight) {
    const Normals& n = normals();
    const std::string dir = temp_dir("to_height_chain_back");
    const std::string n2 = dir + "/n2.png";
    const auto r = run_bumpkit(
        {"to-height", n.planks, "--range", "raw", "then", "from-height", "-o", n2, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto back = load(n2);
    EXPECT_EQ(back.info.type, bumpkit::PixelType::u16);  // the chain input's depth
    EXPECT_EQ(back.info.width, 600);
    const double angle = mean_angle(n.planks, n2, bumpkit::YConvention::up);
    EXPECT_LT(angle, 3.0);
    EXPECT_GT(angle, 0.5);  // and the loss is real: not the input copied through
}

// The artist's DirectX normal map is far from a gradient field (30% of its
// slopes' rms left as residual, from-height's own normals 3e-5); --y down
// decodes DirectX normals: reading them as OpenGL flips the vertical slopes.
TEST(CliToHeight, ResidualAndConvention) {
    const Normals& n = normals();
    const std::string dir = temp_dir("to_height_artist");
    const std::string hm = testdata("wooden_planks_hm.png"), dx = dir + "/dx.png";
    ASSERT_EQ(
        run_bumpkit({"from-height", hm, "--y", "down", "--depth", "16", "-o", dx, "-q"}).exit_code,
        0);
    const std::string own = dir + "/own.json", art = dir + "/art.json";
    const auto r = run_all({{"to-height", testdata("wooden_planks_nm.png"), "--y", "down", "-o",
                             dir + "/art.exr", "--json", art},
                            {"to-height", n.planks, "-o", dir + "/own.png", "--json", own},
                            {"to-height", dx, "--y", "down", "-o", dir + "/down.png"},
                            {"to-height", dx, "-o", dir + "/up.png"}});
    for (const auto& x : r)
        ASSERT_EQ(x.exit_code, 0) << x.err;
    const std::string ja = read_bytes(art), jo = read_bytes(own);
    EXPECT_NE(ja.find("\"solver\": \"fft-periodic\""), std::string::npos) << ja;
    EXPECT_NE(ja.find("\"width\": 600"), std::string::npos) << ja;
    auto relative = [](const std::string& j) {
        const auto at = j.find("\"residual_relative\": ");
        return at == std::string::npos ? -1.0 : std::stod(j.substr(at + 21));
    };
    EXPECT_GT(relative(ja), 0.1) << ja;
    EXPECT_LT(relative(jo), 1e-3) << jo;
    EXPECT_GT(relative(jo), 0.0) << jo;
    const auto original = load(hm);
    const double right = misfit(original.pixels, load(dir + "/down.png").pixels);
    EXPECT_LT(right, 0.02);
    // The wrong convention leaves a curl-full field: far worse heights.
    double scale = 0;
    const double wrong = misfit(original.pixels, load(dir + "/up.png").pixels, &scale);
    EXPECT_GT(wrong, 2 * right) << "scale " << scale;
}

TEST(CliToHeight, NeumannAndDepths) {
    const Normals& n = normals();
    const std::string dir = temp_dir("to_height_depths");
    const auto r = run_all(
        {{"to-height", n.rock, "-o", dir + "/c.png", "--edge", "clamp", "--depth", "8"},
         {"to-height", n.rock, "-o", dir + "/f.tif", "--depth", "float", "--threads", "1"},
         {"to-height", n.rock, "-o", dir + "/f2.tif", "--depth", "float", "--threads", "2"}});
    for (const auto& x : r)
        ASSERT_EQ(x.exit_code, 0) << x.err;
    EXPECT_NE(r[0].out.find("solver: dct-neumann"), std::string::npos) << r[0].out;
    EXPECT_EQ(load(dir + "/c.png").info.type, bumpkit::PixelType::u8);
    EXPECT_EQ(load(dir + "/f.tif").info.type, bumpkit::PixelType::f32);
    EXPECT_LT(misfit(load(testdata("rock_formation_hm.png")).pixels, load(dir + "/c.png").pixels),
              0.015);
    // The solve is single-threaded and deterministic: --threads changes nothing.
    auto pixels = [](const bumpkit::Image& im) {
        return std::vector<float>(im.data(), im.data() + im.sample_count());
    };
    EXPECT_EQ(pixels(load(dir + "/f.tif").pixels), pixels(load(dir + "/f2.tif").pixels));
}

// Standard input in, and an X/Y-only (2-channel) map with --reconstruct-z:
// the same heights as the 3-channel file (within 16-bit rounding of z).
TEST(CliToHeight, StdinAndReconstructZ) {
    const Normals& n = normals();
    const std::string dir = temp_dir("to_height_stdin");
    const auto piped =
        run_bumpkit({"to-height", "-", "-o", dir + "/piped.png"}, read_bytes(n.rock));
    ASSERT_EQ(piped.exit_code, 0) << piped.err;
    ASSERT_EQ(run_bumpkit({"to-height", n.rock, "-o", dir + "/direct.png", "-q"}).exit_code, 0);
    // The same pixels (the provenance names the input, so not the same bytes).
    const auto a = load(dir + "/direct.png"), b = load(dir + "/piped.png");
    EXPECT_TRUE(std::equal(a.pixels.data(), a.pixels.data() + a.pixels.sample_count(),
                           b.pixels.data(), b.pixels.data() + b.pixels.sample_count()));
    // X and Y codes only, as a grey + alpha 16-bit PNG.
    const auto rgb = load(n.rock);
    bumpkit::PixelBuffer xy(bumpkit::PixelType::u16, rgb.info.width, rgb.info.height, 2);
    for (int y = 0; y < rgb.info.height; ++y)
        for (int x = 0; x < rgb.info.width; ++x)
            for (int c = 0; c < 2; ++c)
                xy.row<std::uint16_t>(y)[2 * x + c] =
                    static_cast<std::uint16_t>(std::lround(rgb.pixels.at(x, y, c) * 65535.0f));
    bumpkit::WriteOptions w;
    w.type = bumpkit::PixelType::u16;
    ASSERT_TRUE(bumpkit::write_image(dir + "/xy.png", xy, w).ok());
    const auto r = run_all({{"to-height", dir + "/xy.png", "--reconstruct-z", "-o", dir + "/z.png"},
                            {"to-height", dir + "/xy.png", "-o", dir + "/no.png"}});
    ASSERT_EQ(r[0].exit_code, 0) << r[0].err;
    EXPECT_LT(misfit(load(dir + "/direct.png").pixels, load(dir + "/z.png").pixels), 1e-3);
    // Two channels rebuild Z without the option too (issue 17, item 1).
    ASSERT_EQ(r[1].exit_code, 0) << r[1].err;
    EXPECT_NE(r[1].out.find("read as X and Y"), std::string::npos) << r[1].out;
    EXPECT_EQ(read_bytes(dir + "/z.png").size() > 0, true);
    EXPECT_LT(misfit(load(dir + "/z.png").pixels, load(dir + "/no.png").pixels), 1e-9);
}

TEST(CliToHeight, BadInputsAreRefused) {
    const Normals& n = normals();
    const std::string dir = temp_dir("to_height_bad");
    const std::string grey = dir + "/grey.png";
    ASSERT_EQ(run_bumpkit({"to-height", n.rock, "-o", grey, "-q"}).exit_code, 0);
    const Snapshot before = snapshot(dir);
    const std::string out = dir + "/o.png";
    const auto r = run_all({{"to-height", dir + "/missing.png", "-o", out},
                            {"to-height", grey, "-o", out},
                            {"to-height", testdata("bad/text.png"), "-o", out},
                            {"to-height", n.rock, "-o", out, "--edge", "tile"},
                            {"to-height", n.rock, "-o", out, "--range", "auto"},
                            {"to-height", n.rock, "-o", out, "--strength", "0"},
                            {"to-height", n.rock, "-o", out, "--strength", "-1"},
                            {"to-height", n.rock, "-o", dir + "/o.xyz"},
                            {"to-height", n.rock, "-o", dir + "/nodir/o.png"},
                            {"to-height", n.rock, "-o", out, "--json", dir + "/nodir/r.json"},
                            {"to-height", n.rock},
                            {"to-height", testdata("bad/valid_polar16.png"), "-o", out}});
    expect_clean_failure(r[0], {{3}, {"missing.png"}, {}});
    expect_clean_failure(r[1], {{2}, {"grey.png"}, {"1-channel"}});
    expect_clean_failure(r[2], {{3}, {"text.png"}, {}});
    expect_clean_failure(r[3], {{2}, {"--edge"}, {"tile"}});
    expect_clean_failure(r[4], {{2}, {"--range"}, {"auto"}});
    expect_clean_failure(r[5], {{2}, {"strength"}, {}});
    expect_clean_failure(r[6], {{2}, {"--strength"}, {}});
    expect_clean_failure(r[7], {{2}, {"o.xyz"}, {"format"}});
    expect_clean_failure(r[8], {{4}, {"nodir"}, {}});
    expect_clean_failure(r[9], {{2, 4}, {"r.json"}, {}});
    expect_clean_failure(r[10], {{2}, {}, {"output", "-o"}});
    expect_clean_failure(r[11], {{2}, {"valid_polar16.png"}, {"polar"}});
    EXPECT_EQ(changes(before, snapshot(dir)), "");
}
