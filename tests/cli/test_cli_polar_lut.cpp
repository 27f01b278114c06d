// Tier 3: bumpkit polar and bumpkit lut end to end, good and bad inputs.
//
// Inputs are generated at run time with the library (write_image with
// PolarLayout::metadata(), possibly altered), except the real normal map
// testdata/wooden_planks_nm.png (8-bit RGBA, DirectX convention).
//
// Failed runs are held to the contract of tests/support/contract.hpp: the
// documented exit code (2 usage, 3 input, 4 output), exactly one stderr line
// "bumpkit: error: ..." naming the offending file where there is one, empty
// stdout, and the output folder exactly as before (no output, no temporary
// leftovers, an existing output byte-identical).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <limits>
#include <map>
#include <optional>
#include <regex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using bumpkit::test::run_bumpkit;
using bumpkit::test::RunResult;
using namespace bumpkit::test;

namespace {

using Metadata = std::vector<std::pair<std::string, std::string>>;

constexpr double kPi = 3.14159265358979323846;

// --- files -----------------------------------------------------------------

LoadedImage load(const std::string& path) {
    auto img = read_image(path);
    EXPECT_TRUE(img.ok()) << img.status().message();
    return img.ok() ? std::move(img).value() : LoadedImage{};
}

const std::string& wood_normals() {  // 600x600 RGBA8, green down
    static const std::string path = test::testdata("wooden_planks_nm.png");
    return path;
}

/// A fresh output folder holding an existing output file (which a failed run
/// must leave byte-identical), and its contents before the run.
struct OutputDir {
    std::string dir;
    std::string out;
    Snapshot before;

    OutputDir(const std::string& name, const std::string& file, bool existing = true)
        : dir(test::temp_dir(name)), out(dir + "/" + file) {
        if (existing) write_bytes(out, "an output from an earlier run\n");
        before = snapshot(dir);
    }

    void expect_unchanged() const { EXPECT_EQ(changes(before, snapshot(dir)), "") << "in " << dir; }
};

// --- runs ------------------------------------------------------------------

std::string join(const Args& v) {
    std::string out;
    for (const auto& s : v)
        out += (out.empty() ? "" : " ") + s;
    return out;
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

// --- reports ---------------------------------------------------------------

/// The forward report printed on stdout, by the JSON field names.
std::map<std::string, std::string> stdout_report(const std::string& out) {
    static const std::regex re(
        R"(b range (\S+)\)\nstorage error: max (\S+) deg, mean (\S+) deg, p99 (\S+) deg over )"
        R"((\d+) texels\nfallback \+Z: (\d+) zero-length, (\d+) NaN/Inf; below the horizon )"
        R"(\(Nz < 0\): (\d+), moved to it: (\d+)\n)");
    std::smatch m;
    std::map<std::string, std::string> r;
    if (!std::regex_search(out, m, re)) {
        ADD_FAILURE() << "stdout is not a polar report:\n" << out;
        return r;
    }
    const char* keys[] = {"b_range",         "max_deg",       "mean_deg",           "p99_deg",
                          "texels",          "fallback_zero", "fallback_nonfinite", "below_horizon",
                          "moved_to_horizon"};
    for (std::size_t i = 0; i < std::size(keys); ++i)
        r[keys[i]] = m[i + 1].str();
    return r;
}

/// The value of "key" in a flat JSON object as written (strings unquoted),
/// or nothing when the key is missing or appears twice.
std::optional<std::string> json_value(const std::string& json, const std::string& key) {
    const std::string k = "\"" + key + "\":";
    const auto at = json.find(k);
    if (at == std::string::npos || json.find(k, at + 1) != std::string::npos) return std::nullopt;
    std::size_t p = at + k.size();
    while (p < json.size() && json[p] == ' ')
        ++p;
    if (p >= json.size()) return std::nullopt;
    if (json[p] == '"') {
        const auto end = json.find('"', p + 1);
        if (end == std::string::npos) return std::nullopt;
        return json.substr(p + 1, end - p - 1);
    }
    const auto end = json.find_first_of(",}", p);
    if (end == std::string::npos) return std::nullopt;
    std::string v = json.substr(p, end - p);
    while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back())))
        v.pop_back();
    return v;
}

/// A JSON object: braces around the whole text, balanced quotes, no
/// trailing garbage.
void expect_json_object(const std::string& json) {
    std::string t = json;
    while (!t.empty() && std::isspace(static_cast<unsigned char>(t.back())))
        t.pop_back();
    ASSERT_FALSE(t.empty());
    EXPECT_EQ(t.front(), '{') << json;
    EXPECT_EQ(t.back(), '}') << json;
    EXPECT_EQ(std::count(t.begin(), t.end(), '"') % 2, 0) << json;
    EXPECT_EQ(std::count(t.begin(), t.end(), '{'), 1) << json;
    EXPECT_EQ(std::count(t.begin(), t.end(), '}'), 1) << json;
}

double to_double(const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    EXPECT_TRUE(!s.empty() && end == s.c_str() + s.size()) << "not a number: '" << s << "'";
    return v;
}

/// Checks the --json report against stdout field by field; returns the fields.
std::map<std::string, std::string> expect_json_matches_stdout(const std::string& json_path,
                                                              const RunResult& r) {
    const std::string json = read_bytes(json_path);
    expect_json_object(json);
    const auto printed = stdout_report(r.out);
    std::map<std::string, std::string> fields;
    for (const auto& [key, value] : printed) {
        const auto v = json_value(json, key);
        EXPECT_TRUE(v.has_value()) << "JSON lacks '" << key << "' (or has it twice): " << json;
        if (!v) continue;
        fields[key] = *v;
        if (key != "b_range") to_double(*v);
        EXPECT_EQ(*v, value) << key << ": JSON and stdout disagree\n" << json << "\n" << r.out;
    }
    for (const char* key : {"input", "output", "bits"})
        EXPECT_TRUE(json_value(json, key).has_value()) << key << ": " << json;
    return fields;
}

// --- normals ---------------------------------------------------------------

using Dir3 = std::array<double, 3>;

