// bumpkit blend BASE DETAIL -o OUT: a detail normal map blended onto a base
// (reoriented normal mapping by default; formulas in bumpkit/blend.hpp). A
// chainable stage: in a chain the previous stage's normals are the base.
#include <tuple>

#include "bumpkit/parse.hpp"
#include "stage.hpp"

namespace bumpkit::cli {
namespace {

class BlendStage final : public Stage {
public:
    std::string detail;
    BlendOptions options;
    YConvention y = YConvention::up;
    std::optional<YConvention> detail_y, out_y;
    bool reconstruct_z = false;
    SampleRange encoding = SampleRange::automatic;
    std::optional<PixelType> depth;

    Image alpha;  // the base's, kept
    PixelBuffer stored;
    ConvertReport report_;
    std::string detail_tile;  ///< "U,V" or empty (automatic)
    PixelType type = PixelType::u16;

    const char* name() const override { return "blend"; }
    // Peak RSS over start-up at 2048x2048 RGB 16-bit: 401 MiB, 2.1 x the
    // reader's estimate for the base (the detail is read and decoded too).
    Status load(StageData& d) override { return load_with_estimate(*this, d, 2.25); }

    std::string settings() const override {
        return "mode=" + std::string(to_string(options.mode)) +
               " detail-strength=" + number(options.detail_strength) +
               " detail-tile=" + (detail_tile.empty() ? "auto" : detail_tile) +
               " y=" + std::string(to_string(y)) +
               " detail-y=" + std::string(to_string(detail_y.value_or(y))) +
               " output-y=" + (out_y ? std::string(to_string(*out_y)) : "same") +
               " depth=" + (depth ? std::string(to_string(*depth)) : "input");
    }

    Status run(StageData& d) override {
        alpha = alpha_of(d);
        if (Status s = to_normals(d, {y, reconstruct_z, ChannelLayout::automatic, encoding},
                                  common.exec, name());
            !s)
            return s;
        ImageInfo info;
        auto det = read_normals(
            detail, common.read,
            {detail_y.value_or(y), reconstruct_z, ChannelLayout::automatic, encoding}, &info);
        if (!det) return det.status();
        BlendOptions o = options;
        o.exec = common.exec;
        if (!detail_tile.empty())
            std::tie(o.detail_tile_u, o.detail_tile_v) = *parse_pair(detail_tile);
        Image blended;
        const Normals& base = d.get<Normals>();
        if (Status s = blend_normals(base.image.view(), det.value().view(), o, blended); !s)
            return Status::error(s.code(), name(), d.origin + " and " + detail, s.cause());
        const YConvention y_out = out_y.value_or(base.y);
        ConvertOptions c;
        c.to.y = y_out;
        c.exec = common.exec;
        const std::string target =
            output_format_path(output.empty() ? "x.exr" : output, common.format);
        auto t = resolve_output_type(depth, d.info.type, target);
        if (!t) return t.status();
        type = c.type = t.value();
        auto r = convert_normals(blended.view(), alpha.view(), c, &report_);
        if (!r) return Status::error(r.status().code(), name(), d.origin, r.status().cause());
        stored = std::move(r).value();
        d.payload = Normals{std::move(blended), y_out, {}};
        return {};
    }

    Result<std::string> write(const StageData& d) override {
        WriteOptions w = stage_write_options(*this, d, type);
        w.format = common.format.empty() ? "png" : common.format;
        if (Status s = write_image(output, stored, w); !s) return s;
        return "bumpkit: blend: wrote " + output + " (" + std::to_string(stored.width()) + "x" +
               std::to_string(stored.height()) + ", " + depth_label(type) + ", " +
               std::string(to_string(options.mode)) + ", detail strength " +
               number(options.detail_strength) + ", y " +
               std::string(to_string(d.get<Normals>().y)) + ")\nstorage error: max " +
               number(report_.error.max_deg) + " deg, mean " + number(report_.error.mean_deg) +
               " deg";
    }
};

}  // namespace

void add_blend(Registry& r) {
    auto stage = std::make_shared<BlendStage>();
    CLI::App* sub = r.app.add_subcommand(
        "blend", "Blend a detail normal map onto a base (reoriented normal mapping by default)");
    sub->add_option("base", stage->input, "Base normal map (or polar map; '-' for stdin)");
    sub->add_option("detail", stage->detail,
                    "Detail normal map, tiled over the base (see --detail-tile)")
        ->required();
    add_stage_io(sub, *stage, "Blended normal map to write");
    add_enum(sub, "--mode", stage->options.mode,
             "rnm = reoriented normal mapping, udn, whiteout, linear (Barre-Brisebois & Hill "
             "2012)");
    sub->add_option("--detail-strength", stage->options.detail_strength,
                    "Scale of the detail's slopes: 0 = base only, 1 = as it is (default 1)")
        ->check(Range(0.0, kMaxDetailStrength));
    sub->add_option("--detail-tile", stage->detail_tile,
                    "Repeat the detail U,V times across the base (nearest texel; default: 1,1 "
                    "for equal sizes, base/detail when the sizes divide)")
        ->check(parsed_as(
            [](const std::string& s) {
                const auto p = parse_pair(s);
                return p && p->first > 0 && p->second > 0 && p->first <= kMaxDetailTile &&
                       p->second <= kMaxDetailTile;
            },
            "U,V (each in (0, 65536])"));
    add_enum(sub, "--y", stage->y, "Green convention of the maps");
    add_optional_enum(sub, "--detail-y", stage->detail_y,
                      "Green convention of the detail when it differs from the base's");
    add_optional_enum(sub, "--output-y", stage->out_y,
                      "Green convention of the output (default: the base's)");
    add_enum(sub, "--encoding", stage->encoding,
             "Float inputs: components signed or stored 0..1 (auto: from the values)");
    sub->add_flag("--reconstruct-z", stage->reconstruct_z, "Both maps store X and Y only");
    add_optional_enum(sub, "--depth", stage->depth,
                      "Output samples; default: the base's depth where the format stores it");
    sub->callback([stage, &r] { r.stage = std::make_unique<BlendStage>(*stage); });
}

}  // namespace bumpkit::cli
