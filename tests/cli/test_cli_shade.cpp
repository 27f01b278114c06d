// Tier 3: bumpkit shade end to end, good and bad inputs.
//
// Inputs: the real normal map testdata/wooden_planks_nm.png (600x600 RGBA8,
// DirectX convention, so every run passes --y down), its albedo and gloss
// (testdata/wooden_planks_albedo.png, _gloss.png), the test OCIO config
// testdata/ocio/bumpkit_test.ocio (spaces lin_rec709, srgb_tx, gamma22, raw:
// none of them named like a built-in space), and files made at run time
// (polar maps with `bumpkit polar`, a 1-channel image, a malformed config).
// Previews are 64x64 to keep each run short; independent runs go in parallel.
//
// Image comparisons are in levels of the output's integer type (8-bit: of
// 255), the unit the shading tolerances are stated in.
//
// Failed runs are held to the contract of tests/support/contract.hpp: the
// documented exit code (2 usage, 3 input, 4 output), exactly one stderr line
// "bumpkit: error: ...", empty stdout, and the output folder exactly as
// before (no output, no temporary leftovers, an existing output untouched).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"
#include "scoped_env.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using bumpkit::test::run_bumpkit;
using bumpkit::test::RunResult;
using namespace bumpkit::test;

namespace {

using Metadata = std::vector<std::pair<std::string, std::string>>;

// --- files -----------------------------------------------------------------

LoadedImage load(const std::string& path) {
    auto img = read_image(path);
    EXPECT_TRUE(img.ok()) << img.status().message();
    return img.ok() ? std::move(img).value() : LoadedImage{};
}

/// A testdata file; fails the test when it is missing.
std::string data_file(const std::string& name) {
    const std::string path = test::testdata(name);
    EXPECT_TRUE(fs::is_regular_file(path)) << "testdata file missing: " << path;
    return path;
}

const std::string& wood_normals() {  // 600x600 RGBA8, green down
    static const std::string path = data_file("wooden_planks_nm.png");
    return path;
}
const std::string& wood_albedo() {  // sRGB colour texture
    static const std::string path = data_file("wooden_planks_albedo.png");
    return path;
}
const std::string& wood_gloss() {  // data
    static const std::string path = data_file("wooden_planks_gloss.png");
    return path;
}
const std::string& test_config() {
    static const std::string path = data_file("ocio/bumpkit_test.ocio");
    return path;
}

/// A fresh output folder holding an existing output file (which a failed run
/// must leave byte-identical), and its contents before the run.
struct OutputDir {
    std::string dir;
    std::string out;
    Snapshot before;

    OutputDir(const std::string& name, const std::string& file = "preview.png")
        : dir(test::temp_dir(name)), out(dir + "/" + file) {
        write_bytes(out, "a preview from an earlier run\n");
        before = snapshot(dir);
    }

    void expect_unchanged() const { EXPECT_EQ(changes(before, snapshot(dir)), "") << "in " << dir; }
};

// --- runs ------------------------------------------------------------------

/// `bumpkit shade` of the wood normal map (--y down) into `out`, 64x64.
Args shade(const std::string& out, const Args& extra = {}) {
    Args a{"shade", wood_normals(), "--y", "down", "-o", out, "--size", "64x64"};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}

std::string join(const Args& v) {
    std::string out;
    for (const auto& s : v)
        out += (out.empty() ? "" : " ") + s;
    return out;
}

/// A run that must succeed: exit 0, nothing on stderr (unless `stderr_ok`),
/// the output written.
void expect_success(const RunResult& r, const std::string& out, bool stderr_ok = false) {
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (!stderr_ok) {
        EXPECT_TRUE(r.err.empty()) << r.err;
    }
    EXPECT_TRUE(fs::is_regular_file(out)) << out << " not written; stderr: " << r.err;
}

/// A failing command line, what it must say and the folder it must not touch.
struct BadRun {
    std::string label;
    Args args;
    Expected expected;
    const OutputDir* dir = nullptr;
};

void expect_all_refused(const std::vector<BadRun>& cases) {
    std::vector<Args> runs;
    for (const auto& c : cases)
        runs.push_back(c.args);
    const auto r = run_all(runs);
    for (std::size_t i = 0; i < cases.size(); ++i) {
        SCOPED_TRACE(cases[i].label + ": bumpkit " + join(cases[i].args));
        expect_clean_failure(r[i], cases[i].expected);
        if (cases[i].dir) cases[i].dir->expect_unchanged();
    }
}

// --- pixels ----------------------------------------------------------------

double sample(const LoadedImage& img, int x, int y, int c) {
    return static_cast<double>(img.pixels.at(x, y, c));
}

/// Largest |a - b| over the first `channels` channels, in levels of
/// `max_code` (255 for 8-bit, 65535 for 16-bit), and how many samples differ.
struct LevelDiff {
    double max = std::numeric_limits<double>::infinity();
    double mean = std::numeric_limits<double>::infinity();
    long differing = -1;
};

LevelDiff level_diff(const LoadedImage& a, const LoadedImage& b, double max_code,
                     int channels = 3) {
    LevelDiff d;
    if (a.pixels.width() != b.pixels.width() || a.pixels.height() != b.pixels.height() ||
        a.pixels.channels() < channels || b.pixels.channels() < channels || a.pixels.width() == 0) {
        ADD_FAILURE() << "images differ in shape: " << a.pixels.width() << "x" << a.pixels.height()
                      << "x" << a.pixels.channels() << " vs " << b.pixels.width() << "x"
                      << b.pixels.height() << "x" << b.pixels.channels();
        return d;
    }
    d.max = 0;
    d.differing = 0;
    double sum = 0;
    for (int y = 0; y < a.pixels.height(); ++y)
        for (int x = 0; x < a.pixels.width(); ++x)
            for (int c = 0; c < channels; ++c) {
                const double e = std::abs(static_cast<double>(a.pixels.at(x, y, c)) -
                                          static_cast<double>(b.pixels.at(x, y, c))) *
                                 max_code;
                d.max = std::max(d.max, e);
                sum += e;
                if (e > 1e-9) ++d.differing;
            }
    d.mean = sum / (static_cast<double>(a.pixels.width()) * a.pixels.height() * channels);
    return d;
}

/// Mean of the first 3 channels (0..1).
double mean_rgb(const LoadedImage& a) {
    double sum = 0;
    for (int y = 0; y < a.pixels.height(); ++y)
        for (int x = 0; x < a.pixels.width(); ++x)
            for (int c = 0; c < 3; ++c)
                sum += sample(a, x, y, c);
    return sum / std::max(1.0, 3.0 * a.pixels.width() * a.pixels.height());
}

/// Range of the first 3 channels, in levels of `max_code`: a preview that is
/// all one value would make every comparison vacuous.
double spread(const LoadedImage& a, double max_code) {
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    for (int y = 0; y < a.pixels.height(); ++y)
        for (int x = 0; x < a.pixels.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                lo = std::min(lo, a.pixels.at(x, y, c));
                hi = std::max(hi, a.pixels.at(x, y, c));
            }
    return (static_cast<double>(hi) - static_cast<double>(lo)) * max_code;
}

/// The piecewise sRGB transfer (IEC 61966-2-1), linear -> encoded, clamped.
double srgb_encode(double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

/// The largest difference, in 8-bit levels, between an 8-bit file and a
/// linear float file encoded with `encode`.
template <class Encode>
double max_levels_vs_linear(const LoadedImage& coded, const LoadedImage& linear, Encode encode) {
    EXPECT_EQ(coded.pixels.width(), linear.pixels.width());
    EXPECT_EQ(coded.pixels.height(), linear.pixels.height());
    if (coded.pixels.width() != linear.pixels.width() ||
        coded.pixels.height() != linear.pixels.height() || coded.pixels.width() == 0)
        return std::numeric_limits<double>::infinity();
    double worst = 0;
    for (int y = 0; y < coded.pixels.height(); ++y)
        for (int x = 0; x < coded.pixels.width(); ++x)
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(sample(coded, x, y, c) * 255.0 -
                                                 encode(sample(linear, x, y, c)) * 255.0));
    return worst;
}

/// A polar map of the wood normal map, made with `bumpkit polar` once per
/// test process (16 bits, the default).
const std::string& wood_polar_map() {
    static const std::string path = [] {
        const std::string p = test::temp_dir("shade_polar_map") + "/wood_polar.png";
        const RunResult r = run_bumpkit({"polar", wood_normals(), "-o", p, "--y", "down", "-q"});
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return p;
    }();
    return path;
}

/// Whether the file records `space` as its colour space: as oiio:ColorSpace
/// or as colorspace=<space> in bumpkit:settings.
::testing::AssertionResult records_colorspace(const LoadedImage& img, const std::string& space) {
    const std::string attr = img.info.attribute("oiio:ColorSpace"),
                      params = img.info.attribute("bumpkit:settings");
    if (attr == space || params.find("colorspace=" + space) != std::string::npos)
        return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << "colour space '" << space << "' not recorded: "
           << "oiio:ColorSpace '" << attr << "', parameters '" << params << "'";
}

/// The wood polar map rewritten with its metadata changed (key -> value).
std::string tampered_polar_map(const std::string& path, const std::string& key,
                               const std::string& value) {
    const LoadedImage img = load(wood_polar_map());
    EXPECT_FALSE(img.info.attribute(key).empty()) << "the polar map has no " << key;
    Metadata m = img.info.attributes;
    for (auto& kv : m)
        if (kv.first == key) kv.second = value;
    WriteOptions o;
    o.type = img.info.type;
    o.metadata = m;
    o.channel_names = img.info.channel_names;
    const Status s = write_image(path, quantize(img.pixels.view(), img.info.type), o);
    EXPECT_TRUE(s.ok()) << s.message();
    return path;
}

}  // namespace

