// bumpkit validate IN: what kind of map it is, which texels are bad, which Y
// convention it was made in; --strict makes any finding exit 1 (for CI).
#include "common.hpp"

namespace bumpkit::cli {
namespace {

constexpr int kCheckFailed = 1;     // README: "a check ran and failed"
constexpr double kConfident = 0.5;  // y_confidence from which the guess is stated

struct ValidateArgs {
    std::string input, heatmap, json;
    std::optional<YConvention> expect_y;
    bool strict = false;
    CommonOptions common;
};

std::string y_name(YConvention y) {
    return y == YConvention::up ? "up (OpenGL)" : "down (DirectX)";
}

std::string report_json(const ValidateArgs& a, const ValidateReport& r, bool pass) {
    return "{\"input\": " + json_string(a.input) +
           ", \"kind\": " + json_string(std::string(to_string(r.kind))) +
           ", \"texels\": " + std::to_string(r.texels) + ", \"zero\": " + std::to_string(r.zero) +
           ", \"nonfinite\": " + std::to_string(r.nonfinite) +
           ", \"negative_z\": " + std::to_string(r.negative_z) +
           ", \"non_unit\": " + std::to_string(r.non_unit) +
           ", \"unit_tolerance\": " + number(r.unit_tolerance) +
           ", \"median_length\": " + number(r.median_length) +
           ", \"y_guess\": " + json_string(std::string(to_string(r.y_guess))) +
           ", \"y_confidence\": " + number(r.y_confidence) + ", \"curl_up\": " + number(r.curl_up) +
           ", \"curl_down\": " + number(r.curl_down) + std::string(", \"pass\": ") +
           (pass ? "true" : "false") + "}\n";
}

// Bad texels in colour: red zero, magenta non-finite, blue Z < 0, yellow
// non-unit (the first finding wins); grey elsewhere.
Status write_heatmap(const ValidateArgs& a, const ValidateReport& r) {
    const ConstImageView f = r.findings.view();
    PixelBuffer px(PixelType::u8, f.width, f.height, 3);
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const int bits = static_cast<int>(f.row(y)[x]);
            std::uint8_t rgb[3] = {64, 64, 64};
            if (bits & 1)
                rgb[0] = 255, rgb[1] = 0, rgb[2] = 0;
            else if (bits & 2)
                rgb[0] = 255, rgb[1] = 0, rgb[2] = 255;
            else if (bits & 4)
                rgb[0] = 0, rgb[1] = 64, rgb[2] = 255;
            else if (bits & 8)
                rgb[0] = 255, rgb[1] = 220, rgb[2] = 0;
            std::copy_n(rgb, 3, px.row<std::uint8_t>(y) + 3 * x);
        }
    WriteOptions w;
    w.type = PixelType::u8;
    w.protected_paths = {a.input};
    w.metadata = provenance("validate", "heatmap");
    return write_image(a.heatmap, px, w);
}

int run_validate(ValidateArgs& a) {
    if (Status s = check_report_path(a.json, a.heatmap, {a.input}); !s) return report(s);
    auto img = read_image(a.input, a.common.read);
    if (!img) return report(img.status());
    if (!img.value().info.attribute("bumpkit:polar:version").empty()) {
        // Angles, not vectors: nothing here applies until they are decoded.
        inform(a.common.quiet && !a.strict,
               "bumpkit: validate: " + a.input +
                   ": a bumpkit polar map (angles, not vectors): check the normals with "
                   "bumpkit polar --inverse first");
        return a.strict ? kCheckFailed : 0;
    }
    auto v = validate_normal_map(img.value().pixels.view(), img.value().info.type);
    if (!v)
        return report(Status::error(v.status().code(), "validate", a.input, v.status().cause()));
    const ValidateReport& r = v.value();
    const bool confident = r.y_confidence >= kConfident;
    bool pass = r.problems() == 0 && r.kind == MapKind::unit_normals;
    if (a.expect_y && (!confident || r.y_guess != *a.expect_y)) pass = false;
    if (!a.heatmap.empty())
        if (Status s = write_heatmap(a, r); !s) return report(s);
    if (!a.json.empty())
        if (Status s = write_report(a.json, report_json(a, r, pass), a.heatmap, {a.input}); !s)
            return report(s);
    std::string text = "bumpkit: validate: " + a.input + ": " + std::string(to_string(r.kind));
    if (r.kind == MapKind::height_map) {
        text += " (one channel, or grey: use bumpkit from-height)";
    } else {
        text += ", " + std::to_string(r.texels) + " texels: " + std::to_string(r.zero) + " zero, " +
                std::to_string(r.nonfinite) + " NaN/Inf, " + std::to_string(r.negative_z) +
                " Z<0, " + std::to_string(r.non_unit) + " non-unit (|len-1| > " +
                number(r.unit_tolerance) + "), median length " + number(r.median_length) + "\n";
        text +=
            confident
                ? "Y convention: " + y_name(r.y_guess) + ", confidence " + number(r.y_confidence)
                : "Y convention: cannot tell, leans " + y_name(r.y_guess) + " (confidence " +
                      number(r.y_confidence) + "; below " + number(kConfident) +
                      ": the map is flat, noisy or not made from a height field)";
    }
    inform(a.common.quiet && (pass || !a.strict), text);
    return a.strict && !pass ? kCheckFailed : 0;
}

}  // namespace

void add_validate(Registry& r) {
    auto args = std::make_shared<ValidateArgs>();
    CLI::App* sub = r.app.add_subcommand(
        "validate",
        "Check a normal map: kind, bad texels, Y convention (--strict: exit 1 on findings)");
    sub->add_option("input", args->input, "Normal map to check")->required();
    sub->add_flag("--strict", args->strict,
                  "Exit 1 when anything is found (bad texels, not unit normals, --expect-y "
                  "not confirmed)");
    sub->add_option_function<std::string>(
           "--expect-y",
           [args](const std::string& s) { args->expect_y = parse_enum<YConvention>(s); },
           "With --strict: also fail unless this convention is found with confidence (up|down)")
        ->check(CLI::IsMember({"up", "down"}));
    sub->add_option("--heatmap", args->heatmap,
                    "Image of the findings: red zero, magenta NaN/Inf, blue Z<0, yellow non-unit");
    sub->add_option("--json", args->json, "Write the findings as JSON");
    add_common_options(sub, args->common);
    sub->callback([args, &r] { r.action = [args] { return run_validate(*args); }; });
}

}  // namespace bumpkit::cli
