// Shading: how `--method auto` chooses.
//
// The fastest configuration whose measured max error (vs the float64
// reference, over the corpus) meets the tolerance, for the plan's scene class
// (plane or curved geometry; light and view constant or varying per pixel).
// The measurements come from `bumpkit bench --save FILE` (--auto-table), or
// from the table measured for the built-in corpus on the reference machine,
// compiled in from shade_auto_table.inc (regenerate: see the file's header).
#include <fstream>
#include <sstream>

#include "shade_internal.hpp"

namespace bumpkit::detail {
namespace {

const char* const kBuiltinTable =
#include "shade_auto_table.inc"
    ;

struct Row {
    std::string scene;
    ShadeMethod method = ShadeMethod::tbn;
    int lut_size = 0;
    LutInterp interp = LutInterp::linear;
    PolarBits bits = PolarBits::f32;
    double ns = 0, err = 0;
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
        Row r;
        const auto method = f.size() == 7 ? parse_enum<ShadeMethod>(f[1]) : std::nullopt;
        const auto interp = f.size() == 7 ? parse_enum<LutInterp>(f[3]) : std::nullopt;
        const auto bits = f.size() == 7 ? parse_enum<PolarBits>(f[4]) : std::nullopt;
        char* end = nullptr;
        if (!method || !interp || !bits)
            return Status::error(ErrorCode::input, "--auto-table", source,
                                 "line " + std::to_string(number) +
                                     ": expected scene,method,lut_size,interp,bits,ns,err");
        r.scene = f[0];
        r.method = *method;
        r.interp = *interp;
        r.bits = *bits;
        r.lut_size = static_cast<int>(std::strtol(f[2].c_str(), &end, 10));
        r.ns = std::strtod(f[5].c_str(), &end);
        r.err = std::strtod(f[6].c_str(), &end);
        rows.push_back(r);
    }
    return rows;
}

std::string scene_class(const ShadePlan& p) {
    const bool varying = p.light_per_pixel || p.view_per_pixel;
    return std::string(p.identity_frame ? "plane" : "sphere") + (varying ? "-point" : "-dir");
}

}  // namespace

Status choose_automatic(ShadePlan& p, const ShadeOptions& o) {
    std::string text = kBuiltinTable, source = "built-in";
    if (!o.auto_table.empty()) {
        std::ifstream f(o.auto_table);
        if (!f)
            return Status::error(ErrorCode::input, "--auto-table", o.auto_table,
                                 "cannot read the file");
        std::stringstream ss;
        ss << f.rdbuf();
        text = ss.str();
        source = o.auto_table;
    }
    auto rows = parse_table(text, source);
    if (!rows) return rows.status();
    const std::string cls = scene_class(p);
    const Row* best = nullptr;
    for (const Row& r : rows.value()) {
        if (r.scene != cls || r.err > o.tolerance_levels) continue;
        if (r.method == ShadeMethod::reference || r.method == ShadeMethod::automatic) continue;
        // A polar map's angle bits are fixed: only its own rows apply.
        if (p.polar_input && r.method != ShadeMethod::tbn && r.bits != p.polar_bits) continue;
        if (!best || r.ns < best->ns) best = &r;
    }
    if (!best) {
        p.method = ShadeMethod::tbn;
        p.why = "auto: no measured configuration for " + cls + " within the tolerance (" + source +
                " table); tbn, the documented fallback";
        return {};
    }
    p.method = best->method;
    if (best->method == ShadeMethod::polar_lut) {
        p.lut_size = best->lut_size;
        p.lut_interp = best->interp;
    }
    if (best->method != ShadeMethod::tbn && !p.polar_input) p.polar_bits = best->bits;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "auto: fastest on %s within %g levels in the %s table (%.3g ns/pixel, %.3g "
                  "levels from the reference)",
                  cls.c_str(), o.tolerance_levels, source.c_str(), best->ns, best->err);
    p.why = buf;
    return {};
}

}  // namespace bumpkit::detail
