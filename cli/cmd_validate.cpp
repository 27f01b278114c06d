// bumpkit validate IN: what kind of map it is, which texels are bad, which Y
// convention it was made in; --strict makes any finding exit 1 (for CI). A
// check stage: it can end a chain (`from-height h.png then validate --strict`).
#include <string>
#include <utility>
#include <vector>

#include "json_writer.hpp"
#include "stage.hpp"

namespace bumpkit::cli {
namespace {

constexpr int kCheckFailed = 1;  // README: "a check ran and failed"

struct ValidateArgs {
    std::string input, heatmap, json;
    std::optional<YConvention> expect_y;
    bool strict = false;
    CommonOptions common;
    std::vector<std::string> protect;  ///< files the reports must not replace
};

std::string y_name(YConvention y) {
    return y == YConvention::up ? "up (OpenGL)" : "down (DirectX)";
}

std::string report_json(const ValidateArgs& a, const ValidateReport& r,
                        const std::vector<std::string>& failed) {
    json::Array reasons;
    for (const std::string& f : failed)
        reasons.string(f);
    return json::Object()
        .string("input", a.input)
        .string("kind", to_string(r.kind))
        .integer("texels", r.texels)
        .integer("zero", r.zero)
        .integer("nonfinite", r.nonfinite)
        .integer("negative_z", r.negative_z)
        .integer("non_unit", r.non_unit)
        .number("unit_tolerance", r.unit_tolerance)
        .integer("data_bits", r.data_bits)
        .number("median_length", r.median_length)
        .string("y_guess", to_string(r.y_guess))
        .number("y_confidence", r.y_confidence)
        .number("curl_up", r.curl_up)
        .number("curl_down", r.curl_down)
        .boolean("pass", failed.empty())
        .array("failed", reasons)
        .line();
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
    w.protected_paths = a.protect;
    w.metadata = provenance("validate", "heatmap");
    return write_image(a.heatmap, px, w);
}

// The check on samples as read (or a chain's float normals, type f32);
// returns the verdict, or an error.
Result<int> check(const ValidateArgs& a, ConstImageView samples, PixelType type) {
    auto v = validate_normal_map(samples, type, a.common.exec);
    if (!v) return Status::error(v.status().code(), "validate", a.input, v.status().cause());
    const ValidateReport& r = v.value();
    const bool confident = r.y_confidence >= kYConfident;
    // What fails --strict, one phrase each (the line that says why).
    const std::vector<std::string> failed = strict_findings(r, a.expect_y);
    std::string y_expectation;
    if (a.expect_y) {
        const bool met = confident && r.y_guess == *a.expect_y;
        y_expectation =
            "expected Y " + std::string(to_string(*a.expect_y)) +
            (met         ? ": met"
             : confident ? ": NOT met (found " + std::string(to_string(r.y_guess)) + ")"
                         : ": NOT met (cannot tell: confidence " + number(r.y_confidence) +
                               " below " + number(kYConfident) + ")");
    }
    const bool pass = failed.empty();
    if (!a.heatmap.empty())
        if (Status s = write_heatmap(a, r); !s) return s;
    if (!a.json.empty())
        if (Status s = write_report(a.json, report_json(a, r, failed), a.heatmap, a.protect); !s)
            return s;
    std::string text = "bumpkit: validate: " + a.input + ": " + std::string(to_string(r.kind));
    if (r.layout == ChannelLayout::dxt5nm) text += " (DXT5nm: X in alpha, Y in green; Z rebuilt)";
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
                      number(r.y_confidence) + "; below " + number(kYConfident) +
                      ": the map is flat, noisy or not made from a height field)";
        if (r.data_bits == 8 && type == PixelType::u16)
            text +=
                "\n8-bit data in a 16-bit file (every code a multiple of 257 or 256): "
                "lengths judged at 8-bit precision";
    }
    if (!y_expectation.empty())
        text += "\n" + y_expectation +
                (a.strict || y_expectation.ends_with(": met")
                     ? ""
                     : " (without --strict this does not fail the run)");
    if (a.strict && !pass) {
        std::string why;
        for (const std::string& f : failed)
            why += (why.empty() ? "" : "; ") + f;
        text += "\nbumpkit: validate: " + a.input + ": FAILED --strict: " + why;
    }
    inform(a.common.quiet && (pass || !a.strict), text);
    return a.strict && !pass ? kCheckFailed : 0;
}

class ValidateStage final : public Stage {
public:
    ValidateArgs args;

    const char* name() const override { return "validate"; }
    std::string settings() const override { return args.strict ? "strict=1" : "strict=0"; }
    bool writes_output() const override { return false; }
    Result<std::string> write(const StageData&) override { return std::string(); }

    Status run(StageData& d) override {
        ValidateArgs a = args;
        a.common = common;
        a.protect = {d.origin};
        if (!d.is<Samples>()) a.input = d.origin + " (after the chain)";
        if (Status s = check_report_path(a.json, a.heatmap, a.protect); !s) return s;
        if (d.is<Samples>() && !d.info.attribute(kPolarVersionKey).empty()) {
            // Angles, not vectors: nothing here applies until they are decoded.
            inform(a.common.quiet && !a.strict,
                   "bumpkit: validate: " + a.input +
                       ": a bumpkit polar map (angles, not vectors): check the normals with "
                       "bumpkit polar --inverse first");
            verdict = a.strict ? kCheckFailed : 0;
            return {};
        }
        if (d.is<Shaded>())
            return Status::error(ErrorCode::usage, name(), "",
                                 "needs a normal map, not a shaded image");
        Result<int> v = kCheckFailed;
        if (d.is<Samples>()) {
            v = check(a, d.get<Samples>().image.view(), d.info.type);
        } else {
            if (Status s = to_normals(d, {}, common.exec, name()); !s) return s;
            // As the chain would store them: in its Y convention.
            Image stored = d.get<Normals>().image;
            if (d.get<Normals>().y == YConvention::down)
                for (std::size_t i = 1; i < stored.sample_count(); i += 3)
                    stored.data()[i] = -stored.data()[i];
            v = check(a, stored.view(), PixelType::f32);
        }
        if (!v) return v.status();
        verdict = v.value();
        return {};
    }
};

}  // namespace

void add_validate(Registry& r) {
    auto stage = std::make_shared<ValidateStage>();
    ValidateArgs* args = &stage->args;
    CLI::App* sub = r.app.add_subcommand(
        "validate",
        "Check a normal map: kind, bad texels, Y convention (--strict: exit 1 on findings)");
    sub->add_option("input", stage->input, "Normal map to check ('-' for stdin)")->required();
    sub->add_flag("--strict", args->strict,
                  "Exit 1 when anything is found (bad texels, not unit normals, --expect-y "
                  "not confirmed)");
    add_optional_enum(sub, "--expect-y", args->expect_y,
                      "With --strict: also fail unless this convention is found with confidence");
    sub->add_option("--heatmap", args->heatmap,
                    "Image of the findings: red zero, magenta NaN/Inf, blue Z<0, yellow non-unit");
    sub->add_option("--json", args->json, "Write the findings as JSON");
    add_common_options(sub, stage->common);
    sub->callback([stage, &r] {
        stage->args.input = stage->input;
        r.stage = std::make_unique<ValidateStage>(*stage);
    });
}

}  // namespace bumpkit::cli
