// Output formats of `bumpkit bench`: table, JSON, CSV, SVG plot, auto table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "bumpkit/bench.hpp"
#include "json_writer.hpp"

namespace bumpkit {
namespace {

// printf-style number formatting with a fixed set of styles (the format is a
// literal at every call site of snprintf).
std::string fmt(const char* style, double v) {
    char b[64];
    const std::string f(style);
    if (f == "%.3f")
        std::snprintf(b, sizeof b, "%.3f", v);
    else if (f == "%.2f")
        std::snprintf(b, sizeof b, "%.2f", v);
    else if (f == "%.0f%%")
        std::snprintf(b, sizeof b, "%.0f%%", v);
    else if (f == "%.2fx")
        std::snprintf(b, sizeof b, "%.2fx", v);
    else if (f == "%.2g")
        std::snprintf(b, sizeof b, "%.2g", v);
    else if (f == "%.3g")
        std::snprintf(b, sizeof b, "%.3g", v);
    else if (f == "%.4g")
        std::snprintf(b, sizeof b, "%.4g", v);
    else
        std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

std::string ops_text(const OpCounts& o) {
    return std::to_string(o.mul) + "m " + std::to_string(o.add) + "a " + std::to_string(o.lookups) +
           "lut " + std::to_string(o.sqrt) + "sqrt " + std::to_string(o.div) + "div " +
           std::to_string(o.trig) + "trig";
}

std::string xml(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '<')
            o += "&lt;";
        else if (c == '>')
            o += "&gt;";
        else if (c == '&')
            o += "&amp;";
        else
            o += c;
    }
    return o;
}

}  // namespace

std::string bench_table(const std::vector<BenchResult>& results, bool aggregated_only) {
    std::ostringstream s;
    s << "| scene | map | configuration | n | ns/pixel | spread | vs tbn | max err (8-bit) | "
         "mean | p99.9 | max (16-bit) | max vs codes "
         "| L' deg | H' deg | ops/pixel/light | front |\n";
    s << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|:-:|\n";
    for (const BenchResult& r : results) {
        if (aggregated_only && r.map != "all") continue;
        s << "| " << r.scene << " | " << r.map << " | " << r.config.name() << " | "
          << fmt("%.6g", r.shininess) << " | " << fmt("%.3f", r.ns_per_pixel) << " | "
          << fmt("%.0f%%", 100 * r.ns_spread) << " | "
          << (r.speed_vs_tbn > 0 ? fmt("%.2fx", r.speed_vs_tbn) : "-") << " | "
          << fmt("%.3g", r.err8_max) << " | " << fmt("%.2g", r.err8_mean) << " | "
          << fmt("%.3g", r.err8_p999) << " | " << fmt("%.3g", r.err16_max) << " | "
          << fmt("%.3g", r.err8_codes) << " | "
          << (r.map == "all"
                  ? fmt("%.2g", r.transform_deg_l) + " | " + fmt("%.2g", r.transform_deg_h)
                  : "- | -")
          << " | " << ops_text(r.ops) << " | " << (r.pareto ? "*" : "")
          << (r.nonfinite ? " NaN!" : "") << " |\n";
    }
    return s.str();
}

std::string bench_json(const std::vector<BenchResult>& results, const std::string& machine) {
    json::Array rows;
    rows.one_per_line();
    for (const BenchResult& r : results) {
        json::Object row;
        row.string("scene", r.scene)
            .number("shininess", r.shininess)
            .string("map", r.map)
            .string("config", r.config.name())
            .string("method", to_string(r.config.method))
            .integer("lut_size", r.config.lut_size)
            .string("interp", to_string(r.config.interp))
            .string("bits", to_string(r.config.bits))
            .number("ns_per_pixel", r.ns_per_pixel)
            .number("spread", r.ns_spread, 4);
        if (r.speed_vs_tbn > 0)
            row.number("speed_vs_tbn", r.speed_vs_tbn, 4);
        else
            row.null("speed_vs_tbn");
        row.number("err8_max", r.err8_max)
            .number("err8_mean", r.err8_mean)
            .number("err8_p999", r.err8_p999)
            .number("err16_max", r.err16_max)
            .number("err8_codes", r.err8_codes)
            .number("transform_deg_l", r.transform_deg_l)
            .number("transform_deg_h", r.transform_deg_h)
            .integer("nonfinite", r.nonfinite)
            .boolean("pareto", r.pareto)
            .object("ops", json::Object()
                               .integer("mul", r.ops.mul)
                               .integer("add", r.ops.add)
                               .integer("lookups", r.ops.lookups)
                               .integer("sqrt", r.ops.sqrt)
                               .integer("div", r.ops.div)
                               .integer("trig", r.ops.trig));
        rows.raw(row.str());
    }
    return json::Object().string("machine", machine).array("results", rows).line();
}

