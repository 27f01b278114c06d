// bumpkit to-height IN -o OUT: normal map -> height map by a least-squares
// Poisson solve (a chainable stage; from-height can follow it).
#include <algorithm>

#include "json_writer.hpp"
#include "stage.hpp"

namespace bumpkit::cli {
namespace {

class ToHeightStage final : public Stage {
public:
    NormalToHeightOptions options;
    std::optional<double> strength, texel_strength;
    NormalDecodeOptions decode;
    std::optional<PixelType> depth;
    std::string json;

    std::vector<std::string> written_reports() const override {
        return json.empty() ? std::vector<std::string>{} : std::vector<std::string>{json};
    }
    NormalToHeightReport report_;
    StoreClamp clamped_;  // of the written file (half/float)

    const char* name() const override { return "to-height"; }
    // Peak RSS over start-up at 2048x2048 RGB 16-bit: 173 MiB, 0.9 x the
    // reader's estimate (FFTW plans and the DCT buffers): 1.25 leaves room.
    Status load(StageData& d) override { return load_with_estimate(*this, d, 1.25); }

    NormalToHeightOptions resolved() const {
        NormalToHeightOptions o = options;
        if (strength) o.strength = *strength;
        o.texel_strength = texel_strength;
        return o;
    }

    std::string settings() const override { return describe(resolved()); }

    // 16-bit where the format stores it (PNG, TIFF), else float (EXR).
    Result<PixelType> output_type() const {
        const std::string target = output_format_path(output, common.format);
        if (depth) return resolve_output_type(depth, PixelType::u16, target);
        const auto types = storable_types(target);
        for (PixelType t : {PixelType::u16, PixelType::f32})
            if (std::find(types.begin(), types.end(), t) != types.end()) return t;
        return resolve_output_type(std::nullopt, PixelType::u16, target);
    }

    Status run(StageData& d) override {
        if (!output.empty())
            if (auto t = output_type(); !t) return t.status();
        if (Status s = check_report_path(json, output, {d.origin}); !s) return s;
        if (d.is<Samples>() && !d.info.attribute(kPolarVersionKey).empty())
            return Status::error(ErrorCode::usage, name(), d.origin,
                                 "is a polar map (turn it into normals first: polar --inverse)");
        if (Status s = to_normals(d, decode, common.exec, name()); !s) return s;
        Image heights;
        if (Status s =
                normals_to_height(d.get<Normals>().image.view(), resolved(), heights, &report_);
            !s)
            return Status::error(s.code(), name(), d.origin, s.cause());
        d.payload = Samples{std::move(heights)};  // what from-height reads
        return {};
    }

    std::string report_json(const StageData& d) const {
        const NormalToHeightReport& r = report_;
        const Image& heights = d.get<Samples>().image;
        return json::Object()
            .string("input", d.origin)
            .string("output", output)
            .integer("width", heights.width())
            .integer("height", heights.height())
            .string("solver", r.solver)
            .string("edge", to_string(options.edge))
            .string("range", to_string(options.range))
            .number("gain", to_height_gain(resolved(), heights.width()))
            .number("residual_rms", r.residual_rms)
            .number("residual_relative", r.residual_relative)
            .number("raw_range", r.raw_range)
            .integer("clamped_nz", r.clamped_nz)
            .integer("flat_fallback", r.flat_fallback)
            .integer("clamped_to_largest", clamped_.clamped)
            .line();
    }

    Result<std::string> write(const StageData& d) override {
        auto type = output_type();
        if (!type) return type.status();
        WriteOptions w = stage_write_options(*this, d, type.value());
        w.format = common.format.empty() ? "png" : common.format;
        const Image& heights = d.get<Samples>().image;
        PixelBuffer stored = quantize(heights.view(), type.value(), common.exec);
        clamped_ = clamp_to_storable(stored);  // raw heights beyond half's range
        if (Status s = write_image(output, stored, w); !s) return s;
        if (Status s = write_report(json, report_json(d), output, {d.origin}); !s) return s;
        const NormalToHeightReport& r = report_;
        return "bumpkit: to-height: wrote " + output + " (" + std::to_string(heights.width()) +
               "x" + std::to_string(heights.height()) + ", " + depth_label(w.type) + " grey, " +
               settings() + ")\nsolver: " + r.solver + "; residual: rms " + number(r.residual_rms) +
               " height/texel (" + number(r.residual_relative) +
               " of the slopes' rms); raw height range " + number(r.raw_range) +
               "\nclamped n_z: " + std::to_string(r.clamped_nz) +
               " texels; zero/NaN normals read as flat: " + std::to_string(r.flat_fallback) +
               stored_note(clamped_, w.type);
    }
};

}  // namespace

void add_to_height(Registry& r) {
    auto stage = std::make_shared<ToHeightStage>();
    auto& o = stage->options;
    CLI::App* sub = r.app.add_subcommand(
        "to-height", "Integrate a normal map back into a height map (least-squares Poisson solve)");
    sub->add_option("input", stage->input, "Normal map ('-' for stdin)");
    add_stage_io(sub, *stage, "Height map to write: .png/.tif (16-bit) or .exr (float)");
    add_enum(sub, "--y", stage->decode.y, "Green convention of the input normal map");
    add_enum(sub, "--encoding", stage->decode.encoding,
             "Float input: components signed or stored 0..1 (auto: from the values)");
    sub->add_flag("--reconstruct-z", stage->decode.reconstruct_z,
                  "Input has X and Y only: z = sqrt(1 - x^2 - y^2)");
    auto* strength =
        sub->add_option("--strength", stage->strength,
                        "from-height's --strength the map was made with: height range (0..1) / "
                        "texture width (default " +
                            std::to_string(kDefaultStrength) + ")")
            ->check(Range(0.0, kMaxStrength));
    sub->add_option("--texel-strength", stage->texel_strength,
                    "from-height's --texel-strength: gain per texel (overrides --strength)")
        ->check(Range(0.0, kMaxStrength))
        ->excludes(strength);
    add_enum(sub, "--edge", o.edge,
             "wrap: periodic (tileable) solve; clamp, mirror: Neumann; per axis, e.g. "
             "wrap,clamp for a latitude-longitude map");
    add_enum(sub, "--range", o.range, "normalize: heights 0..1; raw: from-height's height units");
    sub->add_option_function<std::string>(
           "--depth", [stage](const std::string& s) { stage->depth = parse_enum<PixelType>(s); },
           "Output samples: " + enum_choices<PixelType>() + " (default 16, float for .exr)")
        ->type_name("DEPTH")
        ->check(CLI::IsMember({"8", "16", "half", "float"}));
    sub->add_option("--json", stage->json, "Also write the solve report as JSON");
    sub->callback([stage, &r] { r.stage = std::make_unique<ToHeightStage>(*stage); });
}

}  // namespace bumpkit::cli