/// The texels of a normal map file as unit vectors in the file's own
/// convention: integer codes as v * 2 - 1, floats as they are; zero and
/// non-finite texels as (0, 0, 0).
std::vector<Dir3> decoded_normals(const LoadedImage& img) {
    const bool unorm = !is_float(img.info.type);
    std::vector<Dir3> out;
    for (int y = 0; y < img.pixels.height(); ++y)
        for (int x = 0; x < img.pixels.width(); ++x) {
            Dir3 v{};
            for (int c = 0; c < 3; ++c) {
                const double s = img.pixels.at(x, y, c);
                v[static_cast<std::size_t>(c)] = unorm ? s * 2.0 - 1.0 : s;
            }
            const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            if (!(len > 0.0) || !std::isfinite(len))
                v = {0, 0, 0};
            else
                for (double& c : v)
                    c /= len;
            out.push_back(v);
        }
    return out;
}

double angle_deg(const Dir3& a, const Dir3& b) {
    const Dir3 c{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    const double cross = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    return std::atan2(cross, a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * 180.0 / kPi;
}

/// Largest angle between corresponding texels; `flip_b_green` negates b's
/// green first (comparing maps of opposite conventions).
double max_angle_deg(const std::vector<Dir3>& a, std::vector<Dir3> b, bool flip_b_green = false) {
    EXPECT_EQ(a.size(), b.size());
    double worst = 0;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
        if (flip_b_green) b[i][1] = -b[i][1];
        worst = std::max(worst, angle_deg(a[i], b[i]));
    }
    return worst;
}

/// A float EXR normal map (3 channels, signed) of w x h texels.
std::string write_normal_exr(const std::string& path, int w, int h, const std::vector<Dir3>& n) {
    PixelBuffer px(PixelType::f32, w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                px.row<float>(y)[3 * x + c] = static_cast<float>(
                    n[static_cast<std::size_t>(y * w + x)][static_cast<std::size_t>(c)]);
    WriteOptions o;
    o.type = PixelType::f32;
    const Status s = write_image(path, px, o);
    EXPECT_TRUE(s.ok()) << s.message();
    return path;
}

/// Unit normals leaning up to about 50 degrees off +Z, all with Nz > 0.
std::vector<Dir3> upper_normals(int w, int h) {
    std::vector<Dir3> n;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double nx = 0.6 * std::sin(0.7 * x + 0.3 * y), ny = 0.5 * std::cos(0.4 * x - y);
            const double len = std::sqrt(nx * nx + ny * ny + 1.0);
            n.push_back({nx / len, ny / len, 1.0 / len});
        }
    return n;
}

/// A 2-channel file with the given samples (u8/u16 codes or f32) and metadata.
std::string write_two_channel(const std::string& path, PixelType type, int w, int h,
                              const std::vector<double>& samples, const Metadata& metadata) {
    PixelBuffer px(type, w, h, 2);
    for (int y = 0; y < h; ++y)
        for (int i = 0; i < 2 * w; ++i) {
            const double v = samples[static_cast<std::size_t>(y * 2 * w + i)];
            if (type == PixelType::u8)
                px.row<std::uint8_t>(y)[i] = static_cast<std::uint8_t>(v);
            else if (type == PixelType::u16)
                px.row<std::uint16_t>(y)[i] = static_cast<std::uint16_t>(v);
            else
                px.row<float>(y)[i] = static_cast<float>(v);
        }
    WriteOptions o;
    o.type = type;
    o.metadata = metadata;
    const Status s = write_image(path, px, o);
    EXPECT_TRUE(s.ok()) << s.message();
    return path;
}

Metadata layout_metadata(PolarBits bits, BRange range) {
    return PolarLayout{bits, range, YConvention::up}.metadata();
}

/// `m` with `key` set to `value` (added when missing).
Metadata with(Metadata m, const std::string& key, const std::string& value) {
    for (auto& kv : m)
        if (kv.first == key) {
            kv.second = value;
            return m;
        }
    m.emplace_back(key, value);
    return m;
}

/// A valid 16-bit, range-180 polar map of 8x8 texels (all codes legal).
std::string write_valid_polar(const std::string& path) {
    std::vector<double> codes;
    for (int i = 0; i < 8 * 8 * 2; ++i)
        codes.push_back(30000.0 + 40.0 * i);
    return write_two_channel(path, PixelType::u16, 8, 8, codes,
                             layout_metadata(PolarBits::b16, BRange::half));
}

// --- tables ----------------------------------------------------------------

std::uint32_t bits_of(float f) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    return u;
}

/// The comma-separated floats between `open` (searched after `after`) and
/// the matching closing character.
std::vector<float> numbers_in(const std::string& text, const std::string& after, char open,
                              char close) {
    std::vector<float> out;
    const auto at = text.find(after);
    if (at == std::string::npos) {
        ADD_FAILURE() << "no '" << after << "' in the table";
        return out;
    }
    const auto begin = text.find(open, at + after.size());
    const auto end = text.find(close, begin);
    if (begin == std::string::npos || end == std::string::npos) {
        ADD_FAILURE() << "no list after '" << after << "'";
        return out;
    }
    const std::string list = text.substr(begin + 1, end - begin - 1);
    const char* p = list.c_str();
    const char* const stop = p + list.size();
    while (p < stop) {
        while (p < stop && (std::isspace(static_cast<unsigned char>(*p)) || *p == ','))
            ++p;
        if (p >= stop) break;
        char* next = nullptr;
        const float v = std::strtof(p, &next);
        if (next == p) {
            ADD_FAILURE() << "not a number at '"
                          << std::string(p, static_cast<std::size_t>(
                                                std::min<std::ptrdiff_t>(20, stop - p)))
                          << "'";
            break;
        }
        out.push_back(v);
        p = next;
    }
    return out;
}

/// Same float bits as the generator's table, entry by entry.
void expect_table_bits(const std::vector<float>& got, const float* want, int size,
                       const std::string& what) {
    ASSERT_EQ(got.size(), static_cast<std::size_t>(size) + 1) << what;
    int wrong = 0;
    for (int i = 0; i <= size && wrong < 5; ++i)
        if (bits_of(got[static_cast<std::size_t>(i)]) != bits_of(want[i])) {
            ++wrong;
            ADD_FAILURE() << what << " entry " << i << ": " << got[static_cast<std::size_t>(i)]
                          << " vs " << want[i];
        }
}

SinCosTable table_of(int size) {
    auto t = SinCosTable::make(size);
    EXPECT_TRUE(t.ok()) << t.status().message();
    return std::move(t).value();
}

// --- shared runs -----------------------------------------------------------

