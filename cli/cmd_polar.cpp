// bumpkit polar IN -o OUT: normal map -> polar map (per-texel angles), and
// bumpkit polar --inverse IN -o OUT: polar map -> normal map.
#include "common.hpp"

namespace bumpkit::cli {
namespace {

struct PolarArgs {
    std::string input, output, json;
    PolarOptions options;
    NormalDecodeOptions decode;
    bool inverse = false;
    std::optional<PixelType> depth;  // inverse output
    std::optional<YConvention> out_y;
    CommonOptions common;
};

// Quantized polar maps go to PNG (2 channels, text metadata); float ones to
// EXR. TIFF would drop the layout metadata, so it is refused.
Status check_polar_output(const std::string& path, PolarBits bits) {
    const auto types = storable_types(path);
    const PixelType need = PolarLayout{bits, BRange::half, YConvention::up}.storage();
    const std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
    const bool png = ext == ".png" || ext == ".PNG", exr = ext == ".exr" || ext == ".EXR";
    if ((need == PixelType::f32 && !exr) || (need != PixelType::f32 && !png))
        return Status::error(ErrorCode::usage, "polar", path,
                             std::string("--bits ") + std::string(to_string(bits)) +
                                 " polar maps are written as " +
                                 (need == PixelType::f32 ? ".exr" : ".png") +
                                 " (the format must keep the layout metadata)");
    (void)types;
    return {};
}

std::string report_json(const PolarArgs& a, const PolarReport& r) {
    return "{\"input\": " + json_string(a.input) + ", \"output\": " + json_string(a.output) +
           ", \"bits\": " + json_string(std::string(to_string(a.options.bits))) +
           ", \"b_range\": " + json_string(std::string(to_string(r.b_range))) +
           ", \"texels\": " + std::to_string(r.texels) + ", \"max_deg\": " + number(r.max_deg) +
           ", \"mean_deg\": " + number(r.mean_deg) + ", \"p99_deg\": " + number(r.p99_deg) +
           ", \"fallback_zero\": " + std::to_string(r.zero) +
           ", \"fallback_nonfinite\": " + std::to_string(r.nonfinite) +
           ", \"below_horizon\": " + std::to_string(r.below_horizon) +
           ", \"moved_to_horizon\": " + std::to_string(r.clamped) + "}\n";
}

int run_forward(PolarArgs& a) {
    if (Status s = check_polar_output(a.output, a.options.bits); !s) return report(s);
    if (Status s = check_report_path(a.json, a.output, {a.input}); !s) return report(s);
    auto loaded = read_image(a.input, a.common.read);
    if (!loaded) return report(loaded.status());
    const ImageInfo& info = loaded.value().info;
    if (!info.attribute("bumpkit:polar:version").empty())  // before decoding: a clear message
        return report(
            Status::error(ErrorCode::usage, "polar", a.input,
                          "is already a polar map (use --inverse to turn it back into normals)"));
    Image normals;
    if (Status s = decode_normals(loaded.value().pixels.view(), info.type, a.decode, normals); !s)
        return report(Status::error(s.code(), "polar", a.input, s.cause()));
    loaded.value().pixels = Image();
    PolarOptions o = a.options;
    o.source_y = a.decode.y;
    o.exec = a.common.exec;
    PolarMap map;
    PolarReport r;
    if (Status s = normals_to_polar(normals.view(), o, map, &r); !s)
        return report(Status::error(s.code(), "polar", a.input, s.cause()));
    WriteOptions w;
    w.type = map.layout.storage();
    w.metadata = provenance("polar", "bits=" + std::string(to_string(o.bits)) +
                                         " b-range=" + std::string(to_string(map.layout.b_range)) +
                                         " y=" + std::string(to_string(o.source_y)));
    for (auto& kv : map.layout.metadata())
        w.metadata.push_back(kv);
    w.protected_paths = {a.input};
    w.channel_names = polar_channel_names();
    if (Status s = write_image(a.output, polar_storage(map), w); !s) return report(s);
    if (Status s = write_report(a.json, report_json(a, r), a.output, {a.input}); !s)
        return report(s);
    inform(a.common.quiet,
           "bumpkit: polar: wrote " + a.output + " (" + std::to_string(info.width) + "x" +
               std::to_string(info.height) + ", " + std::string(to_string(o.bits)) + "+" +
               std::string(to_string(o.bits)) + " bits, b range " +
               std::string(to_string(r.b_range)) + ")\n" + "storage error: max " +
               number(r.max_deg) + " deg, mean " + number(r.mean_deg) + " deg, p99 " +
               number(r.p99_deg) + " deg over " + std::to_string(r.texels) + " texels\n" +
               "fallback +Z: " + std::to_string(r.zero) + " zero-length, " +
               std::to_string(r.nonfinite) + " NaN/Inf; below the horizon (Nz < 0): " +
               std::to_string(r.below_horizon) + ", moved to it: " + std::to_string(r.clamped));
    return 0;
}

int run_inverse(PolarArgs& a) {
    auto loaded = read_image(a.input, a.common.read);
    if (!loaded) return report(loaded.status());
    auto polar =
        polar_from_stored(loaded.value().pixels, loaded.value().info.type,
                          loaded.value().info.attributes, loaded.value().info.channel_names);
    if (!polar)
        return report(Status::error(polar.status().code(), "polar --inverse", a.input,
                                    polar.status().cause()));
    auto type = resolve_output_type(a.depth, polar.value().layout.storage(), a.output);
    if (!type) return report(type.status());
    Image normals;
    if (Status s = polar_to_normals(polar.value(), a.common.exec, normals); !s)
        return report(Status::error(s.code(), "polar --inverse", a.input, s.cause()));
    const YConvention y = a.out_y.value_or(polar.value().layout.source_y);
    const PixelBuffer encoded = encode_normals(normals.view(), type.value(), y);
    WriteOptions w;
    w.type = type.value();
    w.metadata = provenance("polar", "inverse=1 y=" + std::string(to_string(y)));
    w.protected_paths = {a.input};
    if (Status s = write_image(a.output, encoded, w); !s) return report(s);
    // What the output encoding adds on top of the polar map's own error.
    Image stored;
    if (Status s = decode_normals(stored_samples(encoded).view(), type.value(), {y, false}, stored);
        !s)
        return report(s);
    const AngularError e = angular_error(normals.view(), stored.view());
    inform(a.common.quiet, "bumpkit: polar --inverse: wrote " + a.output + " (" +
                               depth_label(w.type) + ", y " + std::string(to_string(y)) +
                               ")\nencoding error: max " + number(e.max_deg) + " deg, mean " +
                               number(e.mean_deg) + " deg, p99 " + number(e.p99_deg) + " deg");
    return 0;
}

}  // namespace

void add_polar(Registry& r) {
    auto args = std::make_shared<PolarArgs>();
    CLI::App* sub =
        r.app.add_subcommand("polar", "Bake per-texel polar angles of a normal map (or --inverse)");
    sub->add_option("input", args->input, "Normal map (or polar map with --inverse)")->required();
    sub->add_option("-o,--output", args->output,
                    "Polar map to write: .png (8-16 bits) or .exr (float)")
        ->required();
    add_enum(sub, "--bits", args->options.bits,
             "Bits per angle; quantized angles are table indices");
    add_enum(sub, "--b-range", args->options.b_range,
             "Longitude range: 180 (Nz >= 0 only), 360, or auto");
    add_enum(sub, "--y", args->decode.y, "Green convention of the input normal map");
    sub->add_flag("--reconstruct-z", args->decode.reconstruct_z,
                  "Input has X and Y only: z = sqrt(1 - x^2 - y^2)");
    sub->add_option("--json", args->json, "Also write the storage-error report as JSON");
    sub->add_flag("--inverse", args->inverse, "Turn a polar map back into a normal map");
    sub->add_option_function<std::string>(
           "--depth", [args](const std::string& s) { args->depth = parse_enum<PixelType>(s); },
           "With --inverse: output samples " + enum_choices<PixelType>() +
               " (default from the polar map)")
        ->type_name("DEPTH")
        ->check(CLI::IsMember({"8", "16", "half", "float"}));
    sub->add_option_function<std::string>(
           "--output-y", [args](const std::string& s) { args->out_y = parse_enum<YConvention>(s); },
           "With --inverse: green convention of the output (default: the source map's)")
        ->type_name("up|down")
        ->check(CLI::IsMember({"up", "down"}));
    add_common_options(sub, args->common);
    sub->callback([args, &r] {
        r.action = [args] { return args->inverse ? run_inverse(*args) : run_forward(*args); };
    });
}

}  // namespace bumpkit::cli