// ===========================================================================
// good paths
// ===========================================================================

// Every --method on the same scene gives the reference's 8-bit output within
// 1 level, on the plane (identity frame, constant L and H), on a sphere with
// a point light seen in perspective (frame, L, V and H per pixel) and on a
// cylinder with two coloured lights. stdout names the method that ran.
TEST(CliShade, EveryMethodWithinOneLevelOfTheReference) {
    const std::string dir = test::temp_dir("shade_methods");
    const std::vector<std::pair<std::string, Args>> scenes{
        {"plane", {"--light", "-0.4,0.5,1"}},
        {"sphere",
         {"--geometry", "sphere", "--light-type", "point", "--light", "1.5,1,2.5", "--projection",
          "perspective"}},
        {"cylinder",
         {"--geometry", "cylinder", "--light", "-1,0.3,1", "--light", "1,1,0.5", "--light-color",
          "1,0.8,0.6", "--light-color", "0.3,0.4,1", "--shininess", "16"}},
    };
    const std::vector<std::string> methods{"reference", "tbn", "polar", "polar-lut", "auto"};
    std::vector<Args> runs;
    for (const auto& [scene, extra] : scenes)
        for (const std::string& m : methods) {
            Args a = extra;
            a.insert(a.end(), {"--method", m});
            runs.push_back(shade(dir + "/" + scene + "_" + m + ".png", a));
        }
    const auto results = run_all(runs);
    for (std::size_t s = 0; s < scenes.size(); ++s) {
        const std::string& scene = scenes[s].first;
        const std::string ref_path = dir + "/" + scene + "_reference.png";
        for (std::size_t k = 0; k < methods.size(); ++k) {
            const RunResult& r = results[s * methods.size() + k];
            const std::string out = dir + "/" + scene + "_" + methods[k] + ".png";
            SCOPED_TRACE(scene + " --method " + methods[k]);
            expect_success(r, out);
            if (methods[k] != "auto") {
                EXPECT_NE(r.out.find("method " + methods[k] + ")"), std::string::npos) << r.out;
            } else {
                EXPECT_EQ(r.out.find("method auto"), std::string::npos)
                    << "auto must report the method it chose: " << r.out;
                EXPECT_NE(r.out.find("method "), std::string::npos) << r.out;
            }
        }
        const LoadedImage ref = load(ref_path);
        ASSERT_EQ(ref.pixels.width(), 64);
        ASSERT_EQ(ref.pixels.height(), 64);
        EXPECT_EQ(ref.info.type, PixelType::u8);
        EXPECT_GT(spread(ref, 255), 60) << scene << ": the preview is nearly uniform";
        for (std::size_t k = 1; k < methods.size(); ++k) {
            SCOPED_TRACE(scene + " --method " + methods[k]);
            const LevelDiff d =
                level_diff(load(dir + "/" + scene + "_" + methods[k] + ".png"), ref, 255.0);
            EXPECT_LE(d.max, 1.0 + 1e-6);
        }
    }
}

