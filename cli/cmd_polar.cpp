// bumpkit polar IN -o OUT: normal map -> polar map (per-texel angles), and
// bumpkit polar --inverse IN -o OUT: polar map -> normal map. A chainable stage.
#include "json_writer.hpp"
#include "stage.hpp"

namespace bumpkit::cli {
namespace {

// Quantized polar maps go to PNG (2 channels, text metadata); float ones to
// EXR. TIFF would drop the layout metadata, so it is refused.
Status check_polar_output(const std::string& path, PolarBits bits) {
    const PixelType need = PolarLayout{bits, BRange::half, YConvention::up}.storage();
    const std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
    const bool png = ext == ".png" || ext == ".PNG", exr = ext == ".exr" || ext == ".EXR";
    if ((need == PixelType::f32 && !exr) || (need != PixelType::f32 && !png))
        return Status::error(ErrorCode::usage, "polar", path,
                             std::string("--bits ") + std::string(to_string(bits)) +
                                 " polar maps are written as " +
                                 (need == PixelType::f32 ? ".exr" : ".png") +
                                 " (the format must keep the layout metadata)");
    return {};
}

}  // namespace

Status write_polar_map(const Stage& stage, const StageData& d) {
    const std::string target =
        output_format_path(stage.output, stage.common.format.empty() ? "png" : stage.common.format);
    const PolarMap& polar = d.get<Polar>().map;
    if (Status s = check_polar_output(target, polar.layout.bits); !s) return s;
    WriteOptions w = stage_write_options(stage, d, polar.layout.storage());
    for (auto& kv : polar.layout.metadata())
        w.metadata.push_back(kv);
    w.channel_names = polar_channel_names();
    w.format = target.substr(target.size() - 3);
    return write_image(stage.output, polar_storage(polar), w);
}

namespace {

class PolarStage final : public Stage {
public:
    std::string json;

    std::vector<std::string> written_reports() const override {
        return json.empty() ? std::vector<std::string>{} : std::vector<std::string>{json};
    }
    PolarOptions options;
    NormalDecodeOptions decode;
    bool inverse = false;
    std::optional<PixelType> depth;  // inverse output
    std::optional<YConvention> out_y;
    PolarReport report_;
    PixelType polar_storage_ = PixelType::u16;  ///< --inverse: the polar map's stored type

    const char* name() const override { return "polar"; }

    std::string settings() const override {
        if (inverse)
            return "inverse=1" + (out_y ? " y=" + std::string(to_string(*out_y)) : std::string());
        return "bits=" + std::string(to_string(options.bits)) +
               " b-range=" + std::string(to_string(options.b_range));
    }

    Status run(StageData& d) override {
        if (inverse) return run_inverse(d);
        if (Status s = check_polar_output(
                output_format_path(output.empty() ? "x.png" : output, common.format), options.bits);
            !output.empty() && !s)
            return s;
        if (Status s = check_report_path(json, output, {d.origin}); !s) return s;
        if (d.is<Samples>() && !d.info.attribute(kPolarVersionKey).empty())
            return Status::error(  // before decoding: a clear message
                ErrorCode::usage, name(), d.origin,
                "is already a polar map (use --inverse to turn it back into normals)");
        if (Status s = to_normals(d, decode, common.exec, name()); !s) return s;
        const Normals& n = d.get<Normals>();
        PolarOptions o = options;
        o.source_y = n.y;
        o.exec = common.exec;
        PolarMap polar;
        if (Status s = normals_to_polar(n.image.view(), o, polar, &report_); !s)
            return Status::error(s.code(), name(), d.origin, s.cause());
        d.payload = Polar{std::move(polar)};
        return {};
    }

    Status run_inverse(StageData& d) {
        if (d.is<Samples>()) {
            auto p = polar_from_stored(d.get<Samples>().image, d.info.type, d.info.attributes,
                                       d.info.channel_names);
            if (!p)
                return Status::error(p.status().code(), "polar --inverse", d.origin,
                                     p.status().cause());
            d.payload = Polar{std::move(p).value()};
        }
        if (!d.is<Polar>())
            return Status::error(ErrorCode::usage, "polar --inverse", "",
                                 std::string("needs a polar map, not ") + kind_name(d));
        const PolarMap& polar = d.get<Polar>().map;
        Image normals;
        if (Status s = polar_to_normals(polar, common.exec, normals); !s)
            return Status::error(s.code(), "polar --inverse", d.origin, s.cause());
        polar_storage_ = polar.layout.storage();
        d.payload = Normals{std::move(normals), polar.layout.source_y, {}};
        return {};
    }

