// bumpkit shade IN -o OUT: a lit preview of a normal map or polar map.
#include "scene_options.hpp"

namespace bumpkit::cli {
namespace {

struct ShadeArgs {
    std::string input, output;
    SceneArgs scene;
    ShadeOptions options;
    NormalDecodeOptions decode;
    std::string albedo, albedo_colorspace = "sRGB texture", gloss;
    std::string ocio_config, output_colorspace;
    std::optional<PixelType> depth;
    bool explain = false;
    CommonOptions common;
};

// A colour texture (albedo) converted to the config's scene-linear space.
Result<Image> read_albedo(const ShadeArgs& a, const ColorConfig& color) {
    auto img = read_image(a.albedo, a.common.read);
    if (!img) return img.status();
    Image& px = img.value().pixels;
    if (px.channels() < 3)
        return Status::error(ErrorCode::input, "--albedo", a.albedo,
                             "needs RGB (" + std::to_string(px.channels()) + " channels)");
    if (Status s = color.convert(px.view(), a.albedo_colorspace, color.scene_linear()); !s)
        return Status::error(s.code(), "--albedo-colorspace", a.albedo, s.cause());
    return std::move(px);
}

int run_shade(ShadeArgs& a) {
    if (Status s = build_scene(a.scene); !s) return report(s);
    auto color = ColorConfig::resolve(a.ocio_config);
    if (!color) return report(color.status());
    auto type = resolve_output_type(a.depth, PixelType::u8, a.output);
    if (!type) return report(type.status());
    const std::string out_space =
        !a.output_colorspace.empty()
            ? a.output_colorspace
            : (is_float(type.value()) ? color.value().scene_linear() : std::string("sRGB texture"));
    for (const std::string* cs :
         {&out_space, static_cast<const std::string*>(&a.albedo_colorspace)})
        if (!color.value().has_colorspace(*cs))
            return report(Status::error(ErrorCode::usage, "colorspace", color.value().source(),
                                        "no colour space named '" + *cs + "' in this config"));

    // The map: a polar map (recognised by its metadata) or a normal map.
    auto loaded = read_image(a.input, a.common.read);
    if (!loaded) return report(loaded.status());
    ShadeInputs in;
    Image normals;
    std::optional<PolarMap> polar;
    if (!loaded.value().info.attribute("bumpkit:polar:version").empty()) {
        auto p =
            polar_from_stored(loaded.value().pixels, loaded.value().info.type,
                              loaded.value().info.attributes, loaded.value().info.channel_names);
        if (!p)
            return report(Status::error(p.status().code(), "shade", a.input, p.status().cause()));
        polar = std::move(p).value();
        in.polar = &*polar;
    } else {
        if (Status s = decode_normals(loaded.value().pixels.view(), loaded.value().info.type,
                                      a.decode, normals);
            !s)
            return report(Status::error(s.code(), "shade", a.input, s.cause()));
        in.normals = &normals;
    }
    loaded.value().pixels = Image();
    Image albedo, gloss;
    if (!a.albedo.empty()) {
        auto alb = read_albedo(a, color.value());
        if (!alb) return report(alb.status());
        albedo = std::move(alb).value();
        in.albedo = &albedo;
    }
    if (!a.gloss.empty()) {
        auto g = read_image(a.gloss, a.common.read);
        if (!g) return report(g.status());
        gloss = std::move(g.value().pixels);  // data: never colour-converted
        in.gloss = &gloss;
    }

    ShadeOptions o = a.options;
    o.exec = a.common.exec;
    Image rendered;
    ShadePlan plan;
    if (Status s = shade(in, a.scene.scene, o, rendered, &plan); !s)
        return report(
            Status::error(s.code(), s.what(), s.file().empty() ? a.input : s.file(), s.cause()));
    if (a.explain) std::cerr << plan.explain();

    PixelBuffer out;
    if (Status s = color.value().convert_to_buffer(
            rendered.view(), color.value().scene_linear(), out_space,
            is_float(type.value()) ? PixelType::f32 : type.value(), out);
        !s)
        return report(s);
    if (type.value() == PixelType::f16)
        out.reset(PixelType::f16, out.width(), out.height(), out.channels());
    WriteOptions w;
    w.type = type.value();
    w.metadata =
        provenance("shade", "method=" + std::string(to_string(plan.method)) +
                                " geometry=" + std::string(to_string(a.scene.scene.geometry)) +
                                " colorspace=" + out_space);
    w.metadata.emplace_back("oiio:ColorSpace", out_space);
    w.protected_paths = {a.input, a.albedo, a.gloss};
    if (Status s = write_image(a.output, out, w); !s) return report(s);
    inform(a.common.quiet, "bumpkit: shade: wrote " + a.output + " (" + std::to_string(plan.width) +
                               "x" + std::to_string(plan.height) + ", " + depth_label(w.type) +
                               " " + out_space + ", method " + std::string(to_string(plan.method)) +
                               ")");
    return 0;
}

}  // namespace

void add_shade(Registry& r) {
    auto a = std::make_shared<ShadeArgs>();
    CLI::App* sub =
        r.app.add_subcommand("shade", "Render a lit preview of a normal map or polar map");
    sub->add_option("input", a->input, "Normal map, or polar map (recognised by its metadata)")
        ->required();
    sub->add_option("-o,--output", a->output,
                    "Preview to write (.png/.tif 8 or 16 bits, .exr linear)")
        ->required();
    add_scene_options(sub, a->scene);
    sub->add_option("--albedo", a->albedo, "Colour texture (converted with OpenColorIO)");
    sub->add_option("--albedo-colorspace", a->albedo_colorspace, "Colour space of --albedo")
        ->capture_default_str();
    sub->add_option("--gloss", a->gloss, "Gloss/specular map: first channel scales ks (data)");
    sub->add_option("--ocio-config", a->ocio_config,
                    "OpenColorIO config (default: $OCIO, else built in)");
    sub->add_option(
        "--output-colorspace", a->output_colorspace,
        "Output colour space (default: sRGB texture for 8/16 bits, scene linear for EXR)");
    sub->add_option_function<std::string>(
           "--depth", [a](const std::string& s) { a->depth = parse_enum<PixelType>(s); },
           "Output samples " + enum_choices<PixelType>() + " (default: 8, or half for .exr)")
        ->type_name("DEPTH")
        ->check(CLI::IsMember({"8", "16", "half", "float"}));
    add_enum(sub, "--method", a->options.method, "Tangent-space transform");
    sub->add_option("--lut-size", a->options.lut_size, "polar-lut: table entries (power of two)")
        ->check(CLI::Range(kMinLutSize, kMaxLutSize))
        ->capture_default_str();
    add_enum(sub, "--lut-interp", a->options.lut_interp, "polar-lut: table lookup");
    sub->add_option("--tolerance", a->options.tolerance_levels,
                    "auto: allowed error vs reference, 8-bit levels")
        ->check(CLI::Range(0.0, 255.0))
        ->capture_default_str();
    sub->add_option("--auto-table", a->options.auto_table,
                    "auto: measurements from `bumpkit bench --save` (default: the built-in table)");
    add_enum(sub, "--y", a->decode.y, "Green convention of a normal-map input");
    sub->add_flag("--reconstruct-z", a->decode.reconstruct_z, "Normal-map input has X and Y only");
    sub->add_flag("--explain", a->explain,
                  "Print the plan (what is computed per image and per pixel) to stderr");
    add_common_options(sub, a->common);
    sub->callback([a, &r] { r.action = [a] { return run_shade(*a); }; });
}

}  // namespace bumpkit::cli