// A polar map (from `bumpkit polar`, 16 bits) is recognised by its metadata:
// the plan says so, and the preview is the normal map's within 1 level, with
// the default method and with the methods that read the angles directly.
TEST(CliShade, PolarMapInputShadesLikeTheNormalMap) {
    const std::string dir = test::temp_dir("shade_polar_in");
    const std::string polar = wood_polar_map();
    const Args sphere{"--geometry", "sphere", "--light", "0.6,0.4,1"};
    auto polar_run = [&](const std::string& out, const Args& extra) {
        Args a{"shade", polar, "-o", out, "--size", "64x64", "--explain"};
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    };
    auto with = [](Args a, const Args& more) {
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    const auto r = run_all({
        shade(dir + "/nm_plane.png"),
        polar_run(dir + "/pm_plane.png", {}),
        shade(dir + "/nm_sphere.png", sphere),
        polar_run(dir + "/pm_sphere.png", sphere),
        polar_run(dir + "/pm_sphere_lut.png", with(sphere, {"--method", "polar-lut"})),
        polar_run(dir + "/pm_sphere_ref.png", with(sphere, {"--method", "reference"})),
    });
    const std::vector<std::string> outs{"nm_plane.png",  "pm_plane.png",      "nm_sphere.png",
                                        "pm_sphere.png", "pm_sphere_lut.png", "pm_sphere_ref.png"};
    for (std::size_t i = 0; i < outs.size(); ++i) {
        SCOPED_TRACE(outs[i]);
        const bool polar_in = outs[i].rfind("pm_", 0) == 0;
        expect_success(r[i], dir + "/" + outs[i], /*stderr_ok=*/polar_in);
        if (polar_in) {
            EXPECT_NE(r[i].err.find("polar map input"), std::string::npos) << r[i].err;
        }
    }
    const std::vector<std::pair<std::string, std::string>> pairs{
        {"nm_plane.png", "pm_plane.png"},
        {"nm_sphere.png", "pm_sphere.png"},
        {"nm_sphere.png", "pm_sphere_lut.png"},
        {"nm_sphere.png", "pm_sphere_ref.png"},
    };
    for (const auto& [nm, pm] : pairs) {
        SCOPED_TRACE(pm);
        const LoadedImage a = load(dir + "/" + nm);
        EXPECT_GT(spread(a, 255), 60);
        EXPECT_LE(level_diff(a, load(dir + "/" + pm), 255.0).max, 1.0 + 1e-6);
    }
}

// --explain prints the plan on stderr (what is computed per image, per pixel,
// the op counts) while stdout still says where the preview went; ks 0 makes
// the plan diffuse only; the plan and stdout name the same method, also
// when a zero --tolerance leaves auto without a measured choice.
TEST(CliShade, ExplainPrintsThePlanOnStderr) {
    const std::string dir = test::temp_dir("shade_explain");
    const std::string plain = dir + "/plain.png", diffuse = dir + "/diffuse.png",
                      point = dir + "/point.png", strict = dir + "/strict.png";
    const auto r = run_all({
        shade(plain, {"--explain"}),
        shade(diffuse, {"--explain", "--ks", "0"}),
        shade(point,
              {"--explain", "--geometry", "sphere", "--light-type", "point", "--light", "1,1,3"}),
        shade(strict, {"--explain", "--tolerance", "0"}),
    });
    const std::vector<std::string> outs{plain, diffuse, point, strict};
    for (std::size_t i = 0; i < r.size(); ++i) {
        SCOPED_TRACE(outs[i]);
        expect_success(r[i], outs[i], /*stderr_ok=*/true);
        EXPECT_EQ(r[i].err.find("bumpkit: error"), std::string::npos) << r[i].err;
        // "plan: method X (...)" on stderr, "..., method X)" on stdout.
        const auto at = r[i].err.find("plan: method ");
        ASSERT_NE(at, std::string::npos) << r[i].err;
        const auto from = at + std::string("plan: method ").size();
        const std::string method = r[i].err.substr(from, r[i].err.find(' ', from) - from);
        EXPECT_NE(method, "auto") << "the plan names the method auto chose";
        EXPECT_NE(r[i].out.find("method " + method + ")"), std::string::npos)
            << "plan says " << method << "; stdout: " << r[i].out;
        for (const char* s : {"per image", "per pixel", "ops per pixel"})
            EXPECT_NE(r[i].err.find(s), std::string::npos) << "no '" << s << "': " << r[i].err;
        EXPECT_NE(r[i].out.find("wrote " + outs[i]), std::string::npos) << r[i].out;
        EXPECT_EQ(r[i].out.find("per pixel"), std::string::npos)
            << "the plan belongs on stderr: " << r[i].out;
        // Every plan line says something after its label.
        std::size_t start = 0;
        while (start < r[i].err.size()) {
            const auto end = r[i].err.find('\n', start);
            const std::string line = r[i].err.substr(start, end - start);
            EXPECT_EQ(line.find(": ;"), std::string::npos) << "empty item in: " << line;
            EXPECT_FALSE(!line.empty() && line.back() == ':') << "empty item in: " << line;
            if (end == std::string::npos) break;
            start = end + 1;
        }
    }
    EXPECT_EQ(r[0].err.find("diffuse only"), std::string::npos) << r[0].err;
    EXPECT_NE(r[0].err.find("specular"), std::string::npos) << r[0].err;
    EXPECT_NE(r[1].err.find("diffuse only"), std::string::npos) << r[1].err;
    EXPECT_NE(r[2].err.find("L from the light position"), std::string::npos) << r[2].err;
    EXPECT_NE(r[3].err.find("tolerance"), std::string::npos) << "auto says why: " << r[3].err;
    // Without --explain nothing is printed on stderr (the method runs tested
    // that); with ks 0 the preview has no highlight, so it is not brighter.
    EXPECT_LE(mean_rgb(load(diffuse)), mean_rgb(load(plain)));
}

// The reproduction end to end: a sphere at --shininess 10000 with
// --tolerance 0.02. tbn's real error there is above 0.02, so auto must not
// take it (it did, from an error measured at n = 64); what it takes meets
// 0.02 against the reference (float EXR: linear values, 255 = one level),
// and --explain names the shininess. A normal-map input to polar-lut is
// stored as 16-bit angles first, and --explain says what that costs.
TEST(CliShade, AutoHonoursTheToleranceAtHighShininess) {
    const std::string dir = test::temp_dir("shade_auto_truth");
    const Args scene{"--geometry", "sphere", "--shininess", "10000", "--depth", "float"};
    auto with = [](Args a, const Args& more) {
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    const std::string ref = dir + "/ref.exr", tbn = dir + "/tbn.exr", autom = dir + "/auto.exr",
                      lut = dir + "/lut.exr";
    const auto r = run_all({
        shade(ref, with(scene, {"--method", "reference"})),
        shade(tbn, with(scene, {"--method", "tbn"})),
        shade(autom, with(scene,
                          {
                              "--method",
                              "auto",
                              "--tolerance",
                              "0.02",
                              "--explain",
                          })),
        shade(lut, with(scene, {"--method", "polar-lut", "--explain"})),
    });
    for (const auto& x : r)
        ASSERT_EQ(x.exit_code, 0) << x.err;
    const LoadedImage reference = load(ref);
    const double tbn_err = level_diff(load(tbn), reference, 255.0).max;
    const double auto_err = level_diff(load(autom), reference, 255.0).max;
    EXPECT_LE(auto_err, 0.02) << r[2].err;
    EXPECT_GT(tbn_err, 0.02) << "the scene no longer separates tbn from the tolerance";
    EXPECT_EQ(r[2].err.find("plan: method tbn"), std::string::npos) << r[2].err;
    EXPECT_NE(r[2].err.find("n = 10000"), std::string::npos) << r[2].err;
    EXPECT_NE(r[3].err.find("16-bit polar angles"), std::string::npos) << r[3].err;
    EXPECT_NE(r[3].err.find("storage error"), std::string::npos) << r[3].err;
}

// A flat map (every texel +Z) shades as the bare geometry: with kd 1, ks 0
// and no ambient, the linear output is I * max(0, Ng . L) with Ng the
// geometric normal and L toward the light, on each geometry, for directional
// and point lights, framed as shade.hpp says (the unit sphere and cylinder
// seen from +Z with a 5% margin; the plane fills the image); outside the
// object the --background colour, linear. This pins orientation (which side
// is lit), framing and the light model end to end.
TEST(CliShade, FlatMapShadesAsTheGeometry) {
    const std::string dir = test::temp_dir("shade_flat");
    const std::string flat = dir + "/flat.exr";
    {
        PixelBuffer px(PixelType::f32, 8, 8, 3);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                float* t = px.row<float>(y) + 3 * x;
                t[0] = 0.0f, t[1] = 0.0f, t[2] = 1.0f;
            }
        WriteOptions o;
        o.type = PixelType::f32;
        const Status st = write_image(flat, px, o);
        ASSERT_TRUE(st.ok()) << st.message();
    }
    struct Case {
        std::string name, geometry, light_type;
        double lx, ly, lz, intensity;
        std::string method;
    };
    const std::vector<Case> cases{
        {"plane_dir", "plane", "directional", -0.4, 0.5, 1.0, 1.0, "auto"},
        {"plane_point", "plane", "point", 0.5, -0.5, 1.5, 2.0, "reference"},
        {"sphere_dir", "sphere", "directional", 1.0, 0.5, 1.0, 1.0, "auto"},
        {"sphere_dir_ref", "sphere", "directional", -0.3, -1.0, 0.6, 1.0, "reference"},
        {"cylinder_point", "cylinder", "point", 2.0, 1.0, 3.0, 1.5, "auto"},
    };
    auto num = [](double v) {
        std::string t = std::to_string(v);
        return t;
    };
    std::vector<Args> runs;
    for (const Case& c : cases)
        runs.push_back({"shade",
                        flat,
                        "-o",
                        dir + "/" + c.name + ".exr",
                        "--size",
                        "48x48",
                        "--depth",
                        "float",
                        "--geometry",
                        c.geometry,
                        "--light-type",
                        c.light_type,
                        "--light",
                        num(c.lx) + "," + num(c.ly) + "," + num(c.lz),
                        "--intensity",
                        num(c.intensity),
                        "--kd",
                        "1",
                        "--ks",
                        "0",
                        "--ambient",
                        "0",
                        "--background",
                        "0.1,0.2,0.3",
                        "--method",
                        c.method,
                        "-q"});
    const auto r = run_all(runs);
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const Case& c = cases[i];
        SCOPED_TRACE(c.name);
        const std::string out = dir + "/" + c.name + ".exr";
        expect_success(r[i], out);
        if (!fs::exists(out)) continue;
        const LoadedImage img = load(out);
        ASSERT_EQ(img.pixels.width(), 48);
        ASSERT_EQ(img.pixels.height(), 48);
        double worst = 0, lit_left = 0, lit_right = 0;
        long background = 0, wrong_background = 0;
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 48; ++x) {
                const double fx = (x + 0.5) / 48, fy = (y + 0.5) / 48;
                double p[3] = {0, 0, 0}, n[3] = {0, 0, 1};
                bool covered = true, edge = false;
                if (c.geometry == "plane") {
                    p[0] = fx * 2 - 1;
                    p[1] = 1 - fy * 2;
                } else {
                    const double X = (fx * 2 - 1) * 1.05, Y = (1 - fy * 2) * 1.05;
                    if (c.geometry == "sphere") {
                        const double r2 = X * X + Y * Y;
                        covered = r2 < 1;
                        edge = std::abs(r2 - 1) < 1e-3;
                        const double Z = std::sqrt(std::max(0.0, 1 - r2));
                        p[0] = n[0] = X, p[1] = n[1] = Y, p[2] = n[2] = Z;
                    } else {
                        covered = std::abs(X) < 1 && std::abs(Y) <= 1;
                        edge = std::abs(std::abs(X) - 1) < 1e-3 || std::abs(std::abs(Y) - 1) < 1e-3;
                        const double Z = std::sqrt(std::max(0.0, 1 - X * X));
                        p[0] = n[0] = X, p[1] = Y, p[2] = n[2] = Z;
                        n[1] = 0;
                    }
                }
                if (edge) continue;
                if (!covered) {
                    ++background;
                    const double want[3] = {0.1, 0.2, 0.3};
                    for (int k = 0; k < 3; ++k)
                        if (std::abs(sample(img, x, y, k) - want[k]) > 1e-6) ++wrong_background;
                    continue;
                }
                double l[3] = {c.lx, c.ly, c.lz};
                if (c.light_type == "point")
                    for (int k = 0; k < 3; ++k)
                        l[k] -= p[k];
                const double len = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
                const double want =
                    c.intensity * std::max(0.0, (n[0] * l[0] + n[1] * l[1] + n[2] * l[2]) / len);
                for (int k = 0; k < 3; ++k)
                    worst = std::max(worst, std::abs(sample(img, x, y, k) - want));
                (x < 24 ? lit_left : lit_right) += sample(img, x, y, 0);
            }
        EXPECT_LE(worst, 1e-4) << "largest difference from I max(0, Ng.L)";
        EXPECT_EQ(wrong_background, 0) << "of " << background << " background pixels";
        if (c.geometry == "plane") {
            EXPECT_EQ(background, 0);
        } else {
            EXPECT_GT(background, 0);
        }
        if (c.lx > 0.5) {
            EXPECT_GT(lit_right, lit_left) << "a light at +X lights the right side";
        }
    }
}