std::string bench_csv(const std::vector<BenchResult>& results) {
    std::ostringstream s;
    s << "scene,map,method,lut_size,interp,bits,ns_per_pixel,spread,speed_vs_tbn,err8_max,err8_"
         "mean,err8_p999,"
         "err16_max,transform_deg_l,transform_deg_h,nonfinite,pareto,mul,add,lookups,sqrt,div,"
         "trig,shininess,err8_codes\n";
    for (const BenchResult& r : results)
        s << r.scene << "," << r.map << "," << to_string(r.config.method) << ","
          << r.config.lut_size << "," << to_string(r.config.interp) << ","
          << to_string(r.config.bits) << "," << fmt("%.6g", r.ns_per_pixel) << ","
          << fmt("%.4g", r.ns_spread) << ","
          << (r.speed_vs_tbn > 0 ? fmt("%.4g", r.speed_vs_tbn) : std::string()) << ","
          << fmt("%.6g", r.err8_max) << "," << fmt("%.6g", r.err8_mean) << ","
          << fmt("%.6g", r.err8_p999) << "," << fmt("%.6g", r.err16_max) << ","
          << fmt("%.6g", r.transform_deg_l) << "," << fmt("%.6g", r.transform_deg_h) << ","
          << r.nonfinite << "," << (r.pareto ? 1 : 0) << "," << r.ops.mul << "," << r.ops.add << ","
          << r.ops.lookups << "," << r.ops.sqrt << "," << r.ops.div << "," << r.ops.trig << ","
          << fmt("%.6g", r.shininess) << "," << fmt("%.6g", r.err8_codes) << "\n";
    return s.str();
}

