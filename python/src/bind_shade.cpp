// bumpkit Python bindings: shade (cli/cmd_shade.cpp, scene options as
// cli/scene_options.cpp builds them) and the sin/cos tables (cmd_lut.cpp).
#include "common.hpp"

namespace bumpkit::py_bindings {

namespace {

// One value or a list of values, as a vector (None: empty).
std::vector<py::object> values(const py::object& obj, bool one_is_sequence) {
    std::vector<py::object> v;
    if (obj.is_none()) return v;
    // A single light is (x, y, z) or "x,y,z": a sequence of three numbers.
    const bool single =
        py::isinstance<py::str>(obj) || !py::isinstance<py::sequence>(obj) ||
        (one_is_sequence && py::len(obj) > 0 && !py::isinstance<py::str>(obj[py::int_(0)]) &&
         !py::isinstance<py::sequence>(obj[py::int_(0)]));
    if (single) {
        v.push_back(obj);
        return v;
    }
    for (py::handle x : obj)
        v.push_back(py::reinterpret_borrow<py::object>(x));
    return v;
}

ShadeScene scene_arg(const std::string& geometry, const py::object& tile, const py::object& size,
                     const py::object& background, const py::object& light,
                     const std::string& light_type, const py::object& light_color,
                     const py::object& intensity, const py::object& ambient, const py::object& view,
                     const std::string& projection, double distance, double kd, double ks,
                     double shininess) {
    ShadeScene s;
    s.geometry = enum_arg<Geometry>("geometry", geometry);
    s.light_type = enum_arg<LightType>("light_type", light_type);
    s.projection = enum_arg<Projection>("projection", projection);
    // The CLI's ranges (cli/scene_options.cpp).
    if (!(distance >= 1.0001 && distance <= 1e6)) raise_usage("distance", "needs 1.0001 .. 1e6");
    if (!(kd >= 0 && kd <= 1e3)) raise_usage("kd", "needs 0 .. 1000");
    if (!(ks >= 0 && ks <= 1e3)) raise_usage("ks", "needs 0 .. 1000");
    if (!(shininess >= 1 && shininess <= 100000)) raise_usage("shininess", "needs 1 .. 100000");
    s.camera_distance = distance;
    s.kd = kd;
    s.ks = ks;
    s.shininess = shininess;
    const auto lights = values(light, true);
    if (!lights.empty()) {
        s.lights.clear();
        for (const py::object& l : lights)
            s.lights.push_back(Light{vec3_arg(l, "light"), {1, 1, 1}, 1.0});
    }
    const auto colors = values(light_color, true);
    const auto intensities = values(intensity, false);
    auto per_light = [&](std::size_t count, const char* name) {
        if (count > 1 && count != s.lights.size())
            raise_usage(name, "give it once (all lights) or once per light (" +
                                  std::to_string(s.lights.size()) + " lights, " +
                                  std::to_string(count) + " values)");
    };
    per_light(colors.size(), "light_color");
    per_light(intensities.size(), "intensity");
    for (std::size_t i = 0; i < s.lights.size(); ++i) {
        if (!colors.empty())
            s.lights[i].color = rgb_arg(colors[colors.size() > 1 ? i : 0], "light_color");
        if (!intensities.empty()) {
            const double v = intensities[intensities.size() > 1 ? i : 0].cast<double>();
            if (!(v >= 0 && v <= 1e6)) raise_usage("intensity", "needs 0 .. 1e6");
            s.lights[i].intensity = v;
        }
    }
    if (!ambient.is_none()) s.ambient = rgb_arg(ambient, "ambient");
    if (!view.is_none()) s.view = vec3_arg(view, "view");
    if (!tile.is_none()) std::tie(s.tile_u, s.tile_v) = pair_arg(tile, "tile");
    if (!size.is_none()) std::tie(s.width, s.height) = size_arg(size, "size");
    if (py::isinstance<py::str>(background) && background.cast<std::string>() == "transparent")
        s.transparent_background = true;
    else if (!background.is_none())
        s.background = rgb_arg(background, "background");
    return s;
}

py::object plan_dict(const ShadePlan& p) {
    py::dict d;
    d["method"] = name_of(p.method);
    d["why"] = p.why;
    d["width"] = p.width;
    d["height"] = p.height;
    d["lights"] = p.lights;
    d["explain"] = p.explain();
    return d;
}

py::object shade(
    py::handle normals, const std::optional<py::dict>& polar_metadata, const std::string& geometry,
    const py::object& tile, const py::object& size, const py::object& background,
    const py::object& light, const std::string& light_type, const py::object& light_color,
    const py::object& intensity, const py::object& ambient, const py::object& view,
    const std::string& projection, double distance, double kd, double ks, double shininess,
    const std::string& method, int lut_size, const std::string& lut_interp,
    const std::string& table_bits, int table_size, double tolerance, const std::string& auto_table,
    const std::string& y, const std::string& encoding, bool reconstruct_z, py::handle albedo,
    const std::string& albedo_colorspace, py::handle gloss, const std::optional<std::string>& depth,
    const std::optional<std::string>& output_colorspace, const std::string& ocio_config,
    bool explain, int threads, const std::string& simd, bool copy) {
    const ShadeScene scene =
        scene_arg(geometry, tile, size, background, light, light_type, light_color, intensity,
                  ambient, view, projection, distance, kd, ks, shininess);
    ShadeOptions o;
    o.method = enum_arg<ShadeMethod>("method", method);
    if (lut_size < kMinLutSize || lut_size > kMaxLutSize)
        raise_usage("lut_size", "needs " + std::to_string(kMinLutSize) + " .. " +
                                    std::to_string(kMaxLutSize) + " (a power of two)");
    o.lut_size = lut_size;
    o.lut_interp = enum_arg<LutInterp>("lut_interp", lut_interp);
    if (table_bits != "8" && table_bits != "10") raise_usage("table_bits", "needs 8 or 10");
    o.table_bits = enum_arg<PolarBits>("table_bits", table_bits);
    if (table_size < 0 || table_size > 4096) raise_usage("table_size", "needs 0 .. 4096");
    o.table_axis = table_size;
    if (!(tolerance >= 0 && tolerance <= 255)) raise_usage("tolerance", "needs 0 .. 255");
    o.tolerance_levels = tolerance;
    if (!auto_table.empty()) {  // a file, read here as the CLI reads --auto-table
        Result<std::string> text = [&] {
            py::gil_scoped_release release;
            return read_text_file(auto_table);
        }();
        check(text.status());
        o.auto_table_csv = std::move(text).value();
        o.auto_table_name = auto_table;
    }
    o.exec = exec_arg(threads, simd);
    // The map: a polar map (its metadata given) or a normal map decoded as the CLI does.
    Image map;
    PolarMap polar;
    ShadeInputs in;
    if (polar_metadata) {
        const Samples s = samples_arg(normals, "normals", copy);
        std::vector<std::pair<std::string, std::string>> attributes;
        for (auto [k, v] : *polar_metadata)
            attributes.emplace_back(py::str(k).cast<std::string>(), py::str(v).cast<std::string>());
        auto p = polar_from_stored(to_image(s.view), s.type, attributes, polar_channel_names());
        if (!p) raise_status(p.status());
        polar = std::move(p).value();
        in.polar = &polar;
    } else {
        const Samples s = samples_arg(normals, "normals", copy);
        map = decode(s, decode_arg(y, encoding, reconstruct_z), o.exec);
        in.normals = &map;
    }
    const std::optional<PixelType> type = optional_enum_arg<PixelType>("depth", depth);
    // The colour config, as the CLI's --ocio-config ($OCIO, else built in),
    // for the albedo and for display outputs only.
    std::optional<ColorConfig> color;
    if (!albedo.is_none() || type) {
        auto c = ColorConfig::resolve(ocio_config);
        if (!c) raise_status(c.status());
        color = std::move(c).value();
    }
    Image albedo_img, gloss_img;
    if (!albedo.is_none()) {
        const Samples a = samples_arg(albedo, "albedo", copy);
        if (a.view.channels < 3) raise_usage("albedo", "needs RGB (3+ channels)");
        if (!color->has_colorspace(albedo_colorspace))
            raise_status(
                Status::error(ErrorCode::usage, "albedo_colorspace", color->source(),
                              "no colour space named '" + albedo_colorspace + "' in this config"));
        albedo_img = to_image(a.view);
        Status cs;
        {
            py::gil_scoped_release release;
            cs = color->convert(albedo_img.view(), albedo_colorspace, color->scene_linear());
        }
        check(cs);
        in.albedo = &albedo_img;
    }
    std::string out_space;
    if (type) {
        out_space = output_colorspace ? *output_colorspace
                    : is_float(*type) ? color->scene_linear()
                                      : std::string("sRGB texture");
        if (!color->has_colorspace(out_space))
            raise_status(Status::error(ErrorCode::usage, "output_colorspace", color->source(),
                                       "no colour space named '" + out_space + "' in this config"));
    } else if (output_colorspace) {
        raise_usage("output_colorspace", "needs depth (the linear float result has none)");
    }
    if (!gloss.is_none()) {
        gloss_img = to_image(samples_arg(gloss, "gloss", copy).view);
        in.gloss = &gloss_img;
    }
    Image out;
    ShadePlan plan;
    Status s;
    {
        py::gil_scoped_release release;
        s = bumpkit::shade(in, scene, o, out, &plan);
    }
    check(s);
    py::array image;
    if (type) {  // display samples, as the CLI writes them (ShadeStage::write)
        PixelBuffer display;
        {
            py::gil_scoped_release release;
            s = color->convert_to_buffer(out.view(), color->scene_linear(), out_space,
                                         is_float(*type) ? PixelType::f32 : *type, display);
        }
        check(s);
        image = stored_array(std::move(display));
    } else {
        image = image_array(std::move(out));
    }
    if (explain) return py::make_tuple(image, plan_dict(plan));
    return image;
}

py::tuple sincos(int size) {
    auto t = SinCosTable::make(size);
    if (!t) raise_status(t.status());
    const SinCosTable& table = t.value();
    const auto n = static_cast<py::ssize_t>(table.size()) + 1;
    py::array_t<float> s(n), c(n);
    std::copy(table.sin_data(), table.sin_data() + n, s.mutable_data());
    std::copy(table.cos_data(), table.cos_data() + n, c.mutable_data());
    return py::make_tuple(s, c);
}

py::object lut_text(int size, const std::string& interp, const std::string& format) {
    auto t = SinCosTable::make(size);
    if (!t) raise_status(t.status());
    const LutFormat f = enum_arg<LutFormat>("format", format);
    if (f == LutFormat::exr)
        raise_usage("format", "exr is an image: write sincos_table's arrays with write_image");
    const std::string text = serialize_lut(t.value(), enum_arg<LutInterp>("interp", interp), f);
    if (f == LutFormat::bin) return py::bytes(text);
    return py::str(text);
}

}  // namespace

void bind_shade(py::module_& m) {
    using namespace py::literals;
    m.def("shade", &shade, "normals"_a, py::kw_only(), "polar_metadata"_a = py::none(),
          "geometry"_a = "plane", "tile"_a = py::none(), "size"_a = py::none(),
          "background"_a = py::none(), "light"_a = py::none(), "light_type"_a = "directional",
          "light_color"_a = py::none(), "intensity"_a = py::none(), "ambient"_a = py::none(),
          "view"_a = py::none(), "projection"_a = "ortho", "distance"_a = 3.0, "kd"_a = 0.7,
          "ks"_a = 0.25, "shininess"_a = 64.0, "method"_a = "auto", "lut_size"_a = 4096,
          "lut_interp"_a = "linear", "table_bits"_a = "10", "table_size"_a = 0, "tolerance"_a = 0.5,
          "auto_table"_a = "", "y"_a = "up", "encoding"_a = "auto", "reconstruct_z"_a = false,
          "albedo"_a = py::none(), "albedo_colorspace"_a = "sRGB texture", "gloss"_a = py::none(),
          "depth"_a = py::none(), "output_colorspace"_a = py::none(), "ocio_config"_a = "",
          "explain"_a = false, "threads"_a = 0, "simd"_a = "auto", "copy"_a = true,
          R"(A lit preview of a normal map or polar map (bumpkit shade).

normals: a stored normal map (decoded with y, encoding, reconstruct_z as the
  CLI does), or a polar map's samples when polar_metadata is given (its
  metadata dict; copied once into the library's polar map).
Scene keywords as the CLI's options: geometry plane|sphere|cylinder, tile
  (U, V), size N / (W, H) / "WxH", background r,g,b or "transparent", light
  (x, y, z) or a list of them, light_type directional|point, light_color and
  intensity (once, or once per light), ambient, view, projection
  ortho|perspective, distance, kd, ks, shininess.
method: reference|tbn|polar|polar-lut|polar-table|auto; lut_size,
  lut_interp nearest|linear, table_bits 8|10, table_size, tolerance,
  auto_table as the CLI.
albedo: a colour texture (3+ channels; uint8/uint16 codes or float),
  converted from albedo_colorspace (default "sRGB texture", as the CLI's
  --albedo-colorspace; name the config's linear space for linear data) to
  scene linear with OpenColorIO (ocio_config: a config file, default $OCIO,
  else the built-in one). gloss: first channel scales ks (data).
depth None: linear RGB (RGBA with a transparent background) float32
  (H, W, C), no colour conversion. depth "8"/"16": the display samples the
  CLI writes to a PNG (uint8/uint16, output_colorspace default "sRGB
  texture"); "half"/"float": float32 in output_colorspace (default scene
  linear). With explain=True: (image, plan dict).)");
    m.def("sincos_table", &sincos, "size"_a = 4096,
          R"(The sin/cos table of `size` entries (a power of two, 4 .. 2^20) the polar
shading reads: (sin, cos) float32 arrays of size + 1 (entry size repeats 0).)");
    m.def("lut", &lut_text, py::kw_only(), "size"_a = 4096, "interp"_a = "linear",
          "format"_a = "json",
          R"(The table as bumpkit lut writes it: format bin (bytes), c or json (str).)");
}

}  // namespace bumpkit::py_bindings