// --background transparent: RGBA, alpha 0 outside the sphere and 1 on it,
// the colour on the sphere as in the opaque preview; also in EXR.
TEST(CliShade, TransparentBackgroundGivesAlphaZeroOutsideTheSphere) {
    const std::string dir = test::temp_dir("shade_transparent");
    const std::string opaque = dir + "/opaque.png", clear = dir + "/clear.png",
                      clear_exr = dir + "/clear.exr";
    const Args sphere{"--geometry", "sphere", "-q"};
    auto with = [](Args a, const Args& more) {
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    const auto r =
        run_all({shade(opaque, sphere), shade(clear, with(sphere, {"--background", "transparent"})),
                 shade(clear_exr, with(sphere, {"--background", "transparent"}))});
    expect_success(r[0], opaque);
    expect_success(r[1], clear);
    expect_success(r[2], clear_exr);
    const LoadedImage o = load(opaque), t = load(clear), e = load(clear_exr);
    EXPECT_EQ(o.info.channels, 3);
    ASSERT_EQ(t.info.channels, 4);
    EXPECT_EQ(t.info.alpha_channel, 3);
    ASSERT_EQ(e.info.channels, 4);
    ASSERT_EQ(t.pixels.width(), 64);
    ASSERT_EQ(o.pixels.width(), 64);
    long outside = 0, inside_mismatch = 0, other_alpha = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const float a = t.pixels.at(x, y, 3);
            if (a == 0.0f) {
                ++outside;
            } else if (a == 1.0f) {
                for (int c = 0; c < 3; ++c)
                    if (t.pixels.at(x, y, c) != o.pixels.at(x, y, c)) ++inside_mismatch;
            } else {
                ++other_alpha;
            }
            EXPECT_EQ(e.pixels.at(x, y, 3), a) << x << "," << y;
        }
    for (auto [x, y] : {std::pair{0, 0}, {63, 0}, {0, 63}, {63, 63}})
        EXPECT_EQ(t.pixels.at(x, y, 3), 0.0f) << "corner " << x << "," << y;
    EXPECT_EQ(t.pixels.at(32, 32, 3), 1.0f) << "centre";
    EXPECT_EQ(other_alpha, 0) << "nearest lookup: a pixel is on the sphere or not";
    EXPECT_EQ(inside_mismatch, 0);
    // The unit sphere framed with a 5% margin covers pi / (4 * 1.05^2) of it.
    const double outside_fraction = static_cast<double>(outside) / (64 * 64);
    EXPECT_NEAR(outside_fraction, 1.0 - 3.14159265 / (4 * 1.05 * 1.05), 0.02);
}