std::string bench_svg(const std::vector<BenchResult>& results) {
    // One panel per scene and shininess: x = ns per pixel, y = log10 max
    // error (8-bit levels). Panels in the order the sweep ran them.
    std::vector<std::pair<std::string, std::vector<const BenchResult*>>> by_scene;
    for (const BenchResult& r : results) {
        if (r.map != "all") continue;
        const std::string key = r.scene + " n=" + fmt("%.6g", r.shininess);
        auto it = std::find_if(by_scene.begin(), by_scene.end(),
                               [&](const auto& p) { return p.first == key; });
        if (it == by_scene.end()) it = by_scene.insert(by_scene.end(), {key, {}});
        it->second.push_back(&r);
    }
    const int pw = 520, ph = 360, margin = 60;
    const int cols = 2, rows = static_cast<int>((by_scene.size() + 1) / 2);
    std::ostringstream s;
    s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << cols * pw << "\" height=\""
      << rows * ph
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" "
         "fill=\"white\"/>\n";
    int panel = 0;
    for (const auto& [scene, rs] : by_scene) {
        const int ox = (panel % cols) * pw, oy = (panel / cols) * ph;
        ++panel;
        double xmax = 0;
        for (const BenchResult* r : rs)
            xmax = std::max(xmax, r->ns_per_pixel);
        xmax = xmax > 0 ? xmax * 1.1 : 1;
        const double ymin = -4, ymax = 3;  // 1e-4 .. 1e3 levels
        auto X = [&](double ns) { return ox + margin + (pw - 2 * margin) * ns / xmax; };
        auto Y = [&](double err) {
            const double l = std::clamp(std::log10(std::max(err, 1e-4)), ymin, ymax);
            return oy + ph - margin - (ph - 2 * margin) * (l - ymin) / (ymax - ymin);
        };
        s << "<text x=\"" << ox + pw / 2 << "\" y=\"" << oy + 20
          << "\" text-anchor=\"middle\" font-size=\"14\">" << xml(scene)
          << ": max error vs reference against time</text>\n";
        s << "<line x1=\"" << X(0) << "\" y1=\"" << Y(1e-4) << "\" x2=\"" << X(xmax) << "\" y2=\""
          << Y(1e-4) << "\" stroke=\"black\"/>\n<line x1=\"" << X(0) << "\" y1=\"" << Y(1e-4)
          << "\" x2=\"" << X(0) << "\" y2=\"" << Y(1e3) << "\" stroke=\"black\"/>\n";
        for (int e = -4; e <= 3; ++e) {
            const double y = Y(std::pow(10.0, e));
            s << "<line x1=\"" << X(0) << "\" y1=\"" << y << "\" x2=\"" << X(xmax) << "\" y2=\""
              << y << "\" stroke=\"#ddd\"/>\n<text x=\"" << X(0) - 6 << "\" y=\"" << y + 4
              << "\" text-anchor=\"end\">1e" << e << "</text>\n";
        }
        for (int i = 0; i <= 4; ++i) {
            const double ns = xmax * i / 4;
            s << "<text x=\"" << X(ns) << "\" y=\"" << Y(1e-4) + 16 << "\" text-anchor=\"middle\">"
              << fmt("%.2f", ns) << "</text>\n";
        }
        s << "<text x=\"" << ox + pw / 2 << "\" y=\"" << oy + ph - 14
          << "\" text-anchor=\"middle\">ns per pixel (median)</text>\n";
        s << "<text x=\"" << ox + 14 << "\" y=\"" << oy + ph / 2 << "\" transform=\"rotate(-90 "
          << ox + 14 << " " << oy + ph / 2
          << ")\" text-anchor=\"middle\">max error, 8-bit levels (log)</text>\n";
        std::vector<const BenchResult*> front;
        for (const BenchResult* r : rs)
            if (r->pareto) front.push_back(r);
        std::sort(front.begin(), front.end(),
                  [](auto* a, auto* b) { return a->ns_per_pixel < b->ns_per_pixel; });
        if (!front.empty()) {
            s << "<polyline fill=\"none\" stroke=\"#d33\" stroke-width=\"2\" points=\"";
            for (const BenchResult* r : front)
                s << X(r->ns_per_pixel) << "," << Y(r->err8_max) << " ";
            s << "\"/>\n";
        }
        for (const BenchResult* r : rs) {
            const char* colour = r->config.method == ShadeMethod::tbn     ? "#1f77b4"
                                 : r->config.method == ShadeMethod::polar ? "#2ca02c"
                                                                          : "#ff7f0e";
            s << "<circle cx=\"" << X(r->ns_per_pixel) << "\" cy=\"" << Y(r->err8_max) << "\" r=\""
              << (r->pareto ? 5 : 3) << "\" fill=\"" << colour << "\"><title>"
              << xml(r->config.name()) << ": " << fmt("%.3f", r->ns_per_pixel) << " ns, "
              << fmt("%.3g", r->err8_max) << " levels</title></circle>\n";
            if (r->pareto)
                s << "<text x=\"" << X(r->ns_per_pixel) + 7 << "\" y=\"" << Y(r->err8_max) - 4
                  << "\" font-size=\"9\">" << xml(r->config.name()) << "</text>\n";
        }
        s << "<text x=\"" << ox + pw - margin << "\" y=\"" << oy + 40
          << "\" text-anchor=\"end\" font-size=\"10\">"
          << "<tspan fill=\"#1f77b4\">tbn</tspan> <tspan fill=\"#2ca02c\">polar</tspan> "
          << "<tspan fill=\"#ff7f0e\">polar-lut</tspan> <tspan "
             "fill=\"#d33\">front</tspan></text>\n";
    }
    s << "</svg>\n";
    return s.str();
}

std::string bench_auto_table(const std::vector<BenchResult>& results) {
    std::ostringstream s;
    s << "# bumpkit auto table v2: "
         "scene,shininess,method,lut_size,interp,bits,ns_per_pixel,err8_max,err8_codes\n";
    for (const BenchResult& r : results)
        if (r.map == "all")
            s << r.scene << "," << fmt("%.6g", r.shininess) << "," << to_string(r.config.method)
              << "," << r.config.lut_size << "," << to_string(r.config.interp) << ","
              << to_string(r.config.bits) << "," << fmt("%.6g", r.ns_per_pixel) << ","
              << fmt("%.6g", r.err8_max) << "," << fmt("%.6g", r.err8_codes) << "\n";
    return s.str();
}

}  // namespace bumpkit
