// Shading: how `--method auto` chooses, and the error model it chooses by.
//
// The measurements: `bumpkit bench --save FILE` (--auto-table), or the table
// measured for the built-in corpus on the reference machine, compiled in from
// shade_auto_table.inc (made only by scripts/auto-table-inc.sh). A row is one
// configuration (method, table size and lookup, angle bits) in one scene
// class (plane or curved geometry; light and view constant or varying per
// pixel) at one shininess n, with its time per pixel and two max errors over
// the corpus in 8-bit levels of linear output: err8_max against the float64
// reference of the normal map (a normal-map input: the storage of the angles
// at the row's bits is part of it) and err8_codes against the reference of
// the polar map the method read (a polar-map input: the reference reads the
// same codes, so only the method's own error counts).
//
// The model, per configuration (docs/accuracy.md, "How auto predicts"):
//   E(n)  the measured error at the scene's shininess n, bounded from the
//         rows at the measured n_i: with the running maximum
//         M_i = max_{j <= i} E(n_j) (errors do not fall as n grows, for a
//         corpus that covers the highlight's peak),
//           E(n) <= M_hi                     n_hi the first measured n_i >= n
//           E(n) <= M_i * n / n_i            every n_i <= n
//         The second holds per pixel for any n: |x^n - y^n| / n is
//         non-increasing in n for x, y in [0, 1], and the diffuse part does
//         not depend on n. Beyond the largest measured n only it applies.
//         With ks = 0 there is no specular term: E(1) bounds the diffuse part.
//   scale the scene's weights against the bench scenes' (one white light of
//         intensity 1, kd 0.7, ks 0.25, no albedo or gloss map): the error is
//         linear in each light's intensity times colour and in kd * albedo
//         and ks * gloss, so
//           scale = sum_l I_l max(C_l) * max(kd A / 0.7, ks G / 0.25)
//         (A, G the largest albedo and gloss samples, 1 without a map).
//         A directional light's rows are measured with one light direction,
//         so a -dir scene reads the larger of its rows and the -point rows of
//         the same geometry (point lights sample the hemisphere).
//   margin the corpus maximum estimates the supremum over all maps from
//         below: maps outside the corpus (other crops and sizes, other
//         normals against the table cells) measured up to 8% above it in
//         tests/unit/test_shade_auto.cpp, so the prediction carries 25%.
//   rounding every fast method computes its dot products in float32, with an
//         (dot_rounding(method) per method)
//         error up to about 4 ulp (2.4e-7) that the power multiplies by n.
//         The corpus sees that error at its largest only where a pixel sits
//         on the highlight's peak, which at n = 10000 few do (tbn measured
//         0.040 levels on the corpus's 384x384 spheres and 0.066 on a 512x512
//         one), so the model adds it analytically:
//           rounding = 255 * 2.4e-7 * sum_l I_l max(C_l) * (kd A + ks G n)
//   predicted = margin * scale * E(n) + rounding.
// auto takes the fastest configuration whose predicted error is within the
// tolerance, and `reference` (no error by definition) when none is.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "shade_internal.hpp"

