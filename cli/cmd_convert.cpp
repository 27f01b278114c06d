// bumpkit convert IN -o OUT: a normal map from one encoding, Y convention, Z
// range, depth and channel order into another (or into a polar map). A
// chainable stage.
#include "json_writer.hpp"
#include "stage.hpp"

namespace bumpkit::cli {
namespace {

constexpr const char* kPolar = "polar";

YConvention opposite(YConvention y) {
    return y == YConvention::up ? YConvention::down : YConvention::up;
}

class ConvertStage final : public Stage {
public:
    NormalLayout from;
    std::string to = "rgb";  // a NormalEncoding or "polar"
    ZRange z_range = ZRange::full;
    std::optional<YConvention> out_y;
    bool flip_y = false;
    std::string swizzle;
    std::optional<PixelType> depth;
    bool keep_length = false, drop_alpha = false;
    PolarBits bits = PolarBits::b16;
    BRange b_range = BRange::automatic;
    std::string json;

    std::vector<std::string> written_reports() const override {
        return json.empty() ? std::vector<std::string>{} : std::vector<std::string>{json};
    }

    // Results of run(), written by write().
    YConvention y_out = YConvention::up;
    PixelType type = PixelType::u16;
    PixelBuffer stored;
    ConvertReport report_;
    PolarReport polar_report;
    StoreClamp clamped_;  // of the written file (half/float, --keep-length)

    const char* name() const override { return "convert"; }
    // Peak RSS over start-up at 2048x2048 RGB 16-bit: 305 MiB, 1.6 x the
    // reader's estimate (the decoded normals, the stored buffer and its
    // decoded copy for later stages).
    Status load(StageData& d) override { return load_with_estimate(*this, d, 1.75); }

    std::string settings() const override {
        std::string p = "from=" + std::string(to_string(from.encoding)) +
                        " input-z-range=" + std::string(to_string(from.z_range)) +
                        " input-swizzle=" + to_string(from.swizzle) + " to=" + to;
        if (to == kPolar)
            return p + " bits=" + std::string(to_string(bits)) +
                   " b-range=" + std::string(to_string(b_range));
        return p + " z-range=" + std::string(to_string(z_range)) + " swizzle=" + swizzle +
               " output-y=" + (out_y ? std::string(to_string(*out_y)) : "same") +
               " flip-y=" + (flip_y ? "1" : "0") + " normalize=" + (keep_length ? "0" : "1") +
               " alpha=" + (drop_alpha ? "0" : "1") +
               " depth=" + (depth ? std::string(to_string(*depth)) : "input");
    }

    Status decode(StageData& d, Image& alpha) {
        if (d.is<Samples>() && d.info.attribute(kPolarVersionKey).empty()) {
            Image normals;
            if (Status s = decode_layout(d.get<Samples>().image.view(), d.info.type, from, normals,
                                         common.exec);
                !s)
                return Status::error(s.code(), name(), d.origin, s.cause());
            if (from.swizzle.identity()) alpha = alpha_of(d);
            d.payload = Normals{std::move(normals), from.y, {}};
            return {};
        }
        return to_normals(d, {from.y, false}, common.exec, name());
    }

    Status run(StageData& d) override {
        if (Status s = check_report_path(json, output, {d.origin}); !s) return s;
        Image alpha;
        if (Status s = decode(d, alpha); !s) return s;
        Normals& n = d.get<Normals>();
        y_out = flip_y ? opposite(n.y) : out_y.value_or(n.y);
        if (to == kPolar) {
            PolarOptions o;
            o.bits = bits;
            o.b_range = b_range;
            o.source_y = y_out;
            o.exec = common.exec;
            PolarMap polar;
            if (Status s = normals_to_polar(n.image.view(), o, polar, &polar_report); !s)
                return Status::error(s.code(), name(), d.origin, s.cause());
            d.payload = Polar{std::move(polar)};
            return {};
        }
        ConvertOptions o;
        o.to.encoding = *parse_enum<NormalEncoding>(to);
        o.to.z_range = z_range;
        o.to.y = y_out;
        o.to.swizzle = *parse_swizzle(swizzle);
        o.normalize = !keep_length;
        o.keep_alpha = !drop_alpha;
        o.exec = common.exec;
        const std::string target =
            output_format_path(output.empty() ? "x.exr" : output, common.format);
        auto t = resolve_output_type(depth, d.info.type, target);
        if (!t) return t.status();
        type = t.value();
        o.type = type;
        auto r = convert_normals(n.image.view(), alpha.view(), o, &report_);
        if (!r) return Status::error(r.status().code(), name(), d.origin, r.status().cause());
        stored = std::move(r).value();
        clamped_ = clamp_to_storable(stored);  // --keep-length lengths beyond half's range
        // Later stages see what a reader of the output gets: the stored codes,
        // decoded (without the swizzle, which only moves channels).
        NormalLayout back = o.to;
        back.swizzle = {};
        Image normals;
        if (o.to.swizzle.identity() && downstream) {  // only a later stage reads them
            if (Status s =
                    decode_layout(stored_samples(stored).view(), type, back, normals, common.exec);
                !s)
                return Status::error(s.code(), name(), d.origin, s.cause());
            n.image = std::move(normals);
        }
        n.y = y_out;
        return {};
    }