// --depth 16 and .exr: the sample types asked for, the same picture as the
// 8-bit preview (16 bits within 1 8-bit level; the EXR is linear: sRGB-encoded
// it gives the 8-bit codes within 1 level), default colour spaces in the
// provenance.
TEST(CliShade, SixteenBitAndExrOutputs) {
    const std::string dir = test::temp_dir("shade_depths");
    const std::string p8 = dir + "/p8.png", p16 = dir + "/p16.png", half = dir + "/half.exr",
                      flt = dir + "/float.exr", t16 = dir + "/t16.tif";
    const Args scene{"--geometry", "cylinder", "--light-type", "point", "--light", "2,1,3"};
    auto with = [](Args a, const Args& more) {
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    const auto r = run_all({shade(p8, scene), shade(p16, with(scene, {"--depth", "16"})),
                            shade(half, scene), shade(flt, with(scene, {"--depth", "float"})),
                            shade(t16, with(scene, {"--depth", "16"}))});
    expect_success(r[0], p8);
    expect_success(r[1], p16);
    expect_success(r[2], half);
    expect_success(r[3], flt);
    expect_success(r[4], t16);
    EXPECT_NE(r[1].out.find("16-bit"), std::string::npos) << r[1].out;
    EXPECT_NE(r[2].out.find("half"), std::string::npos) << r[2].out;
    const LoadedImage i8 = load(p8), i16 = load(p16), ih = load(half), ifl = load(flt),
                      it16 = load(t16);
    EXPECT_EQ(i8.info.type, PixelType::u8);
    EXPECT_EQ(i16.info.type, PixelType::u16);
    EXPECT_EQ(it16.info.type, PixelType::u16);
    EXPECT_EQ(ih.info.type, PixelType::f16);
    EXPECT_EQ(ifl.info.type, PixelType::f32);
    for (const LoadedImage* i : {&i8, &i16, &ih, &ifl, &it16}) {
        EXPECT_EQ(i->info.channels, 3);
        EXPECT_EQ(i->info.width, 64);
        EXPECT_EQ(i->info.height, 64);
    }
    EXPECT_GT(spread(i8, 255), 60);
    EXPECT_LE(level_diff(i16, i8, 255.0).max, 1.0 + 1e-6);
    EXPECT_EQ(level_diff(i16, it16, 65535.0).max, 0.0) << "PNG and TIFF hold the same codes";
    EXPECT_GT(level_diff(i16, i8, 65535.0).differing, 0) << "16 bits carry more than 8";
    EXPECT_LE(max_levels_vs_linear(i8, ifl, srgb_encode), 1.0 + 1e-6);
    // Half float: 11 significant bits.
    double worst_half = 0;
    bool finite = true;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) {
                const double f = ifl.pixels.at(x, y, c), h = ih.pixels.at(x, y, c);
                finite = finite && std::isfinite(f) && std::isfinite(h);
                worst_half = std::max(worst_half, std::abs(f - h) / std::max(std::abs(f), 1e-3));
            }
    EXPECT_TRUE(finite);
    EXPECT_LE(worst_half, 1.0 / 1024);
    EXPECT_TRUE(records_colorspace(i8, "sRGB texture"));
    EXPECT_TRUE(records_colorspace(i16, "sRGB texture"));
}

