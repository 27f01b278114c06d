// bumpkit shade IN -o OUT: a lit preview of a normal map or polar map.
#include "scene_options.hpp"
#include "stage.hpp"

namespace bumpkit::cli {
namespace {

// A colour texture (albedo) converted to the config's scene-linear space.
Result<Image> read_albedo(const std::string& path, const std::string& colorspace,
                          const ReadOptions& read, const ColorConfig& color) {
    auto img = read_image(path, read);
    if (!img) return img.status();
    Image& px = img.value().pixels;
    if (px.channels() < 3)
        return Status::error(ErrorCode::input, "--albedo", path,
                             "needs RGB (" + std::to_string(px.channels()) + " channels)");
    if (Status s = color.convert(px.view(), colorspace, color.scene_linear()); !s)
        return Status::error(s.code(), "--albedo-colorspace", path, s.cause());
    return std::move(px);
}

class ShadeStage final : public Stage {
public:
    SceneArgs scene;
    ShadeOptions options;
    NormalDecodeOptions decode;
    std::string albedo, albedo_colorspace = "sRGB texture", gloss;
    std::string ocio_config, output_colorspace;
    std::string auto_table;  ///< --auto-table: read here, handed to the library as text
    std::optional<PixelType> depth;
    bool explain = false;
    int compression = -1;  ///< PNG/TIFF level (-1: the writer's default)
    ShadePlan plan_;
    std::optional<ColorConfig> color_;
    /// polar-table straight to display samples (no float image): the output.
    std::optional<PixelBuffer> display_;

    const char* name() const override { return "shade"; }

    std::string settings() const override {
        const ShadeScene& s = scene.scene;
        auto v = [](const Vec3& x) { return number(x.x) + "," + number(x.y) + "," + number(x.z); };
        std::string p =
            "method=" + std::string(to_string(plan_.method)) +
            " geometry=" + std::string(to_string(s.geometry)) +
            " light-type=" + std::string(to_string(s.light_type)) + " view=" + v(s.view) +
            " projection=" + std::string(to_string(s.projection)) + " kd=" + number(s.kd) +
            " ks=" + number(s.ks) + " n=" + number(s.shininess) + " ambient=" + v(s.ambient) +
            " tile=" + number(s.tile_u) + "," + number(s.tile_v) +
            " size=" + std::to_string(plan_.width) + "x" + std::to_string(plan_.height) +
            " lut=" + std::to_string(options.lut_size) + "," +
            std::string(to_string(options.lut_interp));
        for (const Light& l : s.lights)
            p += " light=" + v(l.vector) + ":" + v(l.color) + ":" + number(l.intensity);
        if (!albedo.empty()) p += " albedo=" + albedo + ":" + albedo_colorspace;
        if (!gloss.empty()) p += " gloss=" + gloss;
        if (!output_colorspace.empty()) p += " colorspace=" + output_colorspace;
        if (plan_.method == ShadeMethod::polar_table)
            p += " table-bits=" + std::string(to_string(plan_.polar_bits)) +
                 " table-size=" + std::to_string(plan_.table_axis);
        return p;
    }