/// The polar map file's normals as the library decodes them (Y-up frame).
std::vector<Dir3> polar_file_normals(const std::string& path) {
    const LoadedImage img = load(path);
    auto polar = polar_from_stored(img.pixels, img.info.type, img.info.attributes);
    EXPECT_TRUE(polar.ok()) << path << ": " << polar.status().message();
    if (!polar.ok()) return {};
    Image n;
    const Status s = polar_to_normals(polar.value(), Execution{}, n);
    EXPECT_TRUE(s.ok()) << s.message();
    std::vector<Dir3> out;
    for (int y = 0; y < n.height(); ++y)
        for (int x = 0; x < n.width(); ++x)
            out.push_back({n.at(x, y, 0), n.at(x, y, 1), n.at(x, y, 2)});
    return out;
}

/// One forward run over the real normal map (--y down) per --bits, each with
/// --json, made once per test process and shared by the tests below.
struct WoodRun {
    std::string bits, path, json;
    RunResult result;
};

const std::vector<WoodRun>& wood_runs() {
    static const std::vector<WoodRun> runs = [] {
        const std::string dir = test::temp_dir("polar_wood");
        std::vector<WoodRun> r{{"8", dir + "/p8.png", "", {}},
                               {"10", dir + "/p10.png", "", {}},
                               {"12", dir + "/p12.png", "", {}},
                               {"16", dir + "/p16.png", "", {}},
                               {"float", dir + "/pf.exr", "", {}}};
        std::vector<Args> args;
        for (WoodRun& w : r) {
            w.json = w.path + ".json";
            Args a{"polar", wood_normals(), "-o", w.path, "--y", "down", "--json", w.json};
            if (w.bits != "16") a.insert(a.end(), {"--bits", w.bits});  // 16 is the default
            args.push_back(a);
        }
        const auto results = run_all(args);
        for (std::size_t i = 0; i < r.size(); ++i)
            r[i].result = results[i];
        return r;
    }();
    return runs;
}

const WoodRun& wood_run(const std::string& bits) {
    for (const WoodRun& w : wood_runs())
        if (w.bits == bits) return w;
    throw std::logic_error("no run for --bits " + bits);
}

/// `bumpkit lut` runs shared by the table tests.
struct LutRun {
    std::string file;
    Args extra;
    std::string format;  ///< what the file must be read as
    int size;
    LutInterp interp;
    RunResult result;
    std::string path;
};

const std::vector<LutRun>& lut_runs() {
    static const std::vector<LutRun> runs = [] {
        const std::string dir = test::temp_dir("lut_formats");
        std::vector<LutRun> r{
            {"b.dat", {"--format", "bin"}, "bin", 256, LutInterp::linear, {}, ""},
            {"c.txt", {"--format", "c"}, "c", 256, LutInterp::linear, {}, ""},
            {"j.txt", {"--format", "json"}, "json", 256, LutInterp::linear, {}, ""},
            {"e.exr", {"--format", "exr"}, "exr", 256, LutInterp::linear, {}, ""},
            {"i.exr", {}, "exr", 64, LutInterp::nearest, {}, ""},
            {"i.bin", {}, "bin", 4, LutInterp::nearest, {}, ""},  // the smallest table
            {"i.h", {}, "c", 256, LutInterp::nearest, {}, ""},
            {"i.json", {}, "json", 4096, LutInterp::linear, {}, ""},  // all defaults
        };
        std::vector<Args> args;
        for (LutRun& l : r) {
            l.path = dir + "/" + l.file;
            Args a{"lut", "-o", l.path};
            if (l.file != "i.json")
                a.insert(a.end(), {"--size", std::to_string(l.size), "--interp",
                                   std::string(to_string(l.interp))});
            a.insert(a.end(), l.extra.begin(), l.extra.end());
            args.push_back(a);
        }
        const auto results = run_all(args);
        for (std::size_t i = 0; i < r.size(); ++i)
            r[i].result = results[i];
        return r;
    }();
    return runs;
}

}  // namespace

// ===========================================================================
// bumpkit polar: good paths
// ===========================================================================

