// bumpkit compare A B: angular error between normal maps, or per-channel error
// in levels between images; exit 1 when outside --tolerance (for scripts and
// CI), --heatmap OUT of the per-texel error. A check stage: in a chain the
// previous stage's result is A (`from-height h.png then compare golden.png`).
#include "json_writer.hpp"
#include "stage.hpp"

namespace bumpkit::cli {
namespace {

constexpr int kCheckFailed = 1;  // README: "a check ran and failed"

struct CompareArgs {
    std::string a, b, heatmap, json;
    CompareAs as = CompareAs::automatic;
    YConvention y = YConvention::up;
    std::optional<YConvention> y_b;
    bool reconstruct_z = false;
    SampleRange encoding = SampleRange::automatic;
    std::optional<double> tolerance;
    std::optional<double> heatmap_scale;
    CommonOptions common;
    std::vector<std::string> protect;  ///< files the reports must not replace
};

std::string report_json(const CompareArgs& a, const CompareResult& r, bool pass) {
    json::Object o;
    o.string("a", a.a).string("b", a.b).string("as", to_string(r.as));
    if (r.as == CompareAs::normals) {
        const AngularError& e = r.angular;
        o.integer("texels", e.texels)
            .integer("skipped", e.skipped)
            .number("max_deg", e.max_deg)
            .number("mean_deg", e.mean_deg)
            .number("rms_deg", e.rms_deg)
            .number("p99_deg", e.p99_deg);
    } else {
        json::Array channels;
        for (const auto& c : r.channels)
            channels.raw(json::Object()
                             .number("max_levels", c.max_levels)
                             .number("mean_levels", c.mean_levels)
                             .number("rms_levels", c.rms_levels)
                             .str());
        o.number("max_levels", r.max_levels).array("channels", channels);
    }
    if (a.tolerance) o.number("tolerance", *a.tolerance);
    return o.boolean("pass", pass).line();
}

// The heatmap: float EXR of the values themselves, else 8-bit grey with 255
// at the scale (--heatmap-scale, else the tolerance, else the maximum).
Status write_heatmap(const CompareArgs& a, const CompareResult& r) {
    const ConstImageView h = r.heatmap.view();
    const bool exr = a.heatmap.size() >= 4 && a.heatmap.substr(a.heatmap.size() - 4) == ".exr";
    WriteOptions w;
    w.protected_paths = a.protect;
    w.metadata = provenance("compare", std::string("as=") + std::string(to_string(r.as)));
    if (exr) {
        PixelBuffer px(PixelType::f32, h.width, h.height, 1);
        for (int y = 0; y < h.height; ++y)
            std::copy_n(h.row(y), h.width, px.row<float>(y));
        w.type = PixelType::f32;
        return write_image(a.heatmap, px, w);
    }
    const double worst = r.as == CompareAs::normals ? r.angular.max_deg : r.max_levels;
    const double scale = a.heatmap_scale ? *a.heatmap_scale : a.tolerance ? *a.tolerance : worst;
    PixelBuffer px(PixelType::u8, h.width, h.height, 1);
    for (int y = 0; y < h.height; ++y)
        for (int x = 0; x < h.width; ++x) {
            const double e = h.row(y)[x];
            const double v = scale > 0 ? e / scale : (e > 0 ? 1.0 : 0.0);
            px.row<std::uint8_t>(y)[x] =
                static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
        }
    w.type = PixelType::u8;
    return write_image(a.heatmap, px, w);
}

// Compares A (samples as read, or a chain's normals) with the file B; returns
// the verdict, or an error.
Result<int> check(const CompareArgs& a, const CompareInput& ca) {
    auto ib = read_image(a.b, a.common.read);
    if (!ib) return ib.status();
    CompareInput cb{ib.value().pixels.view(),
                    ib.value().info.type,
                    {a.y_b.value_or(a.y), a.reconstruct_z, ChannelLayout::automatic, a.encoding}};
    auto r = compare_images(ca, cb, a.as, a.common.exec);
    if (!r)
        return Status::error(r.status().code(), "compare", a.a + " and " + a.b, r.status().cause());
    const CompareResult& res = r.value();
    if (res.as == CompareAs::normals) {
        const CompareInput* cbp = &cb;
        for (const auto& [file, in] : {std::pair{&a.a, &ca}, std::pair{&a.b, cbp}}) {
            DecodedAs as{in->decode.layout, in->decode.encoding};
            if (as.layout == ChannelLayout::automatic)
                as.layout = detect_normal_layout(in->samples, in->type);
            if (as.encoding == SampleRange::automatic)
                as.encoding = detect_sample_range(in->samples, in->type);
            note_decoded("compare", *file, as, in->type);
        }
    }
    const double worst = res.as == CompareAs::normals ? res.angular.max_deg : res.max_levels;
    const bool pass = !a.tolerance || worst <= *a.tolerance;
    if (!a.heatmap.empty())
        if (Status s = write_heatmap(a, res); !s) return s;
    if (!a.json.empty())
        if (Status s = write_report(a.json, report_json(a, res, pass), a.heatmap, a.protect); !s)
            return s;
    std::string line =
        "bumpkit: compare: " + a.a + " vs " + a.b + " (" + std::string(to_string(res.as)) + "): ";
    if (res.as == CompareAs::normals)
        line += "max " + number(res.angular.max_deg) + " deg, mean " +
                number(res.angular.mean_deg) + ", rms " + number(res.angular.rms_deg) + ", p99 " +
                number(res.angular.p99_deg) + " over " + std::to_string(res.angular.texels) +
                " texels" +
                (res.angular.skipped
                     ? ", " + std::to_string(res.angular.skipped) + " zero or non-finite skipped"
                     : std::string());
    else
        line += "max " + number(res.max_levels) + " 8-bit levels (" +
                number(res.max_levels * 257.0) + " 16-bit)";
    if (a.tolerance)
        line += (pass ? "; within --tolerance " : "; OUTSIDE --tolerance ") + number(*a.tolerance);
    inform(a.common.quiet && pass, line);
    return pass ? 0 : kCheckFailed;
}

class CompareStage final : public Stage {
public:
    CompareArgs args;

