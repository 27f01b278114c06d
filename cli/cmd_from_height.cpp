// bumpkit from-height IN -o OUT: height map -> normal map (a chainable stage).
#include <algorithm>
#include <cfloat>

#include "stage.hpp"

namespace bumpkit::cli {
namespace {

class FromHeightStage final : public Stage {
public:
    HeightToNormalOptions options;
    std::optional<double> strength, texel_strength;
    std::optional<PixelType> depth;
    std::optional<double> nan_as;  // any finite double; stored as float, clamped to FLT_MAX
    int compression = -1;
    Image heights_;  ///< the input, kept for this stage's own (fused) output

    const char* name() const override { return "from-height"; }

    HeightToNormalOptions resolved() const {
        HeightToNormalOptions o = options;
        if (strength) o.strength = *strength;
        o.texel_strength = texel_strength;
        if (nan_as)
            o.nan_as = static_cast<float>(std::clamp(*nan_as, -double{FLT_MAX}, double{FLT_MAX}));
        o.exec = common.exec;
        return o;
    }

    std::string settings() const override { return describe(resolved()); }

    Status run(StageData& d) override {
        if (!d.is<Samples>())
            return Status::error(ErrorCode::usage, name(), "",
                                 std::string("needs a height map, not ") + kind_name(d));
        if (options.keep_alpha && !output.empty() &&
            !format_stores_alpha(output_format_path(output, common.format)))
            return Status::error(ErrorCode::usage, "--keep-alpha", output,
                                 "this format (JPEG) stores no alpha channel");
        heights_ = std::move(d.get<Samples>().image);
        // Downstream stages get float normals in the Y-up frame; this stage's
        // own output is encoded from the heights with its --y (fused kernel).
        // When no stage follows, only the encoded output is made (write(),
        // whose fused kernel makes the same checks).
        Image normals;
        if (downstream) {
            HeightToNormalOptions up = resolved();
            up.y = YConvention::up;
            if (Status s = height_to_normal(heights_.view(), up, normals); !s)
                return Status::error(s.code(), name(), d.origin, s.cause());
        }
        d.payload = Normals{std::move(normals), options.y};
        return {};
    }

    Result<std::string> write(const StageData& d) override {
        const std::string target = output_format_path(output, common.format);
        auto type = resolve_output_type(depth, d.info.type, target);
        if (!type) return type.status();
        PixelBuffer normals;
        if (Status s = height_to_normal_encoded(heights_.view(), resolved(), type.value(), normals);
            !s)
            return Status::error(s.code(), name(), d.origin, s.cause());
        WriteOptions w = stage_write_options(*this, d, type.value());
        w.compression = compression;
        w.format = common.format.empty() ? "png" : common.format;
        if (Status s = write_image(output, normals, w); !s) return s;
        return "bumpkit: from-height: wrote " + output + " (" + std::to_string(normals.width()) +
               "x" + std::to_string(normals.height()) + ", " + depth_label(w.type) +
               (normals.channels() == 4 ? " RGBA" : " RGB") + ", " + settings() + ")";
    }
};

}  // namespace

void add_from_height(Registry& r) {
    auto stage = std::make_shared<FromHeightStage>();
    auto& o = stage->options;
    CLI::App* sub =
        r.app.add_subcommand("from-height", "Convert a height map into a tangent-space normal map");
    sub->add_option("input", stage->input,
                    "Height map (PNG, TIFF, EXR, TGA, JPEG, DDS, ...; '-' for stdin)");
    add_stage_io(sub, *stage, "Normal map to write (.png, .tif, .exr, .tga, ...)");
    add_enum(sub, "--kernel", o.kernel, "Gradient kernel, all in the same slope units");
    auto* strength = sub->add_option("--strength", stage->strength,
                                     "Height range (0..1) divided by the width the texture covers; "
                                     "resolution independent (default " +
                                         std::to_string(kDefaultStrength) + ")")
                         ->check(Range(0.0, kMaxStrength));
    sub->add_option("--texel-strength", stage->texel_strength,
                    "Gain per texel, as other tools define strength (overrides --strength)")
        ->check(Range(0.0, kMaxStrength))
        ->excludes(strength);
    add_enum(sub, "--edge", o.edge, "Samples outside the image");
    add_enum(sub, "--y", o.y, "Green channel: up = OpenGL, down = DirectX");
    add_enum(sub, "--channel", o.channel, "Channel that holds the height");
    sub->add_flag("--invert", o.invert, "Treat values as depths (1 - h)");
    sub->add_flag("--keep-alpha", o.keep_alpha, "Copy the input alpha to the output alpha");
    add_optional_enum(sub, "--depth", stage->depth,
                      "Output samples; default: the input's depth where the format stores it");
    sub->add_option("--nan-as", stage->nan_as,
                    "Replace NaN/Inf heights by this value (default: error)")
        ->check(finite_number());
    sub->add_option("--compression", stage->compression, "PNG zlib level / TIFF zip level (0-9)")
        ->check(Range(0, 9));
    sub->callback([stage, &r] { r.stage = std::make_unique<FromHeightStage>(*stage); });
}

}  // namespace bumpkit::cli