namespace bumpkit::detail {
namespace {

const char* const kBuiltinTable =
#include "shade_auto_table.inc"
    ;

// The bench scenes' weights (bench_scenes(): ShadeScene defaults).
constexpr double kBenchKd = 0.7, kBenchKs = 0.25;
// From the corpus maximum to a bound for maps outside the corpus.
constexpr double kCorpusMargin = 1.25;
// Float32 rounding of a dot product before the power: 4 ulp of 1.
constexpr double kRounding = 4.0 / 16777216.0;

// The rounding a method's per-pixel arithmetic adds to the dot products the
// power reads. Every method auto picks today evaluates them in float32 per
// pixel. A method that evaluates the lighting in float64 (a table of shaded
// values per polar code pair, say) returns 0 here: its only rounding, the
// float output, is far below a level and does not grow with n.
double dot_rounding(ShadeMethod m) {
    switch (m) {
    case ShadeMethod::tbn:
    case ShadeMethod::polar:
    case ShadeMethod::polar_lut: return kRounding;
    default: return 0.0;
    }
}

struct Row {
    std::string scene;
    double shininess = 64;
    ShadeMethod method = ShadeMethod::tbn;
    int lut_size = 0;
    LutInterp interp = LutInterp::linear;
    PolarBits bits = PolarBits::f32;
    double ns = 0, err = 0, err_codes = 0;
};

Result<std::vector<Row>> parse_table(const std::string& text, const std::string& source) {
    std::vector<Row> rows;
    std::istringstream in(text);
    int number = 0;
    for (std::string line; std::getline(in, line);) {
        ++number;
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> f;
        std::stringstream ls(line);
        for (std::string cell; std::getline(ls, cell, ',');)
            f.push_back(cell);
        // Version 1: scene,method,lut_size,interp,bits,ns,err (measured at n = 64).
        // Version 2: scene,shininess,method,lut_size,interp,bits,ns,err,err_codes.
        const bool v1 = f.size() == 7, v2 = f.size() == 9;
        const std::size_t k = v2 ? 1 : 0;  // offset of the method column past 1
        const auto method = v1 || v2 ? parse_enum<ShadeMethod>(f[1 + k]) : std::nullopt;
        const auto interp = v1 || v2 ? parse_enum<LutInterp>(f[3 + k]) : std::nullopt;
        const auto bits = v1 || v2 ? parse_enum<PolarBits>(f[4 + k]) : std::nullopt;
        auto number_at = [&](std::size_t i, double& out) {
            char* end = nullptr;
            out = std::strtod(f[i].c_str(), &end);
            return end != f[i].c_str() && *end == '\0' && std::isfinite(out) && out >= 0;
        };
        Row r;
        double lut = 0;
        const bool numbers = method && interp && bits && number_at(2 + k, lut) &&
                             number_at(5 + k, r.ns) && number_at(6 + k, r.err) &&
                             (v1 || (number_at(1, r.shininess) && number_at(8, r.err_codes)));
        if (!numbers || !(r.shininess >= 1))
            return Status::error(ErrorCode::input, "ShadeOptions::auto_table_csv", source,
                                 "line " + std::to_string(number) +
                                     ": expected scene,shininess,method,lut_size,interp,bits,ns,"
                                     "err,err_codes (or the 7-column version 1 without "
                                     "shininess and err_codes)");
        r.scene = f[0];
        r.method = *method;
        r.interp = *interp;
        r.bits = *bits;
        r.lut_size = static_cast<int>(lut);
        if (v1) r.err_codes = r.err;  // no separate measurement: the larger error
        rows.push_back(r);
    }
    return rows;
}

std::string scene_class(const ShadePlan& p) {
    const bool varying = p.light_per_pixel || p.view_per_pixel;
    return std::string(p.identity_frame ? "plane" : "sphere") + (varying ? "-point" : "-dir");
}

double max_sample(const Image* img, int channels) {
    if (!img) return 1.0;
    double m = 0;
    for (int y = 0; y < img->height(); ++y)
        for (int x = 0; x < img->width(); ++x)
            for (int c = 0; c < std::min(channels, img->channels()); ++c) {
                const double v = img->at(x, y, c);
                if (std::isfinite(v)) m = std::max(m, v);  // shading reads NaN/Inf as 0
            }
    return m;
}

std::string num(double v, const char* style = "%.3g") {
    char b[32];
    if (std::string(style) == "%.6g")
        std::snprintf(b, sizeof b, "%.6g", v);
    else
        std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

}  // namespace

double auto_error_at(std::vector<std::pair<double, double>> points, double n) {
    std::sort(points.begin(), points.end());
    double running = 0, above = std::numeric_limits<double>::infinity(), below = above;
    for (const auto& [ni, e] : points) {
        running = std::max(running, e);
        if (ni <= n) below = std::min(below, running * n / ni);
        if (ni >= n && !std::isfinite(above)) above = running;
    }
    return std::min(above, below);
}

double auto_scene_scale(const ShadeScene& s, const ShadeInputs& in) {
    double lights = 0;
    for (const Light& l : s.lights)
        lights += l.intensity * std::max({l.color.x, l.color.y, l.color.z});
    const double albedo = max_sample(in.albedo, 3), gloss = max_sample(in.gloss, 1);
    const double diffuse = s.kd * albedo / kBenchKd;
    const double specular = s.ks > 0 ? s.ks * gloss / kBenchKs : 0.0;
    return lights * std::max(diffuse, specular);
}

double auto_rounding_levels(const ShadeScene& s, const ShadeInputs& in, double n,
                            ShadeMethod method) {
    double lights = 0;
    for (const Light& l : s.lights)
        lights += l.intensity * std::max({l.color.x, l.color.y, l.color.z});
    const double diffuse = s.kd * max_sample(in.albedo, 3);
    const double specular = s.ks > 0 ? s.ks * max_sample(in.gloss, 1) * n : 0.0;
    return 255 * dot_rounding(method) * lights * (diffuse + specular);
}

Result<std::vector<AutoCandidate>> auto_candidates(const ShadePlan& p, const ShadeScene& s,
                                                   const ShadeInputs& in, const ShadeOptions& o,
                                                   std::string* source_out) {
    std::string text = kBuiltinTable, source = "built-in";
    if (!o.auto_table_csv.empty()) {
        text = o.auto_table_csv;
        source = o.auto_table_name;
    }
    if (source_out) *source_out = source;
    auto rows = parse_table(text, source);
    if (!rows) return rows.status();
    const std::string cls = scene_class(p);
    // The shininess the error is read at: without a specular term, n = 1
    // (x^1 is as exposed as the diffuse term).
    const double n = p.specular ? s.shininess : 1.0;
    const double scale = auto_scene_scale(s, in);
    // A directional light's rows measure one light direction; the point-light
    // rows of the same geometry sample directions over the hemisphere. A -dir
    // scene takes the larger error of the two (its own time).
    const bool directional = cls.size() > 4 && cls.compare(cls.size() - 4, 4, "-dir") == 0;
    const std::string sibling = directional ? cls.substr(0, cls.size() - 4) + "-point" : cls;
    using Key = std::tuple<ShadeMethod, int, LutInterp, PolarBits>;
    std::map<Key, std::vector<const Row*>> configs, sibling_rows;
    for (const Row& r : rows.value()) {
        if (r.scene != cls && r.scene != sibling) continue;
        if (r.method == ShadeMethod::reference || r.method == ShadeMethod::automatic) continue;
        // A polar map's angle bits are fixed: only its own rows apply.
        if (p.polar_input && r.method != ShadeMethod::tbn && r.bits != p.polar_bits) continue;
        const bool lut = r.method == ShadeMethod::polar_lut;
        (r.scene == cls
             ? configs
             : sibling_rows)[{r.method, lut ? r.lut_size : 0, lut ? r.interp : LutInterp::linear,
                              r.method == ShadeMethod::tbn ? PolarBits::f32 : r.bits}]
            .push_back(&r);
    }
    std::vector<AutoCandidate> out;
    for (const auto& [key, rs] : configs) {
        AutoCandidate c;
        std::tie(c.method, c.lut_size, c.interp, c.bits) = key;
        std::map<double, double> worst;  // shininess -> error, over both classes
        for (const Row* r : sibling_rows[key]) {
            double& w = worst[r->shininess];
            w = std::max(w, p.polar_input ? r->err_codes : r->err);
        }
        double nearest = std::numeric_limits<double>::infinity();
        for (const Row* r : rs) {
            double& w = worst[r->shininess];
            w = std::max(w, p.polar_input ? r->err_codes : r->err);
            const double d = std::abs(std::log(r->shininess / n));
            if (d < nearest || (d == nearest && r->shininess > n)) nearest = d, c.ns = r->ns;
            c.measured_min_n = std::min(c.measured_min_n, r->shininess);
            c.measured_max_n = std::max(c.measured_max_n, r->shininess);
        }
        c.unit_error = auto_error_at({worst.begin(), worst.end()}, n);
        c.predicted =
            kCorpusMargin * scale * c.unit_error + auto_rounding_levels(s, in, n, c.method);
        out.push_back(c);
    }
    return out;
}

Status choose_automatic(ShadePlan& p, const ShadeOptions& o, const ShadeScene& s,
                        const ShadeInputs& in) {
    std::string source;
    auto candidates = auto_candidates(p, s, in, o, &source);
    if (!candidates) return candidates.status();
    const std::string cls = scene_class(p);
    const AutoCandidate* best = nullptr;
    const AutoCandidate* closest = nullptr;  // the smallest predicted error, for the message
    for (const AutoCandidate& c : candidates.value()) {
        if (!closest || c.predicted < closest->predicted) closest = &c;
        if (c.predicted > o.tolerance_levels) continue;
        if (!best || c.ns < best->ns) best = &c;
    }
    const std::string at = " at n = " + num(p.specular ? s.shininess : 1.0, "%.6g") +
                           (p.specular ? "" : " (ks = 0: diffuse only)");
    if (!best) {
        p.method = ShadeMethod::reference;
        p.why = "auto: no configuration in the " + source + " table predicts an error within " +
                num(o.tolerance_levels) + " levels for " + cls + at +
                (closest ? " (the closest, " + candidate_name(*closest) + ", predicts " +
                               num(closest->predicted) + ")"
                         : " (no rows for this scene)") +
                "; reference, the float64 yardstick, meets any tolerance";
        return {};
    }
    p.method = best->method;
    if (best->method == ShadeMethod::polar_lut) {
        p.lut_size = best->lut_size;
        p.lut_interp = best->interp;
    }
    if (best->method != ShadeMethod::tbn && !p.polar_input) p.polar_bits = best->bits;
    std::string storage;
    if (best->method != ShadeMethod::tbn)
        storage = p.polar_input ? "; the polar map's own " + std::string(to_string(p.polar_bits)) +
                                      "-bit codes, no storage error"
                                : "; the normal map is first stored as " +
                                      std::string(to_string(best->bits)) +
                                      (best->bits == PolarBits::f32 ? "" : "-bit") +
                                      " polar angles, their storage error counted";
    p.why = "auto: fastest on " + cls + at + " within " + num(o.tolerance_levels) +
            " levels in the " + source + " table: " + candidate_name(*best) + ", predicted " +
            num(best->predicted) + " levels from the reference (" + num(best->ns) + " ns/pixel)" +
            storage;
    return {};
}

std::string candidate_name(const AutoCandidate& c) {
    std::string s(to_string(c.method));
    if (c.method == ShadeMethod::polar_lut)
        s.append(" K=").append(std::to_string(c.lut_size)).append(" ").append(to_string(c.interp));
    if (c.method != ShadeMethod::tbn) {
        s.append(" ").append(to_string(c.bits));
        if (c.bits != PolarBits::f32) s.append("-bit");
    }
    return s;
}

}  // namespace bumpkit::detail