    const char* name() const override { return "compare"; }
    // Peak RSS over start-up at 2048x2048 RGB 16-bit: 216 MiB, 1.1 x the
    // reader's estimate for A (B is read and decoded too).
    Status load(StageData& d) override { return load_with_estimate(*this, d, 1.5); }
    std::string settings() const override { return "as=" + std::string(to_string(args.as)); }
    bool writes_output() const override { return false; }
    Result<std::string> write(const StageData&) override { return std::string(); }

    Status run(StageData& d) override {
        CompareArgs a = args;
        a.common = common;
        a.protect = {d.origin, a.b};
        if (Status s = check_report_path(a.json, a.heatmap, a.protect); !s) return s;
        Result<int> v = kCheckFailed;
        if (d.is<Samples>()) {
            a.a = d.origin;
            v = check(a, {d.get<Samples>().image.view(),
                          d.info.type,
                          {a.y, a.reconstruct_z, ChannelLayout::automatic, a.encoding}});
        } else {
            if (d.is<Shaded>())
                return Status::error(ErrorCode::usage, name(), "",
                                     "compares normal maps in a chain; compare a preview "
                                     "through the file shade writes");
            if (Status s = to_normals(d, {}, common.exec, name()); !s) return s;
            // The chain's normals are in the Y-up frame; B is in the chain's
            // convention unless --b-y says otherwise.
            a.a = d.origin + " (after the chain)";
            a.y = YConvention::up;
            const Normals& n = d.get<Normals>();
            if (!a.y_b) a.y_b = n.y;
            v = check(a, {n.image.view(), PixelType::f32, {YConvention::up, false}});
        }
        if (!v) return v.status();
        verdict = v.value();
        return {};
    }
};

}  // namespace

void add_compare(Registry& r) {
    auto stage = std::make_shared<CompareStage>();
    CompareArgs* args = &stage->args;
    CLI::App* sub = r.app.add_subcommand(
        "compare",
        "Compare two normal maps (angular error) or images (levels); exit 1 outside "
        "--tolerance");
    sub->add_option("a", stage->input, "First image ('-' for stdin)")->required();
    sub->add_option("b", args->b, "Second image")->required();
    add_enum(sub, "--as", args->as, "What to compare");
    add_enum(sub, "--y", args->y, "Green convention of the normal maps");
    // --b-y like blend's --detail-y (the operand, then what of it); --y-b,
    // its first name, still works.
    add_optional_enum(sub, "--b-y,--y-b", args->y_b,
                      "Green convention of B when it differs from A's");
    sub->add_flag("--reconstruct-z", args->reconstruct_z,
                  "Rebuild Z from X and Y even for 3-channel maps");
    add_enum(sub, "--encoding", args->encoding,
             "Float inputs: components signed or stored 0..1 (auto: from the values)");
    sub->add_option_function<double>(
           "--tolerance", [args](double v) { args->tolerance = v; },
           "Largest error that passes: degrees (normals) or 8-bit levels (image)")
        ->check(Range(0.0, 1e9));
    sub->add_option("--heatmap", args->heatmap,
                    "Per-texel error image (.exr: the values; else 8-bit, 255 at the scale)");
    sub->add_option_function<double>(
           "--heatmap-scale", [args](double v) { args->heatmap_scale = v; },
           "Error drawn white in an 8-bit heatmap (default: the tolerance, else the maximum)")
        ->check(Range(0.0, 1e9));
    sub->add_option("--json", args->json, "Write the statistics as JSON");
    add_common_options(sub, stage->common);
    sub->callback([stage, &r] { r.stage = std::make_unique<CompareStage>(*stage); });
}

}  // namespace bumpkit::cli