// --ocio-config with the test config: its own space names work as
// --output-colorspace, and they are what the run used: gamma22 is code =
// linear^(1/2.2), srgb_tx is the built-in "sRGB texture", EXR defaults to the
// config's scene_linear (lin_rec709). The built-in config has no gamma22:
// usage error. No --albedo is given, so --albedo-colorspace must not matter.
TEST(CliShade, OcioConfigFileProvidesItsColourSpaces) {
    const std::string dir = test::temp_dir("shade_ocio");
    const std::string& cfg = test_config();
    const Args scene{"--geometry", "sphere", "--light", "0.5,0.5,1"};
    auto with = [](Args a, const Args& more) {
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    const std::string lin = dir + "/lin.exr", g22 = dir + "/g22.png", srgb_tx = dir + "/srgb.png",
                      builtin = dir + "/builtin.png", cfg_lin = dir + "/cfg_lin.exr",
                      cfg_default = dir + "/cfg_default.png";
    OutputDir d_fail("shade_ocio_builtin_fail");
    const auto r = run_all({
        shade(lin, with(scene, {"--depth", "float"})),
        shade(g22, with(scene, {"--ocio-config", cfg, "--output-colorspace", "gamma22"})),
        shade(srgb_tx, with(scene, {"--ocio-config", cfg, "--output-colorspace", "srgb_tx"})),
        shade(builtin, scene),
        shade(cfg_lin, with(scene, {"--ocio-config", cfg, "--depth", "float"})),
        shade(d_fail.out, with(scene, {"--output-colorspace", "gamma22"})),
        shade(cfg_default, with(scene, {"--ocio-config", cfg})),
    });
    expect_success(r[0], lin);
    expect_success(r[1], g22);
    expect_success(r[2], srgb_tx);
    expect_success(r[3], builtin);
    expect_success(r[4], cfg_lin);
    EXPECT_NE(r[1].out.find("gamma22"), std::string::npos) << r[1].out;
    {
        SCOPED_TRACE("gamma22 with the built-in config");
        expect_clean_failure(r[5], {{2}, {"gamma22"}, {"colour space", "colorspace"}});
        d_fail.expect_unchanged();
    }
    {
        // 8 bits without --output-colorspace, from a config that has no
        // "sRGB texture": either a space of this config is used, or a usage
        // error says to name one with --output-colorspace.
        SCOPED_TRACE("8-bit default output space with a config lacking 'sRGB texture'");
        if (r[6].exit_code == 0) {
            const LoadedImage img = load(cfg_default);
            EXPECT_TRUE(records_colorspace(img, "srgb_tx") || records_colorspace(img, "gamma22"));
        } else {
            expect_clean_failure(r[6], {{2}, {"--output-colorspace"}, {}});
            EXPECT_FALSE(fs::exists(cfg_default));
        }
    }
    if (!fs::exists(g22) || !fs::exists(lin)) return;
    const LoadedImage l = load(lin), g = load(g22), s = load(srgb_tx), b = load(builtin);
    EXPECT_LE(max_levels_vs_linear(
                  g, l, [](double v) { return std::pow(std::clamp(v, 0.0, 1.0), 1.0 / 2.2); }),
              1.0 + 1e-6);
    EXPECT_EQ(level_diff(s, b, 255.0).max, 0.0) << "srgb_tx is the built-in sRGB texture";
    EXPECT_GE(level_diff(g, s, 255.0).max, 3.0) << "gamma 2.2 is not the sRGB curve";
    EXPECT_TRUE(records_colorspace(g, "gamma22"));
    if (!fs::exists(cfg_lin)) return;
    const LoadedImage cl = load(cfg_lin);
    // Written at all, so the default was this config's scene_linear (the
    // built-in name "Linear Rec.709" is not in it); both are the reference.
    EXPECT_LE(level_diff(cl, l, 1.0).max, 1e-6) << "the same linear values";
}

// $OCIO names the config when --ocio-config is not given; --ocio-config wins
// over it.
TEST(CliShade, OcioEnvironmentVariableIsHonoured) {
    const std::string dir = test::temp_dir("shade_ocio_env");
    const std::string& cfg = test_config();
    auto env_value = [](const char* name) {
        const char* v = std::getenv(name);
        return v ? std::optional<std::string>(v) : std::nullopt;
    };
    const std::optional<std::string> original = env_value("OCIO");
    const std::string via_env = dir + "/env.png", via_option = dir + "/option.png",
                      explicit_wins = dir + "/explicit.png";
    OutputDir d_builtin_name("shade_ocio_env_builtin_name");
    OutputDir d_missing("shade_ocio_env_missing");
    {
        const ScopedEnv env("OCIO", cfg);
        const auto r = run_all({
            shade(via_env, {"--output-colorspace", "gamma22"}),
            shade(d_builtin_name.out, {"--output-colorspace", "sRGB texture"}),
        });
        expect_success(r[0], via_env);
        SCOPED_TRACE("a built-in space name under $OCIO");
        expect_clean_failure(r[1], {{2}, {"sRGB texture"}, {"colour space", "colorspace"}});
        d_builtin_name.expect_unchanged();
    }
    {
        const ScopedEnv env("OCIO", dir + "/no-such-config.ocio");
        const auto r = run_all({
            shade(d_missing.out),
            shade(explicit_wins, {"--ocio-config", cfg, "--output-colorspace", "gamma22"}),
        });
        SCOPED_TRACE("$OCIO names a missing file");
        expect_clean_failure(r[0], {{3}, {"no-such-config.ocio"}, {}});
        d_missing.expect_unchanged();
        expect_success(r[1], explicit_wins);
    }
    EXPECT_EQ(env_value("OCIO"), original) << "$OCIO restored";
    const RunResult opt =
        run_bumpkit(shade(via_option, {"--ocio-config", cfg, "--output-colorspace", "gamma22"}));
    expect_success(opt, via_option);
    if (!fs::exists(via_env) || !fs::exists(via_option)) return;
    EXPECT_EQ(level_diff(load(via_env), load(via_option), 255.0).max, 0.0);
    if (fs::exists(explicit_wins)) {
        EXPECT_EQ(level_diff(load(explicit_wins), load(via_option), 255.0).max, 0.0);
    }
}

// --albedo multiplies the diffuse and ambient terms by the colour texture
// converted from --albedo-colorspace to linear: an albedo <= 1 never
// brightens, sRGB-decoded texels are darker than the same codes read as data
// (Raw), and Raw is not converted at all (as if already linear). --gloss (data)
// scales ks: no effect with ks 0, never brightens otherwise.
TEST(CliShade, AlbedoColourSpaceAndGlossChangeTheOutput) {
    const std::string dir = test::temp_dir("shade_albedo");
    const std::string none = dir + "/none.png", srgb = dir + "/srgb.png", raw = dir + "/raw.png",
                      linear = dir + "/linear.png", nogloss = dir + "/nogloss.png",
                      gloss = dir + "/gloss.png", d0 = dir + "/d0.png", d0g = dir + "/d0g.png";
    const Args broad{"--shininess", "8", "--ks", "0.6"};
    auto with = [](Args a, const Args& more) {
        a.insert(a.end(), more.begin(), more.end());
        return a;
    };
    const auto r = run_all({
        shade(none),
        shade(srgb, {"--albedo", wood_albedo()}),
        shade(raw, {"--albedo", wood_albedo(), "--albedo-colorspace", "Raw"}),
        shade(linear, {"--albedo", wood_albedo(), "--albedo-colorspace", "Linear Rec.709"}),
        shade(nogloss, broad),
        shade(gloss, with(broad, {"--gloss", wood_gloss()})),
        shade(d0, {"--ks", "0"}),
        shade(d0g, {"--ks", "0", "--gloss", wood_gloss()}),
    });
    const std::vector<std::string> outs{none, srgb, raw, linear, nogloss, gloss, d0, d0g};
    for (std::size_t i = 0; i < outs.size(); ++i) {
        SCOPED_TRACE(outs[i]);
        expect_success(r[i], outs[i], /*stderr_ok=*/false);
    }
    const LoadedImage n = load(none), s = load(srgb), w = load(raw), l = load(linear);
    ASSERT_EQ(n.pixels.width(), 64);
    const LevelDiff sn = level_diff(s, n, 255.0), sw = level_diff(s, w, 255.0);
    EXPECT_GE(sn.max, 20.0) << "the albedo changes the preview";
    EXPECT_GE(sw.max, 10.0) << "--albedo-colorspace changes the preview";
    EXPECT_EQ(level_diff(w, l, 255.0).max, 0.0) << "Raw albedo is used as is";
    long brighter_than_none = 0, srgb_brighter_than_raw = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) {
                // One level of slack for rounding at equality (albedo 255 = 1.0).
                if (sample(s, x, y, c) * 255 > sample(n, x, y, c) * 255 + 1.0 + 1e-6)
                    ++brighter_than_none;
                if (sample(s, x, y, c) * 255 > sample(w, x, y, c) * 255 + 1.0 + 1e-6)
                    ++srgb_brighter_than_raw;
            }
    EXPECT_EQ(brighter_than_none, 0);
    EXPECT_EQ(srgb_brighter_than_raw, 0);
    EXPECT_LT(mean_rgb(s) * 255, mean_rgb(w) * 255 - 5);
    EXPECT_LT(mean_rgb(w) * 255, mean_rgb(n) * 255 - 5);

    const LoadedImage ng = load(nogloss), g = load(gloss);
    const LevelDiff gd = level_diff(g, ng, 255.0);
    EXPECT_GE(gd.max, 2.0) << "the gloss map scales the highlight";
    EXPECT_LE(mean_rgb(g), mean_rgb(ng));
    EXPECT_EQ(level_diff(load(d0), load(d0g), 255.0).max, 0.0) << "no specular, no gloss effect";
}

