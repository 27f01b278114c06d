// The adversarial corpus of `bumpkit bench --extremes`: normals at the poles,
// on the horizon (Nz = 0 and -0), below it, of length 0, 0.5, 2, NaN and
// Inf, on both sides of the b = +-pi seam and of table cell boundaries, and
// 8-bit quantized; lights grazing, below the horizon and opposite the view
// (zero half vector); shininess 1, 64, 1000 and 10000; plane and sphere. Every
// method must give finite output everywhere; the worst error against the
// reference is reported per method.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "bumpkit/bench.hpp"
#include "bumpkit/conventions.hpp"

namespace bumpkit {
namespace {

constexpr double kPi = 3.14159265358979323846;

Image adversarial_map() {
    std::vector<std::array<float, 3>> v = {
        {0, 1, 0},       {0, -1, 0},     {1, 0, 0},  {-1, 0, -0.0f},        {0.3f, 0.2f, -0.9f},
        {0, 0, 0.5f},    {0, 0, 2},      {0, 0, 0},  {std::nanf(""), 0, 1}, {INFINITY, 0, 1},
        {-1e-7f, 0, -1}, {1e-7f, 0, -1}, {0, 0, -1}, {0.7071f, 0, 0.7071f}};
    // Longitudes on both sides of 256-entry table cell boundaries.
    for (int i = 0; i < 8; ++i) {
        const double b = (i * 32 + 0.5) * 2 * kPi / 256 + (i % 2 ? 1e-7 : -1e-7);
        v.push_back(
            {static_cast<float>(0.6 * std::sin(b)), 0.3f, static_cast<float>(0.6 * std::cos(b))});
    }
    // 8-bit quantized normals: decoded codes over the hemisphere.
    for (int cx = 0; cx < 256; cx += 37)
        for (int cy = 0; cy < 256; cy += 41)
            v.push_back({static_cast<float>(decode_unorm(static_cast<std::uint32_t>(cx), 255)),
                         static_cast<float>(decode_unorm(static_cast<std::uint32_t>(cy), 255)),
                         static_cast<float>(decode_unorm(200, 255))});
    Image img(static_cast<int>(v.size()), 1, 3);
    for (std::size_t i = 0; i < v.size(); ++i)
        for (int c = 0; c < 3; ++c)
            img.at(static_cast<int>(i), 0, c) = v[i][static_cast<std::size_t>(c)];
    return img;
}

}  // namespace

std::vector<ExtremeResult> run_extremes(const Execution& exec) {
    const Image map = adversarial_map();
    struct Method {
        const char* name;
        ShadeMethod method;
        int lut;
        LutInterp interp;
    } methods[] = {
        {"tbn", ShadeMethod::tbn, 0, LutInterp::linear},
        {"polar", ShadeMethod::polar, 0, LutInterp::linear},
        {"polar-lut K=256 nearest", ShadeMethod::polar_lut, 256, LutInterp::nearest},
        {"polar-lut K=4096 linear", ShadeMethod::polar_lut, 4096, LutInterp::linear},
        {"polar-lut K=65536 nearest", ShadeMethod::polar_lut, 65536, LutInterp::nearest}};
    struct LightCase {
        const char* name;
        Vec3 light, view;
    } lights[] = {{"light overhead", {0, 0, 1}, {0, 0, 1}},
                  {"grazing light", {1, 0, 1e-6}, {0, 0, 1}},
                  {"light below the horizon", {0.2, 0.1, -1}, {0, 0, 1}},
                  {"L = -V", {0, -0.6, -0.8}, {0, 0.6, 0.8}},
                  {"oblique light and view", {-0.4, 0.5, 1}, {0.3, -0.2, 1}}};
    std::vector<ExtremeResult> results;
    for (const Method& m : methods) {
        ExtremeResult r;
        r.method = m.name;
        for (double n : {1.0, 64.0, 1000.0, 10000.0})
            r.worst_by_shininess.emplace_back(n, 0.0);
        for (Geometry g : {Geometry::plane, Geometry::sphere})
            for (const LightCase& lc : lights)
                for (auto& [n, worst_at_n] : r.worst_by_shininess) {
                    ShadeScene s;
                    s.geometry = g;
                    if (g == Geometry::sphere) s.width = s.height = 64;
                    s.lights = {Light{lc.light, {1, 1, 1}, 1}};
                    s.view = lc.view;
                    s.shininess = n;
                    ShadeInputs in;
                    in.normals = &map;
                    ShadeOptions o;
                    o.exec = exec;
                    o.method = ShadeMethod::reference;
                    Image ref, out;
                    if (!shade(in, s, o, ref)) continue;
                    o.method = m.method;
                    o.lut_size = m.lut ? m.lut : 4096;
                    o.lut_interp = m.interp;
                    if (!shade(in, s, o, out)) continue;
                    for (std::size_t i = 0; i < out.sample_count(); ++i) {
                        const double v = out.data()[i];
                        if (!std::isfinite(v)) {
                            ++r.nonfinite;
                            continue;
                        }
                        const double e = 255 * std::abs(v - static_cast<double>(ref.data()[i]));
                        worst_at_n = std::max(worst_at_n, e);
                        if (e > r.worst_levels) {
                            r.worst_levels = e;
                            char buf[128];
                            std::snprintf(buf, sizeof buf, "%s, %s, n=%g",
                                          g == Geometry::plane ? "plane" : "sphere", lc.name, n);
                            r.worst_case = buf;
                        }
                    }
                }
        results.push_back(r);
    }
    return results;
}

std::string extremes_table(const std::vector<ExtremeResult>& results) {
    std::ostringstream s;
    s << "| method | NaN/Inf outputs | worst error vs reference (8-bit levels) | worst case |";
    if (!results.empty())
        for (const auto& [n, worst] : results.front().worst_by_shininess) {
            char buf[32];
            std::snprintf(buf, sizeof buf, " n = %g |", n);
            s << buf;
        }
    s << "\n|---|---:|---:|---|";
    if (!results.empty())
        for (std::size_t i = 0; i < results.front().worst_by_shininess.size(); ++i)
            s << "---:|";
    s << "\n";
    for (const ExtremeResult& r : results) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.3g", r.worst_levels);
        s << "| " << r.method << " | " << r.nonfinite << " | " << buf << " | " << r.worst_case
          << " |";
        for (const auto& [n, worst] : r.worst_by_shininess) {
            std::snprintf(buf, sizeof buf, " %.3g |", worst);
            s << buf;
        }
        s << "\n";
    }
    return s.str();
}

}  // namespace bumpkit