TEST(CliPolar, WritesPolarMapOfRealNormalMap) {
    const WoodRun& w = wood_run("16");  // no --bits: the default
    const RunResult& r = w.result;
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    EXPECT_NE(r.out.find("storage error"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(w.path), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("16+16 bits"), std::string::npos) << r.out;
    // The map has no texel below the horizon, so auto picks 180.
    const auto printed = stdout_report(r.out);
    EXPECT_EQ(printed.at("b_range"), "180");
    EXPECT_EQ(printed.at("texels"), "360000");
    const LoadedImage img = load(w.path);
    EXPECT_EQ(img.info.channels, 2);
    EXPECT_EQ(img.info.type, PixelType::u16);
    EXPECT_EQ(img.info.width, 600);
    EXPECT_EQ(img.info.height, 600);
    EXPECT_EQ(img.info.attribute("bumpkit:command"), "polar");
    EXPECT_EQ(img.info.attribute("Software"), std::string("bumpkit ") + BUMPKIT_VERSION_STRING);
}

// Every --bits: the right container, self-describing metadata the library
// parses, codes in range, the storage error within the documented bound for
// the Nz >= 0 half range, and a JSON report equal to what stdout says.
TEST(CliPolar, EveryBitDepthStaysWithinItsErrorBound) {
    struct Case {
        std::string bits;
        PolarBits layout_bits;
        PixelType type;
        double bound_deg;
        std::string b_range;
    };
    const std::vector<Case> cases{
        {"8", PolarBits::b8, PixelType::u8, 0.5, "180"},
        {"10", PolarBits::b10, PixelType::u16, 0.13, "180"},
        {"12", PolarBits::b12, PixelType::u16, 0.032, "180"},
        {"16", PolarBits::b16, PixelType::u16, 0.002, "180"},
        {"float", PolarBits::f32, PixelType::f32, 1e-4, "360"},
    };
    for (const Case& c : cases) {
        const WoodRun& w = wood_run(c.bits);
        const RunResult& r = w.result;
        SCOPED_TRACE("--bits " + c.bits);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_TRUE(r.err.empty()) << r.err;
        const auto fields = expect_json_matches_stdout(w.json, r);
        EXPECT_EQ(json_value(read_bytes(w.json), "bits").value_or(""), c.bits);
        ASSERT_TRUE(fields.count("max_deg"));
        const double max_deg = to_double(fields.at("max_deg"));
        const double mean_deg = to_double(fields.at("mean_deg"));
        const double p99_deg = to_double(fields.at("p99_deg"));
        EXPECT_LE(max_deg, c.bound_deg);
        EXPECT_GT(max_deg, 0.0) << "angles are quantized (or rounded to float): some error";
        EXPECT_LE(mean_deg, p99_deg);
        EXPECT_LE(p99_deg, max_deg);
        EXPECT_EQ(fields.at("b_range"), c.b_range);
        EXPECT_EQ(fields.at("texels"), "360000");
        for (const char* k :
             {"fallback_zero", "fallback_nonfinite", "below_horizon", "moved_to_horizon"})
            EXPECT_EQ(fields.at(k), "0") << k;

        const LoadedImage img = load(w.path);
        EXPECT_EQ(img.info.channels, 2);
        EXPECT_EQ(img.info.type, c.type);
        EXPECT_EQ(img.info.width, 600);
        auto layout = PolarLayout::from_metadata(img.info.attributes);
        ASSERT_TRUE(layout.ok()) << layout.status().message();
        EXPECT_EQ(layout.value().bits, c.layout_bits);
        EXPECT_EQ(layout.value().source_y, YConvention::down);
        EXPECT_EQ(layout.value().b_range, c.b_range == "180" ? BRange::half : BRange::full);
        EXPECT_EQ(img.info.attribute("bumpkit:polar:table_size"),
                  std::to_string(layout.value().table_size()));
        // The library accepts the file as a polar map: codes in range.
        auto polar = polar_from_stored(img.pixels, img.info.type, img.info.attributes);
        ASSERT_TRUE(polar.ok()) << polar.status().message();
        if (c.type == PixelType::u16) {
            float top = 0;
            for (std::size_t k = 0; k < img.pixels.sample_count(); ++k)
                top = std::max(top, img.pixels.data()[k] * 65535.0f);
            EXPECT_LE(top, static_cast<float>((1 << layout.value().code_bits()) - 1));
        }
    }
}

// auto takes 180 when no texel has Nz < 0 and 360 otherwise; 180 forced on
// a map with such texels moves them to the horizon and says so; 360 stores
// them.
TEST(CliPolar, BRangeAutoFollowsTheHorizon) {
    const std::string dir = test::temp_dir("polar_brange");
    constexpr int w = 16, h = 16;
    const std::vector<Dir3> up = upper_normals(w, h);
    std::vector<Dir3> some_below = up;
    const std::vector<std::pair<int, Dir3>> below{
        {17, {0.6, 0.0, -0.8}}, {100, {-0.36, 0.48, -0.8}}, {255, {0.0, -0.6, -0.8}}};
    for (const auto& [i, n] : below)
        some_below[static_cast<std::size_t>(i)] = n;
    const std::string up_map = write_normal_exr(dir + "/up.exr", w, h, up);
    const std::string below_map = write_normal_exr(dir + "/below.exr", w, h, some_below);
    struct Case {
        std::string in, range, name;
        std::string want_range;
        long below, moved;
    };
    const std::vector<Case> cases{
        {up_map, "auto", "up_auto", "180", 0, 0},
        {below_map, "auto", "below_auto", "360", 3, 0},
        {below_map, "180", "below_180", "180", 3, 3},
    };
    std::vector<Args> runs;
    for (const Case& c : cases)
        runs.push_back({"polar", c.in, "-o", dir + "/" + c.name + ".png", "--bits", "16",
                        "--b-range", c.range, "--json", dir + "/" + c.name + ".json"});
    const auto results = run_all(runs);
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const Case& c = cases[i];
        SCOPED_TRACE(c.name);
        ASSERT_EQ(results[i].exit_code, 0) << results[i].err;
        const auto f = expect_json_matches_stdout(dir + "/" + c.name + ".json", results[i]);
        EXPECT_EQ(f.at("b_range"), c.want_range);
        EXPECT_EQ(f.at("below_horizon"), std::to_string(c.below));
        EXPECT_EQ(f.at("moved_to_horizon"), std::to_string(c.moved));
        const double max_deg = to_double(f.at("max_deg"));
        if (c.moved)
            EXPECT_GT(max_deg, 30.0) << "a normal 37 degrees below the horizon was moved to it";
        else
            EXPECT_LE(max_deg, c.want_range == "180" ? 0.002 : 0.004);
        const auto info = read_image_info(dir + "/" + c.name + ".png");
        ASSERT_TRUE(info.ok());
        EXPECT_EQ(info.value().attribute("bumpkit:polar:b_range"), c.want_range);
    }
    // The full range keeps the lower hemisphere; the 180 one put it on the horizon.
    const auto full = polar_file_normals(dir + "/below_auto.png");
    const auto half = polar_file_normals(dir + "/below_180.png");
    ASSERT_EQ(full.size(), some_below.size());
    ASSERT_EQ(half.size(), some_below.size());
    EXPECT_LE(max_angle_deg(full, some_below), 0.004);
    for (const auto& [i, n] : below) {
        EXPECT_LT(full[static_cast<std::size_t>(i)][2], -0.79) << "texel " << i;
        EXPECT_NEAR(half[static_cast<std::size_t>(i)][2], 0.0, 1e-4) << "texel " << i;
    }
}