// The preview carries provenance: bumpkit:command = shade, the version, and
// the resolved method, geometry and colour space in the parameters, in PNG
// and in EXR.
TEST(CliShade, OutputCarriesProvenance) {
    const std::string dir = test::temp_dir("shade_provenance");
    const std::string png = dir + "/p.png", exr = dir + "/p.exr";
    const auto r = run_all({shade(png, {"--geometry", "sphere", "--method", "reference"}),
                            shade(exr, {"--geometry", "cylinder", "--method", "polar-lut"})});
    expect_success(r[0], png);
    expect_success(r[1], exr);
    const LoadedImage p = load(png), e = load(exr);
    for (const LoadedImage* i : {&p, &e}) {
        EXPECT_EQ(i->info.attribute("bumpkit:command"), "shade");
        EXPECT_EQ(i->info.attribute("bumpkit:version"), BUMPKIT_VERSION_STRING);
        EXPECT_EQ(i->info.attribute("Software"), std::string("bumpkit ") + BUMPKIT_VERSION_STRING);
        EXPECT_EQ(i->info.attribute("ImageDescription").rfind("bumpkit shade ", 0), 0u)
            << i->info.attribute("ImageDescription");
        EXPECT_EQ(i->info.attribute("DateTime"), "") << "no wall-clock time";
    }
    const std::string pp = p.info.attribute("bumpkit:settings"),
                      ep = e.info.attribute("bumpkit:settings");
    for (const char* s : {"method=reference", "geometry=sphere"})
        EXPECT_NE(pp.find(s), std::string::npos) << s << " in '" << pp << "'";
    for (const char* s : {"method=polar-lut", "geometry=cylinder"})
        EXPECT_NE(ep.find(s), std::string::npos) << s << " in '" << ep << "'";
    EXPECT_TRUE(records_colorspace(p, "sRGB texture"));
}

// Deterministic: byte-identical for any thread count and SIMD setting, with
// every per-pixel input in play (frame, point light, perspective, albedo,
// gloss, two lights).
TEST(CliShade, ByteIdenticalForEveryThreadCountAndSimdSetting) {
    const std::string dir = test::temp_dir("shade_determinism");
    const Args scene{"--geometry", "sphere",     "--light-type", "point",      "--light",
                     "1.5,1,2.5",  "--light",    "-2,0.5,2",     "--albedo",   wood_albedo(),
                     "--gloss",    wood_gloss(), "--projection", "perspective"};
    const std::vector<Args> variants{{"--threads", "1"}, {"--threads", "3"}, {"--simd", "off"}};
    for (const std::string m : {"auto", "polar-lut"}) {
        std::vector<Args> runs;
        for (std::size_t i = 0; i < variants.size(); ++i) {
            Args a = scene;
            a.insert(a.end(), variants[i].begin(), variants[i].end());
            a.insert(a.end(), {"--method", m});
            runs.push_back(shade(dir + "/" + m + std::to_string(i) + ".png", a));
        }
        const auto r = run_all(runs);
        const std::string first = read_bytes(dir + "/" + m + "0.png");
        for (std::size_t i = 0; i < variants.size(); ++i) {
            SCOPED_TRACE(m + " " + join(variants[i]));
            expect_success(r[i], dir + "/" + m + std::to_string(i) + ".png");
            EXPECT_FALSE(first.empty());
            EXPECT_TRUE(read_bytes(dir + "/" + m + std::to_string(i) + ".png") == first);
        }
    }
}

// ===========================================================================
// bad inputs
// ===========================================================================

// Option values and combinations that cannot work: usage errors (exit 2).
TEST(CliShadeBad, UsageErrors) {
    struct Case {
        std::string label;
        Args extra;
        std::vector<std::string> all_of, any_of;
        std::string file = "preview.png";
    };
    const std::vector<Case> cases{
        {"--light with 2 values", {"--light", "1,2"}, {"--light"}, {"1,2"}},
        {"--light 0,0,0", {"--light", "0,0,0"}, {"light"}, {"zero", "non-zero"}},
        {"--view 0,0,0", {"--view", "0,0,0"}, {"--view"}, {"zero", "non-zero"}},
        {"--shininess -1", {"--shininess", "-1"}, {"--shininess"}, {"-1"}},
        {"--shininess 0", {"--shininess", "0"}, {"--shininess"}, {"0"}},
        {"--kd -1", {"--kd", "-1"}, {"--kd"}, {"-1"}},
        {"--ks -0.1", {"--ks", "-0.1"}, {"--ks"}, {"-0.1"}},
        {"--lut-size 1000", {"--lut-size", "1000"}, {"1000"}, {"power of two"}},
        {"--method fancy", {"--method", "fancy"}, {"--method", "fancy"}, {}},
        {"--tile 0,1", {"--tile", "0,1"}, {"--tile"}, {"positive"}},
        {"--size 0x10", {"--size", "0x10"}, {"--size"}, {"0x10"}},
        {"--size 100000x10", {"--size", "100000x10"}, {"--size"}, {"100000x10"}},
        {"--intensity 3 times for 2 lights",
         {"--light", "1,1,1", "--light", "-1,1,1", "--intensity", "1", "--intensity", "2",
          "--intensity", "3"},
         {"--intensity"},
         {"2 lights", "once per"}},
        {"--light-color 3 times for 2 lights",
         {"--light", "1,1,1", "--light", "-1,1,1", "--light-color", "1", "--light-color", "1",
          "--light-color", "1"},
         {"--light-color"},
         {"2 lights", "once per"}},
        {"point light, perspective, --distance 0.5",
         {"--light-type", "point", "--light", "0,0,3", "--projection", "perspective", "--distance",
          "0.5"},
         {"--distance"},
         {"0.5"}},
        {"--output-colorspace unknown",
         {"--output-colorspace", "no-such-space"},
         {"no-such-space"},
         {"colour space", "colorspace"}},
        {"--albedo-colorspace unknown",
         {"--albedo", wood_albedo(), "--albedo-colorspace", "no-such-space"},
         {"no-such-space"},
         {"colour space", "colorspace"}},
        {"--depth half into PNG", {"--depth", "half"}, {"half"}, {"8", "16", "exr"}},
        {"--depth 16 into JPEG", {"--depth", "16"}, {"16"}, {"8"}, "preview.jpg"},
        {"unknown output format", {}, {"preview.xyz"}, {}, "preview.xyz"},
    };
    std::vector<OutputDir> dirs;
    dirs.reserve(cases.size());
    for (std::size_t i = 0; i < cases.size(); ++i)
        dirs.emplace_back("shade_usage_" + std::to_string(i), cases[i].file);
    std::vector<BadRun> runs;
    for (std::size_t i = 0; i < cases.size(); ++i)
        runs.push_back({cases[i].label,
                        shade(dirs[i].out, cases[i].extra),
                        {{2}, cases[i].all_of, cases[i].any_of},
                        &dirs[i]});
    expect_all_refused(runs);
}