    std::string report_json(const StageData& d) const {
        const PolarReport& r = report_;
        return json::Object()
            .string("input", d.origin)
            .string("output", output)
            .string("bits", to_string(options.bits))
            .string("b_range", to_string(r.b_range))
            .integer("texels", r.texels)
            .number("max_deg", r.max_deg)
            .number("mean_deg", r.mean_deg)
            .number("p99_deg", r.p99_deg)
            .integer("fallback_zero", r.zero)
            .integer("fallback_nonfinite", r.nonfinite)
            .integer("below_horizon", r.below_horizon)
            .integer("moved_to_horizon", r.clamped)
            .line();
    }

    Result<std::string> write(const StageData& d) override {
        return inverse ? write_inverse(d) : write_forward(d);
    }

    Result<std::string> write_forward(const StageData& d) {
        if (Status s = write_polar_map(*this, d); !s) return s;
        if (Status s = write_report(json, report_json(d), output, {d.origin}); !s) return s;
        const PolarReport& r = report_;
        const PolarMap& polar = d.get<Polar>().map;
        return "bumpkit: polar: wrote " + output + " (" + std::to_string(polar.angles.width()) +
               "x" + std::to_string(polar.angles.height()) + ", " +
               std::string(to_string(options.bits)) + "+" + std::string(to_string(options.bits)) +
               " bits, b range " + std::string(to_string(r.b_range)) + ")\nstorage error: max " +
               number(r.max_deg) + " deg, mean " + number(r.mean_deg) + " deg, p99 " +
               number(r.p99_deg) + " deg over " + std::to_string(r.texels) +
               " texels\nfallback +Z: " + std::to_string(r.zero) + " zero-length, " +
               std::to_string(r.nonfinite) +
               " NaN/Inf; below the horizon (Nz < 0): " + std::to_string(r.below_horizon) +
               ", moved to it: " + std::to_string(r.clamped);
    }

    Result<std::string> write_inverse(const StageData& d) {
        const std::string target = output_format_path(output, common.format);
        auto type = resolve_output_type(depth, polar_storage_, target);
        if (!type) return type.status();
        const Normals& n = d.get<Normals>();
        const YConvention y = out_y.value_or(n.y);
        const PixelBuffer encoded = encode_normals(n.image.view(), type.value(), y, common.exec);
        WriteOptions w = stage_write_options(*this, d, type.value());
        w.format = common.format.empty() ? "png" : common.format;
        if (Status s = write_image(output, encoded, w); !s) return s;
        // What the output encoding adds on top of the polar map's own error.
        Image stored;
        if (Status s = decode_normals(stored_samples(encoded).view(), type.value(), {y, false},
                                      stored, common.exec);
            !s)
            return s;
        const AngularError e = angular_error(n.image.view(), stored.view(), common.exec);
        return "bumpkit: polar --inverse: wrote " + output + " (" + depth_label(w.type) + ", y " +
               std::string(to_string(y)) + ")\nencoding error: max " + number(e.max_deg) +
               " deg, mean " + number(e.mean_deg) + " deg, p99 " + number(e.p99_deg) + " deg";
    }
};

}  // namespace

void add_polar(Registry& r) {
    auto stage = std::make_shared<PolarStage>();
    CLI::App* sub =
        r.app.add_subcommand("polar", "Bake per-texel polar angles of a normal map (or --inverse)");
    sub->add_option("input", stage->input,
                    "Normal map (or polar map with --inverse; '-' for stdin)");
    add_stage_io(sub, *stage, "Polar map to write: .png (8-16 bits) or .exr (float)");
    add_enum(sub, "--bits", stage->options.bits,
             "Bits per angle; quantized angles are table indices");
    add_enum(sub, "--b-range", stage->options.b_range,
             "Longitude range: 180 (Nz >= 0 only), 360, or auto");
    add_enum(sub, "--y", stage->decode.y, "Green convention of the input normal map");
    add_enum(sub, "--encoding", stage->decode.encoding,
             "Float input: components signed or stored 0..1 (auto: from the values)");
    sub->add_flag("--reconstruct-z", stage->decode.reconstruct_z,
                  "Input has X and Y only: z = sqrt(1 - x^2 - y^2)");
    sub->add_option("--json", stage->json, "Also write the storage-error report as JSON");
    sub->add_flag("--inverse", stage->inverse, "Turn a polar map back into a normal map");
    add_optional_enum(sub, "--depth", stage->depth,
                      "With --inverse: output samples; default from the polar map");
    add_optional_enum(sub, "--output-y", stage->out_y,
                      "With --inverse: green convention of the output (default: the source map's)");
    sub->callback([stage, &r] { r.stage = std::make_unique<PolarStage>(*stage); });
}

}  // namespace bumpkit::cli