    std::string report_json(const StageData& d) const {
        const ConvertReport& r = report_;
        return json::Object()
            .string("input", d.origin)
            .string("output", output)
            .string("to", to)
            .string("y", to_string(y_out))
            .string("depth", to_string(type))
            .integer("texels", r.texels)
            .integer("renormalized", r.renormalized)
            .integer("fallback_zero", r.zero)
            .integer("fallback_nonfinite", r.nonfinite)
            .integer("below_horizon", r.below_horizon)
            .integer("clamped_to_largest", clamped_.clamped)
            .number("max_deg", r.error.max_deg)
            .number("mean_deg", r.error.mean_deg)
            .number("p99_deg", r.error.p99_deg)
            .line();
    }

    Result<std::string> write(const StageData& d) override {
        if (to == kPolar) {
            if (Status s = write_polar_map(*this, d); !s) return s;
            const PolarReport& r = polar_report;
            const std::string text = json::Object()
                                         .string("input", d.origin)
                                         .string("output", output)
                                         .string("to", "polar")
                                         .string("bits", to_string(bits))
                                         .integer("texels", r.texels)
                                         .number("max_deg", r.max_deg)
                                         .number("mean_deg", r.mean_deg)
                                         .number("p99_deg", r.p99_deg)
                                         .line();
            if (Status s = write_report(json, text, output, {d.origin}); !s) return s;
            return "bumpkit: convert: wrote " + output + " (polar, " +
                   std::string(to_string(bits)) + "+" + std::string(to_string(bits)) +
                   " bits, b range " + std::string(to_string(r.b_range)) + ", y " +
                   std::string(to_string(y_out)) + ")\nstorage error: max " + number(r.max_deg) +
                   " deg, mean " + number(r.mean_deg) + " deg, p99 " + number(r.p99_deg) + " deg";
        }
        WriteOptions w = stage_write_options(*this, d, type);
        w.format = common.format.empty() ? "png" : common.format;
        if (Status s = write_image(output, stored, w); !s) return s;
        if (Status s = write_report(json, report_json(d), output, {d.origin}); !s) return s;
        const ConvertReport& r = report_;
        return "bumpkit: convert: wrote " + output + " (" + std::to_string(stored.width()) + "x" +
               std::to_string(stored.height()) + ", " + depth_label(type) + ", " + to +
               (swizzle.empty() ? std::string() : " swizzled " + swizzle) + ", " +
               std::to_string(stored.channels()) + " channels, y " + std::string(to_string(y_out)) +
               ", z range " + std::string(to_string(z_range)) +
               ")\nfixed: " + std::to_string(r.renormalized) + " renormalized, " +
               std::to_string(r.zero) + " zero-length and " + std::to_string(r.nonfinite) +
               " NaN/Inf stored as +Z, " + std::to_string(r.below_horizon) +
               " below the horizon moved to it\nstorage error: max " + number(r.error.max_deg) +
               " deg, mean " + number(r.error.mean_deg) + " deg, p99 " + number(r.error.p99_deg) +
               " deg over " + std::to_string(r.error.texels) + " texels" +
               stored_note(clamped_, type);
    }
};

}  // namespace

void add_convert(Registry& r) {
    auto stage = std::make_shared<ConvertStage>();
    CLI::App* sub = r.app.add_subcommand(
        "convert", "Change a normal map's encoding, Y convention, Z range, depth or channel order");
    sub->add_option("input", stage->input,
                    "Normal map (or polar map, known by its metadata; '-' for stdin)");
    add_stage_io(sub, *stage, "Converted map to write");
    add_enum(sub, "--from", stage->from.encoding, "Encoding of the input");
    add_enum(sub, "--y", stage->from.y,
             "Green convention of the input (up = OpenGL, down = DirectX)");
    add_enum(sub, "--input-z-range", stage->from.z_range, "How the input stores Z (8/16-bit)");
    sub->add_option_function<std::string>(
           "--input-swizzle",
           [stage](const std::string& s) { stage->from.swizzle = *parse_swizzle(s); },
           "Input channels in the order the encoding reads them, e.g. agb for X in alpha")
        ->type_name("CHANNELS")
        ->check(parsed_as(parse_swizzle, "1-4 of r g b a 0 1"));
    sub->add_option("--to", stage->to,
                    "Output encoding: rgb, rg, octahedral or polar (default rgb)")
        ->check(CLI::IsMember({"rgb", "rg", "octahedral", "polar"}));
    auto* flip = sub->add_flag("--flip-y", stage->flip_y,
                               "Output in the other Y convention (OpenGL <-> DirectX)");
    add_optional_enum(sub, "--output-y", stage->out_y,
                      "Green convention of the output (default: the input's)")
        ->excludes(flip);
    add_enum(sub, "--z-range", stage->z_range, "How the output stores Z (8/16-bit rgb)");
    sub->add_option("--swizzle", stage->swizzle,
                    "Output channels from the encoded ones (r g b, a = alpha) and 0 1, e.g. 1g0r")
        ->check(parsed_as(parse_swizzle, "1-4 of r g b a 0 1"));
    add_optional_enum(sub, "--depth", stage->depth,
                      "Output samples; default: the input's depth where the format stores it");
    sub->add_flag("--keep-length", stage->keep_length,
                  "Do not renormalize (rgb only; other encodings store unit vectors)");
    sub->add_flag("--drop-alpha", stage->drop_alpha, "Do not carry the input's alpha over");
    add_enum(sub, "--bits", stage->bits, "With --to polar: bits per angle");
    add_enum(sub, "--b-range", stage->b_range, "With --to polar: longitude range");
    sub->add_option("--json", stage->json, "Also write the report as JSON");
    sub->callback([stage, &r] { r.stage = std::make_unique<ConvertStage>(*stage); });
}

}  // namespace bumpkit::cli