// Inputs that cannot be used: missing or unusable files (exit 3), the output
// naming an input (exit 4).
TEST(CliShadeBad, InputAndOutputErrors) {
    const std::string in_dir = test::temp_dir("shade_bad_inputs");
    // A 1-channel image (no RGB to use as albedo).
    const std::string grey = in_dir + "/grey.png";
    {
        PixelBuffer px(PixelType::u8, 8, 8, 1);
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x)
                px.row<std::uint8_t>(y)[x] = static_cast<std::uint8_t>(30 * x + y);
        WriteOptions o;
        o.type = PixelType::u8;
        const Status s = write_image(grey, px, o);
        ASSERT_TRUE(s.ok()) << s.message();
    }
    const std::string malformed = in_dir + "/malformed.ocio";
    write_bytes(malformed,
                "ocio_profile_version: 2\nroles: [scene_linear: lin\ncolorspaces:\n  - !<Colo\n");
    const std::string missing_cfg = in_dir + "/missing.ocio";
    const std::string missing_albedo = in_dir + "/missing_albedo.png";
    const std::string bad_table =
        tampered_polar_map(in_dir + "/bad_table.png", "bumpkit:polar:table_size", "12345");
    const std::string bad_param = tampered_polar_map(
        in_dir + "/bad_param.png", "bumpkit:polar:parameterization", "octahedral");
    const std::string bad_bits =
        tampered_polar_map(in_dir + "/bad_bits.png", "bumpkit:polar:bits", "9");

    OutputDir d_alb("shade_bad_albedo_missing"), d_grey("shade_bad_albedo_grey"),
        d_cfg("shade_bad_cfg_missing"), d_yaml("shade_bad_cfg_malformed"),
        d_table("shade_bad_polar_table"), d_param("shade_bad_polar_param"),
        d_bits("shade_bad_polar_bits"), d_gloss("shade_bad_gloss_missing"),
        d_in("shade_bad_input_missing"), d_self("shade_bad_output_is_albedo");
    // The output names the albedo input: refused, the albedo untouched.
    const std::string self_albedo = d_self.dir + "/albedo.png";
    fs::copy_file(wood_albedo(), self_albedo);
    d_self.before = snapshot(d_self.dir);
    auto polar_run = [](const std::string& in, const std::string& out) {
        return Args{"shade", in, "-o", out, "--size", "64x64"};
    };
    expect_all_refused({
        {"--albedo missing",
         shade(d_alb.out, {"--albedo", missing_albedo}),
         {{3}, {missing_albedo}, {"no such file", "not found", "cannot open"}},
         &d_alb},
        {"--albedo with 1 channel",
         shade(d_grey.out, {"--albedo", grey}),
         {{3}, {grey}, {"channel", "RGB"}},
         &d_grey},
        {"--ocio-config missing",
         shade(d_cfg.out, {"--ocio-config", missing_cfg}),
         {{3}, {missing_cfg}, {}},
         &d_cfg},
        {"--ocio-config malformed YAML",
         shade(d_yaml.out, {"--ocio-config", malformed}),
         {{3}, {malformed}, {}},
         &d_yaml},
        {"polar map, table_size tampered",
         polar_run(bad_table, d_table.out),
         {{3}, {bad_table}, {"table_size", "12345"}},
         &d_table},
        {"polar map, parameterization tampered",
         polar_run(bad_param, d_param.out),
         {{3}, {bad_param}, {"parameterization", "octahedral"}},
         &d_param},
        {"polar map, bits tampered",
         polar_run(bad_bits, d_bits.out),
         {{3}, {bad_bits}, {"bit"}},
         &d_bits},
        {"--gloss missing",
         shade(d_gloss.out, {"--gloss", in_dir + "/missing_gloss.png"}),
         {{3}, {"missing_gloss.png"}, {}},
         &d_gloss},
        {"input missing",
         {"shade", in_dir + "/missing_nm.png", "-o", d_in.out},
         {{3}, {"missing_nm.png"}, {}},
         &d_in},
        {"output is the albedo",
         shade(self_albedo, {"--albedo", self_albedo}),
         // README lists "the output is an input" under 4; test_cli_bad_input.cpp
         // holds from-height to 2 (refused before any work). Either is accepted.
         {{2, 4}, {self_albedo}, {"input"}},
         &d_self},
    });
}

// --compression (issue 15, target 6: a preview written at PNG level 1):
// smaller effort, the same pixels; out of range is a usage error.
TEST(CliShade, CompressionChangesTheBytesNotThePixels) {
    const std::string dir = temp_dir("shade_compression");
    const std::string n = dir + "/n.png";
    ASSERT_EQ(
        run_bumpkit({"synth", "--size", "128", "then", "from-height", "-o", n, "-q"}).exit_code, 0);
    const auto r = run_all({{"shade", n, "-o", dir + "/six.png", "-q"},
                            {"shade", n, "-o", dir + "/one.png", "-q", "--compression", "1"},
                            {"shade", n, "-o", dir + "/bad.png", "--compression", "12"}});
    ASSERT_EQ(r[0].exit_code, 0) << r[0].err;
    ASSERT_EQ(r[1].exit_code, 0) << r[1].err;
    EXPECT_NE(read_bytes(dir + "/six.png"), read_bytes(dir + "/one.png"));
    const auto c = run_bumpkit(
        {"compare", dir + "/six.png", dir + "/one.png", "--as", "image", "--tolerance", "0"});
    EXPECT_EQ(c.exit_code, 0) << c.out << c.err;
    expect_clean_failure(r[2], {{2}, {"--compression"}, {}});
}

// Issue 17, item 13: the CLI reads --auto-table and hands the library its
// text (the library reads no file); library errors name option fields and
// the CLI prints the flags (--view, --auto-table).
TEST(CliShade, TheCliReadsTheAutoTableAndNamesFlagsInLibraryErrors) {
    const std::string dir = test::temp_dir("cli_shade_boundary");
    const std::string n = dir + "/n.png";
    ASSERT_EQ(test::run_bumpkit({"synth", "-o", dir + "/h.png", "--size", "16", "-q"}).exit_code,
              0);
    ASSERT_EQ(test::run_bumpkit({"from-height", dir + "/h.png", "-o", n, "-q"}).exit_code, 0);
    const std::string missing = dir + "/missing.csv", bad = dir + "/bad.csv";
    test::write_bytes(bad, "plane-dir,64,fancy,0,linear,float,1,1,1\n");
    const std::vector<test::Args> runs{{"shade", n, "-o", dir + "/a.png", "--auto-table", missing},
                                       {"shade", n, "-o", dir + "/b.png", "--auto-table", bad},
                                       {"shade", n, "-o", dir + "/c.png", "--view", "0,0,0"}};
    const auto r = test::run_all(runs);
    test::expect_clean_failure(r[0], {{3}, {"--auto-table", missing, "no such file"}, {}});
    test::expect_clean_failure(r[1], {{3}, {"--auto-table", bad, "line 1"}, {}});
    test::expect_clean_failure(r[2], {{2}, {"--view needs a non-zero"}, {}});
    for (const auto& run : r)
        EXPECT_EQ(run.err.find("ShadeScene::"), std::string::npos) << run.err;
}
