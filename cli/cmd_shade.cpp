// bumpkit shade IN -o OUT: a lit preview of a normal map or polar map.
#include "common.hpp"

namespace bumpkit::cli {
namespace {

struct ShadeArgs {
    std::string input, output;
    ShadeScene scene;
    ShadeOptions options;
    NormalDecodeOptions decode;
    std::vector<std::string> lights, light_colors;
    std::vector<double> intensities;
    std::string ambient, view, tile, size, background;
    std::string albedo, albedo_colorspace = "sRGB texture", gloss;
    std::string ocio_config, output_colorspace;
    std::optional<PixelType> depth;
    bool explain = false;
    CommonOptions common;
};

Status usage(const std::string& option, const std::string& cause) {
    return Status::error(ErrorCode::usage, option, "", cause);
}

// Turns the option strings into the scene (CLI11 already checked the forms).
Status build_scene(ShadeArgs& a) {
    ShadeScene& s = a.scene;
    if (!a.lights.empty()) {
        s.lights.clear();
        for (const std::string& l : a.lights)
            s.lights.push_back(Light{*parse_vec3(l), {1, 1, 1}, 1.0});
    }
    auto per_light = [&](std::size_t count, const char* name) -> Status {
        if (count > 1 && count != s.lights.size())
            return usage(name, "give it once (all lights) or once per --light (" +
                                   std::to_string(s.lights.size()) + " lights, " +
                                   std::to_string(count) + " values)");
        return {};
    };
    if (Status st = per_light(a.light_colors.size(), "--light-color"); !st) return st;
    if (Status st = per_light(a.intensities.size(), "--intensity"); !st) return st;
    for (std::size_t i = 0; i < s.lights.size(); ++i) {
        if (!a.light_colors.empty())
            s.lights[i].color = *parse_rgb(a.light_colors[a.light_colors.size() > 1 ? i : 0]);
        if (!a.intensities.empty())
            s.lights[i].intensity = a.intensities[a.intensities.size() > 1 ? i : 0];
    }
    if (!a.ambient.empty()) s.ambient = *parse_rgb(a.ambient);
    if (!a.view.empty()) s.view = *parse_vec3(a.view);
    if (!a.tile.empty()) std::tie(s.tile_u, s.tile_v) = *parse_pair(a.tile);
    if (!a.size.empty()) std::tie(s.width, s.height) = *parse_size(a.size);
    if (a.background == "transparent")
        s.transparent_background = true;
    else if (!a.background.empty())
        s.background = *parse_rgb(a.background);
    return {};
}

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
    if (Status s = build_scene(a); !s) return report(s);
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
    if (Status s = shade(in, a.scene, o, rendered, &plan); !s)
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
    w.metadata = provenance("shade", "method=" + std::string(to_string(plan.method)) +
                                         " geometry=" + std::string(to_string(a.scene.geometry)) +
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
    const auto vec3 =
        parsed_as([](const std::string& s) { return parse_vec3(s).has_value(); }, "x,y,z");
    const auto rgb = parsed_as([](const std::string& s) { return parse_rgb(s).has_value(); },
                               "r,g,b or one value");
    add_enum(sub, "--geometry", a->scene.geometry, "Surface the map is applied to");
    sub->add_option("--tile", a->tile, "Repeat the map U,V times (default 1,1)")
        ->check(parsed_as([](const std::string& s) { return parse_pair(s).has_value(); }, "U,V"));
    sub->add_option("--size", a->size,
                    "Output size WxH (default: the map's size for plane, 512x512)")
        ->check(parsed_as([](const std::string& s) { return parse_size(s).has_value(); }, "WxH"));
    sub->add_option("--background", a->background,
                    "Linear RGB outside the object, or 'transparent' (RGBA)")
        ->check(parsed_as(
            [](const std::string& s) { return s == "transparent" || parse_rgb(s).has_value(); },
            "r,g,b or transparent"));
    sub->add_option("--light", a->lights,
                    "Direction toward the light (or position for point lights); repeatable")
        ->check(vec3)
        ->type_name("x,y,z");
    add_enum(sub, "--light-type", a->scene.light_type, "Light kind (all lights)");
    sub->add_option("--light-color", a->light_colors,
                    "Linear RGB per light (once for all, or once per light)")
        ->check(rgb);
    sub->add_option("--intensity", a->intensities,
                    "Intensity per light (once for all, or once per light)")
        ->check(CLI::Range(0.0, 1e6));
    sub->add_option("--ambient", a->ambient, "Ambient linear RGB (default 0.03)")->check(rgb);
    sub->add_option("--view", a->view, "Direction toward the viewer (default 0,0,1)")->check(vec3);
    add_enum(sub, "--projection", a->scene.projection,
             "ortho: V constant; perspective: V per pixel");
    sub->add_option("--distance", a->scene.camera_distance, "Perspective camera distance (> 1)")
        ->check(CLI::Range(1.0001, 1e6))
        ->capture_default_str();
    sub->add_option("--kd", a->scene.kd, "Diffuse coefficient")
        ->check(CLI::Range(0.0, 1e3))
        ->capture_default_str();
    sub->add_option("--ks", a->scene.ks, "Specular coefficient (0: no specular term)")
        ->check(CLI::Range(0.0, 1e3))
        ->capture_default_str();
    sub->add_option("--shininess", a->scene.shininess, "Specular exponent n")
        ->check(CLI::Range(1.0, 100000.0))
        ->capture_default_str();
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
    add_enum(sub, "--y", a->decode.y, "Green convention of a normal-map input");
    sub->add_flag("--reconstruct-z", a->decode.reconstruct_z, "Normal-map input has X and Y only");
    sub->add_flag("--explain", a->explain,
                  "Print the plan (what is computed per image and per pixel) to stderr");
    add_common_options(sub, a->common);
    sub->callback([a, &r] { r.action = [a] { return run_shade(*a); }; });
}

}  // namespace bumpkit::cli