    Status run(StageData& d) override {
        if (Status s = build_scene(scene); !s) return s;
        if (!auto_table.empty()) {
            auto text = read_text_file(auto_table, common.read);
            if (!text) return text.status().with_what("--auto-table");
            options.auto_table_csv = std::move(text).value();
            options.auto_table_name = auto_table;
        }
        auto color = ColorConfig::resolve(ocio_config);
        if (!color) return color.status();
        color_ = std::move(color).value();
        if (!albedo.empty() && !color_->has_colorspace(albedo_colorspace))
            return Status::error(
                ErrorCode::usage, "--albedo-colorspace", color_->source(),
                "no colour space named '" + albedo_colorspace + "' in this config");
        if (!output.empty())
            if (Status s = output_space().status(); !s) return s;
        ShadeInputs in;
        // A file: a polar map (by its metadata) or a normal map.
        if (Status s = to_polar(d, name()); !s) return s;
        if (d.is<Samples>()) {
            Image normals;
            DecodedAs decoded;
            if (Status s = decode_normals(d.get<Samples>().image.view(), d.info.type, decode,
                                          normals, common.exec, &decoded);
                !s)
                return Status::error(s.code(), name(), d.origin, s.cause());
            note_decoded(name(), d.origin, decoded, d.info.type);
            d.payload = Normals{std::move(normals), decode.y, {}};
        }
        if (d.is<Polar>())
            in.polar = &d.get<Polar>().map;
        else if (d.is<Normals>())
            in.normals = &d.get<Normals>().image;
        else
            return Status::error(ErrorCode::usage, name(), "",
                                 std::string("needs a normal or polar map, not ") + kind_name(d));
        Image albedo_img, gloss_img;
        if (!albedo.empty()) {
            auto a = read_albedo(albedo, albedo_colorspace, common.read, *color_);
            if (!a) return a.status();
            albedo_img = std::move(a).value();
            in.albedo = &albedo_img;
        }
        if (!gloss.empty()) {
            auto g = read_image(gloss, common.read);
            if (!g) return g.status();
            gloss_img = std::move(g.value().pixels);  // data: never colour-converted
            in.gloss = &gloss_img;
        }
        const Image& map = d.is<Polar>() ? d.get<Polar>().map.angles : d.get<Normals>().image;
        if (Status s = check_render_size(map.width(), map.height(), 3, d.origin); !s) return s;
        ShadeOptions o = options;
        o.exec = common.exec;
        auto prepared = prepare_shade(in, scene.scene, o);
        if (!prepared)
            return Status::error(
                prepared.status().code(), prepared.status().what(),
                prepared.status().file().empty() ? d.origin : prepared.status().file(),
                prepared.status().cause());
        plan_ = prepared.value().plan();
        // polar-table with nothing per texel but the normal, to an 8 or
        // 16-bit file at the chain's end: display samples straight from the
        // table (each used entry converted once), no float image.
        Image rendered;
        Status rs;
        display_.reset();
        std::string display_note;
        if (!downstream && !output.empty() && prepared.value().display_from_table()) {
            auto space = output_space();
            if (!space) return space.status();
            const auto [type, out_space] = space.value();
            if (type == PixelType::u8 || type == PixelType::u16) {
                display_.emplace();
                rs = prepared.value().render_display(*color_, out_space, type, *display_);
                display_note = "  output: " + std::string(depth_label(type)) + " " + out_space +
                               " samples straight from the table (each used entry converted "
                               "once; no float image, no per-pixel colour conversion)\n";
            }
        }
        if (!display_) rs = prepared.value().render(rendered);
        if (!rs)
            return Status::error(rs.code(), rs.what(), rs.file().empty() ? d.origin : rs.file(),
                                 rs.cause());
        if (explain) std::cerr << plan_.explain() << display_note;
        d.payload = Shaded{std::move(rendered)};
        return {};
    }

    // Working set measured at 2048x2048 (docs/reliability.md): the input's
    // estimate plus about 50 bytes per output texel (linear RGBA, geometry,
    // resampled albedo/gloss, the encoded output): 64 are counted.
    static constexpr std::uint64_t kBytesPerOutputTexel = 64;

    // The render's size (--size, else the map's for plane, else 512x512) and
    // memory against --max-pixels and --max-memory, before anything of that
    // size is allocated: an oversized --size is a usage error.
    Status check_render_size(int map_w, int map_h, int channels, const std::string& file) const {
        const ShadeScene& s = scene.scene;
        const bool plane = s.geometry == Geometry::plane;
        const int w = s.width > 0 ? s.width : (plane ? map_w : 512);
        const int h = s.height > 0 ? s.height : (plane ? map_h : 512);
        const std::uint64_t bytes =
            stage_memory_estimate(map_w, map_h, channels, 1.0) +
            static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h) * kBytesPerOutputTexel;
        if (Status st = check_made_size("--size", w, h, bytes, common.read); !st)
            return s.width > 0 ? st
                               : Status::error(ErrorCode::input, "read", file,
                                               std::to_string(map_w) + "x" + std::to_string(map_h) +
                                                   " " + st.cause());
        return {};
    }

    // The whole estimate is checked from the header, before the map is read.
    Status load(StageData& d) override {
        if (Status s = build_scene(scene); !s) return s;
        if (input != "-") {
            ReadOptions header = common.read;
            header.max_memory = 0;
            if (auto info = read_image_info(input, header); info)
                if (Status s = check_render_size(info.value().width, info.value().height,
                                                 info.value().channels, input);
                    !s)
                    return s;
        }
        return Stage::load(d);
    }