// Non-finite texels are stored as the fallback +Z: a NaN texel whose z
// happens to be negative does not point below the horizon, so auto keeps
// the finer 180 range, and the report counts no texel below it.
TEST(CliPolar, BRangeAutoIgnoresNonFiniteTexels) {
    const std::string dir = test::temp_dir("polar_brange_nan");
    constexpr int w = 8, h = 8;
    std::vector<Dir3> n = upper_normals(w, h);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    n[5] = {nan, 0.0, -1.0};
    n[9] = {0.0, 0.0, -inf};
    const std::string in = write_normal_exr(dir + "/n.exr", w, h, n);
    const auto r =
        run_bumpkit({"polar", in, "-o", dir + "/p.png", "--bits", "16", "--json", dir + "/p.json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto f = expect_json_matches_stdout(dir + "/p.json", r);
    EXPECT_EQ(f.at("fallback_nonfinite"), "2");
    EXPECT_EQ(f.at("below_horizon"), "0");
    EXPECT_EQ(f.at("b_range"), "180")
        << "auto chose the full range for texels that are stored as +Z (non-finite)";
}

// Forward, then --inverse: 16 bits to a 16-bit PNG within 0.01 degrees of
// the input's decoded normals, in the input's own (DirectX) convention by
// default, --output-y up flipping green; 8 bits within 1 degree; float
// within a thousandth of a degree.
TEST(CliPolar, InverseGivesTheNormalsBack) {
    const std::string dir = test::temp_dir("polar_round");
    for (const char* bits : {"8", "16", "float"})
        ASSERT_EQ(wood_run(bits).result.exit_code, 0) << bits << ": " << wood_run(bits).result.err;
    const auto r = run_all({{"polar", "--inverse", wood_run("16").path, "-o", dir + "/n16.png"},
                            {"polar", "--inverse", wood_run("16").path, "-o", dir + "/up.png",
                             "--output-y", "up", "-q"},
                            {"polar", "--inverse", wood_run("8").path, "-o", dir + "/n8.png", "-q"},
                            {"polar", "--inverse", wood_run("float").path, "-o", dir + "/nf.exr",
                             "--depth", "float", "-q"}});
    for (const auto& x : r)
        ASSERT_EQ(x.exit_code, 0) << x.err;
    EXPECT_TRUE(r[0].err.empty()) << r[0].err;
    EXPECT_NE(r[0].out.find("encoding error"), std::string::npos) << r[0].out;
    EXPECT_NE(r[0].out.find("y down"), std::string::npos) << r[0].out;
    EXPECT_TRUE(r[1].out.empty()) << "-q: " << r[1].out;

    const auto input = decoded_normals(load(wood_normals()));
    const LoadedImage n16 = load(dir + "/n16.png");
    EXPECT_EQ(n16.info.type, PixelType::u16) << "the depth follows the 16-bit polar map";
    EXPECT_EQ(n16.info.channels, 3);
    EXPECT_EQ(n16.info.width, 600);
    EXPECT_LE(max_angle_deg(input, decoded_normals(n16)), 0.01);
    const LoadedImage up = load(dir + "/up.png");
    EXPECT_LE(max_angle_deg(input, decoded_normals(up), true), 0.01);
    EXPECT_GT(max_angle_deg(input, decoded_normals(up)), 1.0) << "--output-y up changed nothing";
    const LoadedImage n8 = load(dir + "/n8.png");
    EXPECT_EQ(n8.info.type, PixelType::u8) << "the depth follows the 8-bit polar map";
    EXPECT_LE(max_angle_deg(input, decoded_normals(n8)), 1.0);
    const LoadedImage nf = load(dir + "/nf.exr");
    EXPECT_EQ(nf.info.type, PixelType::f32);
    // Float polar maps are EXR files: their two channels must come back as (a, b),
    // whatever order the format keeps channels in.
    EXPECT_LE(max_angle_deg(input, decoded_normals(nf)), 1e-3)
        << "float polar map: are a and b read back swapped?";
}

// A map with X and Y only: --reconstruct-z rebuilds z = sqrt(1 - x^2 - y^2).
TEST(CliPolar, ReconstructZFromTwoChannelMap) {
    const std::string dir = test::temp_dir("polar_xy");
    constexpr int w = 32, h = 16;
    std::vector<double> codes;
    std::vector<Dir3> expected;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double nx = 0.55 * std::sin(0.3 * x + 0.2 * y), ny = 0.5 * std::cos(0.5 * y - x);
            const double cx = std::round((nx * 0.5 + 0.5) * 65535.0),
                         cy = std::round((ny * 0.5 + 0.5) * 65535.0);
            codes.push_back(cx);
            codes.push_back(cy);
            const double dx = cx / 65535.0 * 2.0 - 1.0, dy = cy / 65535.0 * 2.0 - 1.0;
            expected.push_back({dx, dy, std::sqrt(1.0 - dx * dx - dy * dy)});
        }
    const std::string in = write_two_channel(dir + "/xy.png", PixelType::u16, w, h, codes, {});
    const auto r = run_bumpkit(
        {"polar", in, "-o", dir + "/p.png", "--reconstruct-z", "--json", dir + "/p.json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto f = expect_json_matches_stdout(dir + "/p.json", r);
    EXPECT_LE(to_double(f.at("max_deg")), 0.002);
    EXPECT_LE(max_angle_deg(expected, polar_file_normals(dir + "/p.png")), 0.003);
}

// Zero-length and NaN/Inf texels store the fallback +Z, are counted, and
// the polar map holds no NaN.
TEST(CliPolar, ZeroAndNonFiniteTexelsFallBackToPlusZ) {
    const std::string dir = test::temp_dir("polar_fallback");
    constexpr int w = 8, h = 4;
    std::vector<Dir3> n = upper_normals(w, h);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const std::vector<std::size_t> fallback{3, 20, 6, 11, 25};
    n[3] = {0, 0, 0};
    n[20] = {-0.0, 0.0, 0.0};
    n[6] = {nan, 0.1, 0.9};
    n[11] = {inf, 0.0, 0.5};
    n[25] = {0.2, -inf, 0.7};
    const std::string in = write_normal_exr(dir + "/n.exr", w, h, n);
    const auto r = run_bumpkit(
        {"polar", in, "-o", dir + "/pf.exr", "--bits", "float", "--json", dir + "/pf.json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto f = expect_json_matches_stdout(dir + "/pf.json", r);
    EXPECT_EQ(f.at("fallback_zero"), "2");
    EXPECT_EQ(f.at("fallback_nonfinite"), "3");
    EXPECT_EQ(f.at("below_horizon"), "0");
    const double max_deg = to_double(f.at("max_deg"));
    EXPECT_TRUE(std::isfinite(max_deg));
    EXPECT_LE(max_deg, 1e-4) << "fallback texels are not part of the error";
    const LoadedImage pf = load(dir + "/pf.exr");
    for (std::size_t i = 0; i < pf.pixels.sample_count(); ++i)
        ASSERT_TRUE(std::isfinite(pf.pixels.data()[i])) << "sample " << i;
    for (std::size_t t : fallback) {
        const int x = static_cast<int>(t) % w, y = static_cast<int>(t) / w;
        EXPECT_EQ(pf.pixels.at(x, y, 0), 0.0f) << "texel " << t;
        EXPECT_EQ(pf.pixels.at(x, y, 1), 0.0f) << "texel " << t;
    }
    const auto back = polar_file_normals(dir + "/pf.exr");
    ASSERT_EQ(back.size(), n.size());
    for (std::size_t t : fallback)
        EXPECT_NEAR(back[t][2], 1.0, 1e-6) << "texel " << t << " is not +Z";
}

// Same bytes for --threads 1 and 2 (and the default, all cores) and for
// --simd auto and off, quantized and float.
TEST(CliPolar, ByteIdenticalForEveryThreadCountAndSimdSetting) {
    const std::string dir = test::temp_dir("polar_determinism");
    ASSERT_EQ(wood_run("16").result.exit_code, 0);
    ASSERT_EQ(wood_run("float").result.exit_code, 0);
    struct Case {
        std::string bits, threads, simd, out;
    };
    const std::vector<Case> cases{{"16", "1", "off", dir + "/a.png"},
                                  {"16", "2", "auto", dir + "/b.png"},
                                  {"float", "1", "off", dir + "/c.exr"}};
    std::vector<Args> runs;
    // The same command line as the reference but for the output-neutral
    // options (the key and provenance are of the options as given).
    for (const Case& c : cases) {
        Args a{"polar",     wood_normals(), "-o",     c.out,  "--y", "down",
               "--threads", c.threads,      "--simd", c.simd, "-q"};
        if (c.bits != "16") a.insert(a.end(), {"--bits", c.bits});
        runs.push_back(a);
    }
    const auto r = run_all(runs);
    for (std::size_t i = 0; i < cases.size(); ++i) {
        ASSERT_EQ(r[i].exit_code, 0) << join(runs[i]) << ": " << r[i].err;
        const std::string reference = read_bytes(wood_run(cases[i].bits).path);
        ASSERT_FALSE(reference.empty());
        EXPECT_TRUE(read_bytes(cases[i].out) == reference)
            << join(runs[i]) << ": differs from the default run";
    }
}

// ===========================================================================
// bumpkit polar: bad inputs
// ===========================================================================

// --inverse needs a polar map that describes itself consistently; anything
// else is an input error naming the file, and no output is written.
TEST(CliPolarBad, InverseRefusesMissingOrInconsistentLayout) {
    const std::string in_dir = test::temp_dir("polar_bad_meta_in");
    const Metadata good16 = layout_metadata(PolarBits::b16, BRange::half);
    const std::vector<double> codes(8 * 8 * 2, 32768.0);
    struct Meta {
        std::string name;
        Metadata metadata;
        std::vector<std::string> causes;
    };
    const std::vector<Meta> metas{
        {"table_size", with(good16, "bumpkit:polar:table_size", "65536"), {"table_size"}},
        {"parameterization",
         with(good16, "bumpkit:polar:parameterization", "a=asin(Ny) b=atan(Nx/Nz)"),
         {"parameterization"}},
        {"bits9", with(good16, "bumpkit:polar:bits", "9"), {"'9'", "bit"}},
        {"version2", with(good16, "bumpkit:polar:version", "2"), {"version"}},
        {"b_range_auto", with(good16, "bumpkit:polar:b_range", "auto"), {"b_range"}},
    };
    std::vector<OutputDir> dirs;
    dirs.reserve(metas.size() + 1);
    std::vector<BadRun> cases;
    for (const Meta& m : metas) {
        const std::string in = write_two_channel(in_dir + "/" + m.name + ".png", PixelType::u16, 8,
                                                 8, codes, m.metadata);
        dirs.emplace_back("polar_bad_meta_" + m.name, "n.png");
        cases.push_back({m.name,
                         {"polar", "--inverse", in, "-o", dirs.back().out},
                         {{3}, {in}, m.causes},
                         nullptr});
    }
    // A plain normal map: no layout metadata at all.
    dirs.emplace_back("polar_bad_meta_plain", "n.png");
    cases.push_back({"plain normal map",
                     {"polar", "--inverse", wood_normals(), "-o", dirs.back().out},
                     {{3}, {wood_normals()}, {"not a polar map", "bumpkit:polar:version"}},
                     nullptr});
    for (std::size_t i = 0; i < cases.size(); ++i)
        cases[i].dir = &dirs[i];
    expect_all_refused(cases);
}

TEST(CliPolarBad, InverseRefusesCodesOutOfRange) {
    const std::string in_dir = test::temp_dir("polar_bad_codes_in");
    // 10-bit angles stored in 16-bit samples: codes above 1023 are not angles.
    std::vector<double> codes(4 * 4 * 2, 512.0);
    codes[5] = 1024.0;
    codes[20] = 40000.0;
    const std::string over = write_two_channel(in_dir + "/over10.png", PixelType::u16, 4, 4, codes,
                                               layout_metadata(PolarBits::b10, BRange::half));
    const std::vector<double> edge(4 * 4 * 2, 1023.0);  // the largest legal 10-bit code
    const std::string ok10 = write_two_channel(in_dir + "/ok10.png", PixelType::u16, 4, 4, edge,
                                               layout_metadata(PolarBits::b10, BRange::full));

    OutputDir d_over("polar_bad_codes_over", "n.png");
    const std::string dir = test::temp_dir("polar_codes_edge");
    auto edge_run = std::async(std::launch::async, [&] {
        return run_bumpkit({"polar", "--inverse", ok10, "-o", dir + "/n.png", "-q"});
    });
    expect_all_refused({
        {"10-bit codes > 1023",
         {"polar", "--inverse", over, "-o", d_over.out},
         {{3}, {over}, {"1023", "outside", "out of range"}},
         &d_over},
    });
    // The boundary itself is legal.
    const RunResult r = edge_run.get();
    EXPECT_EQ(r.exit_code, 0) << r.err;
}

// Options and output names that cannot work: usage errors (exit 2) before
// any work, naming the output where it is the output that is refused.
TEST(CliPolarBad, UsageErrors) {
    const std::string in_dir = test::temp_dir("polar_usage_in");
    const std::string one = in_dir + "/grey.png";
    {
        PixelBuffer px(PixelType::u8, 4, 4, 1);
        WriteOptions o;
        o.type = PixelType::u8;
        EXPECT_TRUE(write_image(one, px, o).ok());
    }
    const std::string& wood = wood_normals();
    OutputDir d_bits("polar_usage_bits", "p.png"), d_range("polar_usage_range", "p.png"),
        d_tif("polar_usage_tif", "p.tif"), d_jpg("polar_usage_jpg", "p.jpg"),
        d_fpng("polar_usage_fpng", "p.png"), d_two("polar_usage_two", "p.png");
    expect_all_refused({
        {"--bits 9",
         {"polar", wood, "-o", d_bits.out, "--bits", "9"},
         {{2}, {"--bits"}, {"9"}},
         &d_bits},
        {"--b-range 90",
         {"polar", wood, "-o", d_range.out, "--b-range", "90"},
         {{2}, {"--b-range"}, {"90"}},
         &d_range},
        {".tif output", {"polar", wood, "-o", d_tif.out}, {{2}, {d_tif.out}, {".png"}}, &d_tif},
        {".jpg output",
         {"polar", wood, "-o", d_jpg.out, "--bits", "8"},
         {{2}, {d_jpg.out}, {".png"}},
         &d_jpg},
        {"float to .png",
         {"polar", wood, "-o", d_fpng.out, "--bits", "float"},
         {{2}, {d_fpng.out}, {".exr"}},
         &d_fpng},
        {"1 channel (a height map)",
         {"polar", one, "-o", d_two.out},
         {{2}, {one}, {"1-channel"}},
         &d_two},
    });
}

// A polar map is not a normal map: forward refuses it and says what it is,
// whether or not --reconstruct-z would let its two channels decode.
TEST(CliPolarBad, ForwardRefusesAPolarMap) {
    const std::string in_dir = test::temp_dir("polar_twice_in");
    const std::string polar = write_valid_polar(in_dir + "/polar.png");
    OutputDir d1("polar_twice_xy", "p.png"), d2("polar_twice_plain", "p.png");
    expect_all_refused({
        {"with --reconstruct-z",
         {"polar", polar, "-o", d1.out, "--reconstruct-z"},
         {{2}, {polar}, {"already a polar map", "--inverse"}},
         &d1},
        {"without --reconstruct-z",
         {"polar", polar, "-o", d2.out},
         {{2}, {polar}, {"polar map"}},
         &d2},
    });
}

TEST(CliPolarBad, OutputErrors) {
    const std::string in_dir = test::temp_dir("polar_out_in");
    // An input named as the output: refused, the input stays as it was.
    const std::string copy = in_dir + "/copy.png";
    fs::copy_file(wood_normals(), copy);
    const std::string copy_bytes = read_bytes(copy);
    expect_all_refused({
        {"forward over its input", {"polar", copy, "-o", copy}, {{4}, {copy}, {"input"}}, nullptr},
    });
    EXPECT_EQ(read_bytes(copy), copy_bytes) << "the input was replaced";
}

// The JSON report is part of the run: when it cannot be written the run
// fails, and leaves no polar map behind (a failed run leaves no output).
TEST(CliPolarBad, FailedJsonReportLeavesNoPolarMap) {
    const std::string in_dir = test::temp_dir("polar_json_in");
    const std::string copy = in_dir + "/wood.png";
    fs::copy_file(wood_normals(), copy);
    OutputDir d_missing("polar_json_missing", "p.png", false),
        d_input("polar_json_is_input", "p.png", false);
    expect_all_refused({
        {"--json into a missing folder",
         {"polar", copy, "-o", d_missing.out, "--json", d_missing.dir + "/no/r.json"},
         {{4}, {d_missing.dir + "/no/r.json"}, {"folder", "directory", "no such"}},
         &d_missing},
        {"--json over the input",
         {"polar", copy, "-o", d_input.out, "--json", copy},
         {{4}, {copy}, {"input"}},
         &d_input},
    });
    EXPECT_EQ(read_bytes(copy), read_bytes(wood_normals()));
}

// --json naming the polar map itself would replace the map with the report.
TEST(CliPolarBad, JsonReportCannotReplaceThePolarMap) {
    OutputDir d("polar_json_is_output", "p.png");
    expect_all_refused({
        {"--json = -o",
         {"polar", wood_normals(), "-o", d.out, "--json", d.out},
         {{2, 4}, {d.out}, {}},
         &d},
    });
}

// ===========================================================================
// bumpkit lut
// ===========================================================================

// Every format, chosen by --format or by the extension, holds exactly the
// generator's bits; the printed error stays within the printed bound.
TEST(CliLut, EveryFormatHoldsTheGeneratorsBits) {
    static const std::regex bound_re(R"(max sin/cos error: (\S+) \(bound (\S+)\))");
    for (const LutRun& c : lut_runs()) {
        const RunResult& r = c.result;
        SCOPED_TRACE(c.path + " " + join(c.extra));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_TRUE(r.err.empty()) << r.err;
        EXPECT_NE(r.out.find(c.path), std::string::npos) << r.out;
        EXPECT_NE(r.out.find(std::to_string(c.size) + " entries"), std::string::npos) << r.out;
        EXPECT_NE(r.out.find(", " + c.format + ", "), std::string::npos) << r.out;
        const SinCosTable t = table_of(c.size);
        std::smatch m;
        ASSERT_TRUE(std::regex_search(r.out, m, bound_re)) << r.out;
        const double err = to_double(m[1].str()), bound = to_double(m[2].str());
        EXPECT_GT(err, 0.0);
        EXPECT_LE(err, bound);
        EXPECT_NEAR(bound, t.error_bound(c.interp), 1e-5 * t.error_bound(c.interp));

        if (c.format == "exr") {
            const LoadedImage img = load(c.path);
            EXPECT_EQ(img.info.width, c.size + 1);
            EXPECT_EQ(img.info.height, 1);
            ASSERT_EQ(img.info.channels, 2);
            EXPECT_EQ(img.info.type, PixelType::f32);
            EXPECT_EQ(img.info.attribute("bumpkit:lut:size"), std::to_string(c.size));
            EXPECT_EQ(img.info.attribute("bumpkit:lut:interp"), to_string(c.interp));
            // By name: EXR keeps channels sorted, whatever order they were written in.
            const auto& names = img.info.channel_names;
            const auto is = std::find(names.begin(), names.end(), "sin") - names.begin();
            const auto ic = std::find(names.begin(), names.end(), "cos") - names.begin();
            ASSERT_TRUE(is < 2 && ic < 2) << "channels are not named sin and cos";
            std::vector<float> s, co;
            for (int x = 0; x < img.pixels.width(); ++x) {
                s.push_back(img.pixels.at(x, 0, static_cast<int>(is)));
                co.push_back(img.pixels.at(x, 0, static_cast<int>(ic)));
            }
            expect_table_bits(s, t.sin_data(), c.size, "exr sin");
            expect_table_bits(co, t.cos_data(), c.size, "exr cos");
        } else if (c.format == "bin") {
            const std::string bytes = read_bytes(c.path);
            ASSERT_EQ(bytes.size(), 20 + 8 * (static_cast<std::size_t>(c.size) + 1));
            EXPECT_EQ(bytes.substr(0, 8), "BKSINCOS");
            std::uint32_t header[3];
            std::memcpy(header, bytes.data() + 8, 12);
            EXPECT_EQ(header[0], 1u) << "version";
            EXPECT_EQ(header[1], static_cast<std::uint32_t>(c.size));
            EXPECT_EQ(header[2], c.interp == LutInterp::linear ? 1u : 0u) << "interp";
            auto parsed = parse_lut_bin(bytes);
            ASSERT_TRUE(parsed.ok()) << parsed.status().message();
            EXPECT_EQ(parsed.value().size(), c.size);
            std::vector<float> s(static_cast<std::size_t>(c.size) + 1),
                co(static_cast<std::size_t>(c.size) + 1);
            std::memcpy(s.data(), bytes.data() + 20, 4 * s.size());
            std::memcpy(co.data(), bytes.data() + 20 + 4 * s.size(), 4 * co.size());
            expect_table_bits(s, t.sin_data(), c.size, "bin sin");
            expect_table_bits(co, t.cos_data(), c.size, "bin cos");
            expect_table_bits(std::vector<float>(parsed.value().sin_data(),
                                                 parsed.value().sin_data() + c.size + 1),
                              t.sin_data(), c.size, "parse_lut_bin sin");
        } else if (c.format == "c") {
            const std::string text = read_bytes(c.path);
            std::string n = std::to_string(c.size + 1);
            n.insert(n.begin(), '[');
            n.push_back(']');
            expect_table_bits(numbers_in(text, "bumpkit_lut_sin" + n, '{', '}'), t.sin_data(),
                              c.size, "C sin");
            expect_table_bits(numbers_in(text, "bumpkit_lut_cos" + n, '{', '}'), t.cos_data(),
                              c.size, "C cos");
            EXPECT_NE(text.find("#define BUMPKIT_LUT_SIZE " + std::to_string(c.size) + "\n"),
                      std::string::npos);
            EXPECT_NE(text.find(c.interp == LutInterp::linear ? "BUMPKIT_LUT_INTERP_LINEAR"
                                                              : "BUMPKIT_LUT_INTERP_NEAREST"),
                      std::string::npos);
        } else {
            const std::string text = read_bytes(c.path);
            ASSERT_FALSE(text.empty());
            EXPECT_EQ(text.front(), '{');
            EXPECT_EQ(std::count(text.begin(), text.end(), '"') % 2, 0);
            EXPECT_EQ(json_value(text, "size").value_or(""), std::to_string(c.size));
            EXPECT_EQ(json_value(text, "interp").value_or(""), to_string(c.interp));
            expect_table_bits(numbers_in(text, "\"sin\":", '[', ']'), t.sin_data(), c.size,
                              "JSON sin");
            expect_table_bits(numbers_in(text, "\"cos\":", '[', ']'), t.cos_data(), c.size,
                              "JSON cos");
        }
    }
}

// The shading figures of the report: a coarse nearest table is visibly off
// (several 8-bit levels of diffuse), a 4096-entry linear one is not, even
// for a sharp highlight (the default shininess, 512).
TEST(CliLut, ReportsShadingErrorOfTheTable) {
    static const std::regex re(R"(diffuse (\S+), specular n=(\S+) (\S+);)");
    bool seen_nearest = false, seen_linear = false;
    for (const LutRun& c : lut_runs()) {
        SCOPED_TRACE(c.path);
        ASSERT_EQ(c.result.exit_code, 0) << c.result.err;
        std::smatch m;
        ASSERT_TRUE(std::regex_search(c.result.out, m, re)) << c.result.out;
        EXPECT_EQ(m[2].str(), "512");
        const double diffuse = to_double(m[1].str()), specular = to_double(m[3].str());
        if (c.size == 256 && c.interp == LutInterp::nearest) {
            seen_nearest = true;
            EXPECT_GE(diffuse, 3.0);
            EXPECT_LE(diffuse, 10.0);
        }
        if (c.size == 4096 && c.interp == LutInterp::linear) {
            seen_linear = true;
            EXPECT_LT(specular, 0.2);
            EXPECT_LT(diffuse, 0.01);
        }
    }
    EXPECT_TRUE(seen_nearest && seen_linear);
}

TEST(CliLut, BadOptionsAndOutputs) {
    OutputDir d1000("lut_bad_1000", "t.bin"), d2("lut_bad_2", "t.bin"), d0("lut_bad_0", "t.bin"),
        dbig("lut_bad_big", "t.bin"), dext("lut_bad_ext", "t.txt"), dxml("lut_bad_xml", "t.xml"),
        dshin("lut_bad_shin", "t.bin");
    const std::string missing = test::temp_dir("lut_bad_missing") + "/no/such";
    expect_all_refused({
        {"--size 1000",
         {"lut", "-o", d1000.out, "--size", "1000"},
         {{2}, {"1000"}, {"power of two"}},
         &d1000},
        {"--size 2", {"lut", "-o", d2.out, "--size", "2"}, {{2}, {"--size"}, {"2"}}, &d2},
        {"--size 0", {"lut", "-o", d0.out, "--size", "0"}, {{2}, {"--size"}, {"0"}}, &d0},
        {"--size 2^21",
         {"lut", "-o", dbig.out, "--size", "2097152"},
         {{2}, {"--size"}, {"2097152"}},
         &dbig},
        {"unknown extension", {"lut", "-o", dext.out}, {{2}, {dext.out}, {"--format"}}, &dext},
        {"--format xml",
         {"lut", "-o", dxml.out, "--format", "xml"},
         {{2}, {"--format"}, {"xml"}},
         &dxml},
        {"--shininess 0",
         {"lut", "-o", dshin.out, "--shininess", "0"},
         {{2}, {"--shininess"}, {"0"}},
         &dshin},
        {"missing folder, exr",
         {"lut", "-o", missing + "/t.exr", "--size", "64"},
         {{4}, {missing + "/t.exr"}, {"folder", "directory", "no such"}},
         nullptr},
    });
    EXPECT_FALSE(fs::exists(missing));
}
