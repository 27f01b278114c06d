// bumpkit from-height IN -o OUT: height map -> normal map.
#include "common.hpp"

namespace bumpkit::cli {
namespace {

struct FromHeightArgs {
    std::string input, output;
    HeightToNormalOptions options;
    std::optional<double> strength, texel_strength;
    std::optional<PixelType> depth;
    std::optional<float> nan_as;
    int compression = -1;
    CommonOptions common;
};

int run_from_height(FromHeightArgs& a) {
    HeightToNormalOptions o = a.options;
    if (a.strength) o.strength = *a.strength;
    o.texel_strength = a.texel_strength;
    o.nan_as = a.nan_as;
    o.exec = a.common.exec;
    if (same_file(a.input, a.output))
        return report(Status::error(ErrorCode::usage, "from-height", a.output,
                                    "output would overwrite the input"));
    auto type = resolve_output_type(a.depth, PixelType::u8, a.output);  // format check first
    if (!type) return report(type.status());

    auto loaded = read_image(a.input, a.common.read);
    if (!loaded) return report(loaded.status());
    type = resolve_output_type(a.depth, loaded.value().info.type, a.output);
    if (!type) return report(type.status());

    PixelBuffer normals;
    if (Status s = height_to_normal_encoded(loaded.value().pixels.view(), o, type.value(), normals);
        !s)
        return report(Status::error(s.code(), "from-height", a.input, s.cause()));
    loaded.value().pixels = Image();  // free the heights before the encoder needs memory

    WriteOptions w;
    w.type = type.value();
    w.compression = a.compression;
    w.metadata = provenance("from-height", describe(o));
    w.protected_paths = {a.input};
    if (Status s = write_image(a.output, normals, w); !s) return report(s);
    inform(a.common.quiet,
           "bumpkit: from-height: wrote " + a.output + " (" + std::to_string(normals.width()) +
               "x" + std::to_string(normals.height()) + ", " + depth_label(w.type) +
               (normals.channels() == 4 ? " RGBA" : " RGB") + ", " + describe(o) + ")");
    return 0;
}

}  // namespace

void add_from_height(Registry& r) {
    auto args = std::make_shared<FromHeightArgs>();
    auto& o = args->options;
    CLI::App* sub =
        r.app.add_subcommand("from-height", "Convert a height map into a tangent-space normal map");
    sub->add_option("input", args->input, "Height map (PNG, TIFF, EXR, TGA, JPEG, DDS, ...)")
        ->required();
    sub->add_option("-o,--output", args->output,
                    "Normal map to write (.png, .tif, .exr, .tga, ...)")
        ->required();
    add_enum(sub, "--kernel", o.kernel, "Gradient kernel, all in the same slope units");
    auto* strength = sub->add_option("--strength", args->strength,
                                     "Height range (0..1) divided by the width the texture covers; "
                                     "resolution independent (default " +
                                         std::to_string(kDefaultStrength) + ")")
                         ->check(CLI::Range(0.0, kMaxStrength));
    sub->add_option("--texel-strength", args->texel_strength,
                    "Gain per texel, as other tools define strength (overrides --strength)")
        ->check(CLI::Range(0.0, kMaxStrength))
        ->excludes(strength);
    add_enum(sub, "--edge", o.edge, "Samples outside the image");
    add_enum(sub, "--y", o.y, "Green channel: up = OpenGL, down = DirectX");
    add_enum(sub, "--channel", o.channel, "Channel that holds the height");
    sub->add_flag("--invert", o.invert, "Treat values as depths (1 - h)");
    sub->add_flag("--keep-alpha", o.keep_alpha, "Copy the input alpha to the output alpha");
    sub->add_option_function<std::string>(
           "--depth", [args](const std::string& s) { args->depth = parse_enum<PixelType>(s); },
           "Output samples: " + enum_choices<PixelType>() +
               " (default: the input's depth where the format stores it)")
        ->type_name("DEPTH")
        ->check(CLI::IsMember({"8", "16", "half", "float"}));
    sub->add_option("--nan-as", args->nan_as,
                    "Replace NaN/Inf heights by this value (default: error)");
    sub->add_option("--compression", args->compression, "PNG zlib level / TIFF zip level (0-9)")
        ->check(CLI::Range(0, 9));
    add_common_options(sub, args->common);
    sub->callback([args, &r] { r.action = [args] { return run_from_height(*args); }; });
}

}  // namespace bumpkit::cli