    // The output's sample type and colour space (checked before rendering).
    Result<std::pair<PixelType, std::string>> output_space() const {
        auto type =
            resolve_output_type(depth, PixelType::u8, output_format_path(output, common.format));
        if (!type) return type.status();
        const std::string space = !output_colorspace.empty() ? output_colorspace
                                  : is_float(type.value())   ? color_->scene_linear()
                                                             : std::string("sRGB texture");
        if (!color_->has_colorspace(space))
            return Status::error(ErrorCode::usage, "--output-colorspace", color_->source(),
                                 "no colour space named '" + space + "' in this config");
        return std::pair{type.value(), space};
    }

    Result<std::string> write(const StageData& d) override {
        auto space = output_space();
        if (!space) return space.status();
        const auto [type, out_space] = space.value();
        PixelBuffer out;
        if (display_)
            out = std::move(*display_);
        else if (Status s = color_->convert_to_buffer(d.get<Shaded>().image.view(),
                                                      color_->scene_linear(), out_space,
                                                      is_float(type) ? PixelType::f32 : type, out);
                 !s)
            return s;
        if (type == PixelType::f16)
            out.reset(PixelType::f16, out.width(), out.height(), out.channels());
        const StoreClamp clamped = clamp_to_storable(out);  // no Inf/NaN into the file
        WriteOptions w = stage_write_options(*this, d, type);
        w.metadata.emplace_back("oiio:ColorSpace", out_space);
        w.format = common.format.empty() ? "png" : common.format;
        w.compression = compression;
        if (Status s = write_image(output, out, w); !s) return s;
        return "bumpkit: shade: wrote " + output + " (" + std::to_string(plan_.width) + "x" +
               std::to_string(plan_.height) + ", " + depth_label(w.type) + " " + out_space +
               ", method " + std::string(to_string(plan_.method)) + clamp_note(clamped, type) + ")";
    }
};

}  // namespace

void add_shade(Registry& r) {
    auto a = std::make_shared<ShadeStage>();
    CLI::App* sub =
        r.app.add_subcommand("shade", "Render a lit preview of a normal map or polar map");
    sub->add_option("input", a->input,
                    "Normal map, or polar map (recognised by its metadata; '-' for stdin)");
    add_stage_io(sub, *a, "Preview to write (.png/.tif 8 or 16 bits, .exr linear)");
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
        ->check(Range(kMinLutSize, kMaxLutSize))
        ->capture_default_str();
    add_enum(sub, "--lut-interp", a->options.lut_interp, "polar-lut: table lookup");
    sub->add_option_function<std::string>(
           "--table-bits",
           [a](const std::string& s) { a->options.table_bits = *parse_enum<PolarBits>(s); },
           "polar-table, normal-map input: polar code bits the map is stored at (8|10, default "
           "10)")
        ->type_name("BITS")
        ->check(CLI::IsMember({"8", "10"}));
    sub->add_option("--table-size", a->options.table_axis,
                    "polar-table on 12/16-bit and float polar maps: interpolation grid nodes per "
                    "angle (16..4096; default 0: from the shininess, 256..2048)")
        ->check(CLI::Range(0, 4096));
    sub->add_option("--tolerance", a->options.tolerance_levels,
                    "auto: allowed error vs reference, 8-bit levels")
        ->check(Range(0.0, 255.0))
        ->capture_default_str();
    sub->add_option("--auto-table", a->auto_table,
                    "auto: measurements from `bumpkit bench --save` (default: the built-in table)");
    add_enum(sub, "--y", a->decode.y, "Green convention of a normal-map input");
    add_enum(sub, "--encoding", a->decode.encoding,
             "Float input: components signed or stored 0..1 (auto: from the values)");
    sub->add_flag("--reconstruct-z", a->decode.reconstruct_z,
                  "Rebuild Z from X and Y even for a 3-channel map");
    sub->add_flag("--explain", a->explain,
                  "Print the plan (what is computed per image and per pixel) to stderr");
    sub->add_option("--compression", a->compression,
                    "PNG zlib level / TIFF zip level (0-9; 1 is the fastest PNG, for previews)")
        ->check(Range(0, 9));
    sub->callback([a, &r] { r.stage = std::make_unique<ShadeStage>(*a); });
}

}  // namespace bumpkit::cli
