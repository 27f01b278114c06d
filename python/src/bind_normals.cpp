// bumpkit Python bindings: normal-map transforms. Each mirrors its CLI
// subcommand (cli/cmd_polar.cpp, cmd_convert.cpp, cmd_blend.cpp,
// cmd_mip.cpp): the input array is decoded as that subcommand decodes a
// file (decode_normals with --y, --encoding, --reconstruct-z), then the same
// library call, then the same encoding of the output.
#include "common.hpp"

namespace bumpkit::py_bindings {

namespace {

// The alpha (fourth) channel of stored samples, or an empty image (alpha_of).
Image alpha_of(const Samples& in) {
    if (in.view.channels < 4) return {};
    Image alpha = Image::uninitialized(in.view.width, in.view.height, 1);
    for (int y = 0; y < in.view.height; ++y)
        for (int x = 0; x < in.view.width; ++x)
            alpha.view().row(y)[x] = in.view.row(y)[in.view.channels * x + 3];
    return alpha;
}

py::dict error_dict(const AngularError& e) {
    py::dict d;
    d["max_deg"] = e.max_deg;
    d["mean_deg"] = e.mean_deg;
    d["rms_deg"] = e.rms_deg;
    d["p99_deg"] = e.p99_deg;
    d["texels"] = e.texels;
    d["skipped"] = e.skipped;
    return d;
}

py::dict polar_dict(PolarMap&& polar, const PolarReport* r) {
    py::dict d;
    d["metadata"] = [&] {
        py::dict md;
        for (const auto& [k, v] : polar.layout.metadata())
            md[py::str(k)] = v;
        return md;
    }();
    d["channel_names"] = polar_channel_names();
    d["bits"] = name_of(polar.layout.bits);
    d["b_range"] = name_of(polar.layout.b_range);
    d["source_y"] = name_of(polar.layout.source_y);
    PixelBuffer stored;
    {
        py::gil_scoped_release release;
        stored = polar_storage(polar);
    }
    d["samples"] = stored_array(std::move(stored));
    if (r) {
        py::dict rep;
        rep["texels"] = r->texels;
        rep["max_deg"] = r->max_deg;
        rep["mean_deg"] = r->mean_deg;
        rep["p99_deg"] = r->p99_deg;
        rep["fallback_zero"] = r->zero;
        rep["fallback_nonfinite"] = r->nonfinite;
        rep["below_horizon"] = r->below_horizon;
        rep["moved_to_horizon"] = r->clamped;
        d["report"] = rep;
    }
    return d;
}

py::array decode_binding(py::handle samples, const std::string& y, const std::string& encoding,
                         bool reconstruct_z, const std::string& layout, int threads,
                         const std::string& simd, bool copy) {
    const Samples in = samples_arg(samples, "samples", copy);
    return image_array(
        decode(in, decode_arg(y, encoding, reconstruct_z, layout), exec_arg(threads, simd)));
}

py::array encode_binding(py::handle normals, const std::optional<std::string>& depth,
                         const std::string& y, int threads, const std::string& simd, bool copy) {
    const Samples in = samples_arg(normals, "normals", copy);
    if (in.view.channels != 3) raise_usage("normals", "needs 3 channels (x, y, z)");
    const Image n = to_image(in.view);
    return encoded_normals(n, depth, enum_arg<YConvention>("y", y), exec_arg(threads, simd));
}

py::dict to_polar(py::handle normals, const std::string& bits, const std::string& b_range,
                  const std::string& y, const std::string& encoding, bool reconstruct_z,
                  int threads, const std::string& simd, bool copy) {
    PolarOptions o;
    o.bits = enum_arg<PolarBits>("bits", bits);
    o.b_range = enum_arg<BRange>("b_range", b_range);
    const NormalDecodeOptions dec = decode_arg(y, encoding, reconstruct_z);
    o.source_y = dec.y;
    o.exec = exec_arg(threads, simd);
    const Samples in = samples_arg(normals, "normals", copy);
    const Image n = decode(in, dec, o.exec);
    PolarMap polar;
    PolarReport report;
    Status s;
    {
        py::gil_scoped_release release;
        s = normals_to_polar(n.view(), o, polar, &report);
    }
    check(s);
    return polar_dict(std::move(polar), &report);
}

// A PolarMap from stored samples and their metadata (polar_from_stored).
PolarMap polar_arg(py::handle samples, const py::dict& metadata,
                   const std::optional<std::vector<std::string>>& channel_names, bool copy) {
    const Samples in = samples_arg(samples, "samples", copy);
    std::vector<std::pair<std::string, std::string>> attributes;
    for (auto [k, v] : metadata)
        attributes.emplace_back(py::str(k).cast<std::string>(), py::str(v).cast<std::string>());
    auto p = polar_from_stored(to_image(in.view), in.type, attributes,
                               channel_names.value_or(std::vector<std::string>{}));
    if (!p) raise_status(p.status());
    return std::move(p).value();
}

py::array from_polar(py::handle samples, const py::dict& metadata,
                     const std::optional<std::vector<std::string>>& channel_names,
                     const std::optional<std::string>& depth,
                     const std::optional<std::string>& output_y, int threads,
                     const std::string& simd, bool copy) {
    const Execution exec = exec_arg(threads, simd);
    const auto out_y = optional_enum_arg<YConvention>("output_y", output_y);
    const PolarMap polar = polar_arg(samples, metadata, channel_names, copy);
    Image normals;
    Status s;
    {
        py::gil_scoped_release release;
        s = polar_to_normals(polar, exec, normals);
    }
    check(s);
    return encoded_normals(normals, depth, out_y.value_or(polar.layout.source_y), exec);
}

py::tuple convert(py::handle normals, const std::string& to, const std::string& from,
                  const std::string& y, const std::string& input_z_range,
                  const std::string& input_swizzle, const std::string& z_range,
                  const std::optional<std::string>& output_y, bool flip_y,
                  const std::string& swizzle, bool keep_length, bool drop_alpha,
                  const std::optional<std::string>& depth, int threads, const std::string& simd,
                  bool copy) {
    if (flip_y && output_y) raise_usage("flip_y", "excludes output_y");
    NormalLayout in_layout;
    in_layout.encoding = enum_arg<NormalEncoding>("from_", from);
    in_layout.y = enum_arg<YConvention>("y", y);
    in_layout.z_range = enum_arg<ZRange>("input_z_range", input_z_range);
    auto in_swizzle = parse_swizzle(input_swizzle);
    if (!in_swizzle) raise_usage("input_swizzle", "'" + input_swizzle + "' is not a swizzle");
    in_layout.swizzle = *in_swizzle;
    ConvertOptions o;
    o.to.encoding = enum_arg<NormalEncoding>("to", to);
    o.to.z_range = enum_arg<ZRange>("z_range", z_range);
    const auto out_y = optional_enum_arg<YConvention>("output_y", output_y);
    o.to.y = flip_y ? (in_layout.y == YConvention::up ? YConvention::down : YConvention::up)
                    : out_y.value_or(in_layout.y);
    auto out_swizzle = parse_swizzle(swizzle);
    if (!out_swizzle) raise_usage("swizzle", "'" + swizzle + "' is not a swizzle");
    o.to.swizzle = *out_swizzle;
    o.normalize = !keep_length;
    o.keep_alpha = !drop_alpha;
    o.exec = exec_arg(threads, simd);
    const Samples in = samples_arg(normals, "normals", copy);
    // As the CLI: the input's type unless depth says otherwise (f16 kept as float).
    o.type = depth ? enum_arg<PixelType>("depth", *depth) : in.type;
    Result<PixelBuffer> r = Status{};
    ConvertReport report;
    Status s;
    {
        py::gil_scoped_release release;
        Image n;
        s = decode_layout(in.view, in.type, in_layout, n, o.exec);
        if (s) {
            const Image alpha = in_layout.swizzle.identity() ? alpha_of(in) : Image{};
            r = convert_normals(n.view(), alpha.view(), o, &report);
        }
    }
    check(s);
    if (!r) raise_status(r.status());
    py::dict rep;
    rep["texels"] = report.texels;
    rep["renormalized"] = report.renormalized;
    rep["zero"] = report.zero;
    rep["nonfinite"] = report.nonfinite;
    rep["below_horizon"] = report.below_horizon;
    rep["error"] = error_dict(report.error);
    return py::make_tuple(stored_array(std::move(r).value()), rep);
}

py::tuple blend(py::handle base, py::handle detail, const std::string& mode, double detail_strength,
                std::optional<py::object> detail_tile, const std::string& y,
                const std::optional<std::string>& detail_y,
                const std::optional<std::string>& output_y, const std::string& encoding,
                bool reconstruct_z, const std::optional<std::string>& depth, int threads,
                const std::string& simd, bool copy) {
    BlendOptions o;
    o.mode = enum_arg<BlendMode>("mode", mode);
    o.detail_strength = detail_strength;
    if (detail_tile)
        std::tie(o.detail_tile_u, o.detail_tile_v) = pair_arg(*detail_tile, "detail_tile");
    o.exec = exec_arg(threads, simd);
    const NormalDecodeOptions base_dec = decode_arg(y, encoding, reconstruct_z);
    NormalDecodeOptions detail_dec = base_dec;
    detail_dec.y = optional_enum_arg<YConvention>("detail_y", detail_y).value_or(base_dec.y);
    const auto out_y = optional_enum_arg<YConvention>("output_y", output_y);
    const Samples b = samples_arg(base, "base", copy), d = samples_arg(detail, "detail", copy);
    ConvertOptions c;
    c.to.y = out_y.value_or(base_dec.y);
    c.exec = o.exec;
    c.type = depth ? enum_arg<PixelType>("depth", *depth) : b.type;
    const Image bn = decode(b, base_dec, o.exec), dn = decode(d, detail_dec, o.exec);
    Result<PixelBuffer> r = Status{};
    ConvertReport report;
    Status s;
    {
        py::gil_scoped_release release;
        Image blended;
        s = blend_normals(bn.view(), dn.view(), o, blended);
        if (s) r = convert_normals(blended.view(), alpha_of(b).view(), c, &report);
    }
    check(s);
    if (!r) raise_status(r.status());
    py::dict rep;
    rep["texels"] = report.texels;
    rep["error"] = error_dict(report.error);
    return py::make_tuple(stored_array(std::move(r).value()), rep);
}

py::dict mip(py::handle normals, const std::string& filter, const std::string& edge, int levels,
             double kaiser_width, double kaiser_alpha, const std::string& y,
             const std::string& encoding, bool reconstruct_z, std::optional<double> shininess,
             bool length_in_alpha, const std::optional<std::string>& depth, int threads,
             const std::string& simd, bool copy) {
    MipOptions o;
    o.filter = enum_arg<MipFilter>("filter", filter);
    o.edge = edge_arg(edge);
    o.levels = levels;
    o.kaiser_width = kaiser_width;
    o.kaiser_alpha = kaiser_alpha;
    o.exec = exec_arg(threads, simd);
    const NormalDecodeOptions dec = decode_arg(y, encoding, reconstruct_z);
    const PixelType type = depth ? enum_arg<PixelType>("depth", *depth) : PixelType::f32;
    const Samples in = samples_arg(normals, "normals", copy);
    const Image n = decode(in, dec, o.exec);
    MipChain chain;
    Status s;
    {
        py::gil_scoped_release release;
        s = validate_mip_options(o, n.width(), n.height());
        if (s) s = mip_chain(n.view(), o, chain);
    }
    check(s);
    py::list out_levels, lengths, gloss, mean, minimum;
    for (MipLevel& level : chain.levels) {
        PixelBuffer rgb;
        {
            py::gil_scoped_release release;
            rgb = encode_normals(level.normals.view(), type, dec.y, o.exec);
        }
        py::array a = stored_array(std::move(rgb));
        if (length_in_alpha) {  // as --length-in-alpha: the length as a fourth channel
            PixelBuffer len = quantize(level.length.view(), type, o.exec);
            a = py::module_::import("numpy").attr("concatenate")(
                py::make_tuple(a, stored_array(std::move(len))), 2);
        }
        out_levels.append(a);
        if (shininess)  // the CLI's --gloss maps
            gloss.append(stored_array(
                quantize(toksvig_map(level.length.view(), *shininess).view(), type, o.exec)));
        lengths.append(image_array(std::move(level.length)));  // no copy
        mean.append(level.mean_length);
        minimum.append(level.min_length);
    }
    py::dict d;
    d["levels"] = out_levels;
    d["lengths"] = lengths;
    if (shininess) d["gloss"] = gloss;
    d["mean_length"] = mean;
    d["min_length"] = minimum;
    d["replaced"] = chain.replaced;
    return d;
}

}  // namespace

void bind_normals(py::module_& m) {
    using namespace py::literals;
    m.def("decode_normals", &decode_binding, "samples"_a, py::kw_only(), "y"_a = "up",
          "encoding"_a = "auto", "reconstruct_z"_a = false, "layout"_a = "auto", "threads"_a = 0,
          "simd"_a = "auto", "copy"_a = true,
          R"(Stored normal-map samples -> signed normals (H, W, 3), Y-up frame, not
normalized: what every subcommand reads a normal-map file as. uint8/uint16
arrays decode as code / max * 2 - 1; float arrays per encoding
(auto|signed|unsigned). layout: auto|xyz|xy|dxt5nm.)");
    m.def("encode_normals", &encode_binding, "normals"_a, py::kw_only(), "depth"_a = py::none(),
          "y"_a = "up", "threads"_a = 0, "simd"_a = "auto", "copy"_a = true,
          R"(Signed normals (H, W, 3, Y-up frame) -> stored samples in convention y:
uint8/uint16 codes (depth "8"/"16") or float32 signed (None, "half", "float").)");
    m.def("normals_to_polar", &to_polar, "normals"_a, py::kw_only(), "bits"_a = "16",
          "b_range"_a = "auto", "y"_a = "up", "encoding"_a = "auto", "reconstruct_z"_a = false,
          "threads"_a = 0, "simd"_a = "auto", "copy"_a = true,
          R"(Normal map -> polar map (bumpkit polar).

bits: 8|10|12|16|float.  b_range: 180|360|auto.  The input is decoded as the
CLI decodes a file (y, encoding, reconstruct_z).
Returns a dict: samples (H, W, 2: uint8/uint16 codes, or float32 radians),
metadata (the bumpkit:polar:* attributes: pass them to write_image, or back to
polar_to_normals), channel_names, bits, b_range, source_y, report (storage
error: texels, max_deg, mean_deg, p99_deg, fallback_zero, fallback_nonfinite,
below_horizon, moved_to_horizon).)");
    m.def("polar_to_normals", &from_polar, "samples"_a, "metadata"_a, py::kw_only(),
          "channel_names"_a = py::none(), "depth"_a = py::none(), "output_y"_a = py::none(),
          "threads"_a = 0, "simd"_a = "auto", "copy"_a = true,
          R"(Polar map -> normal map (bumpkit polar --inverse).

samples, metadata: as normals_to_polar returns them, or read_image's pixels
and info["attributes"] of a polar map file (samples are copied once into the
library's polar map). depth: None/"float" -> float32 signed normals, "8"/"16"
-> codes. output_y: default the convention the polar map came from.)");
    m.def("convert", &convert, "normals"_a, py::kw_only(), "to"_a = "rgb", "from_"_a = "rgb",
          "y"_a = "up", "input_z_range"_a = "full", "input_swizzle"_a = "", "z_range"_a = "full",
          "output_y"_a = py::none(), "flip_y"_a = false, "swizzle"_a = "", "keep_length"_a = false,
          "drop_alpha"_a = false, "depth"_a = py::none(), "threads"_a = 0, "simd"_a = "auto",
          "copy"_a = true,
          R"(Re-encodes a normal map (bumpkit convert; polar output is normals_to_polar).

to / from_ (--from; `from` is a Python keyword): rgb|rg|octahedral.
z_range / input_z_range: full|positive.  swizzle / input_swizzle: e.g. "agb1".
depth: the input array's type by default ("8" for uint8, ...).
Returns (stored samples, report dict).)");
    m.def("blend", &blend, "base"_a, "detail"_a, py::kw_only(), "mode"_a = "rnm",
          "detail_strength"_a = 1.0, "detail_tile"_a = py::none(), "y"_a = "up",
          "detail_y"_a = py::none(), "output_y"_a = py::none(), "encoding"_a = "auto",
          "reconstruct_z"_a = false, "depth"_a = py::none(), "threads"_a = 0, "simd"_a = "auto",
          "copy"_a = true,
          R"(Blends a detail normal map onto a base (bumpkit blend).

mode: rnm|udn|whiteout|linear.  detail_tile: (U, V) or "U,V" (default auto).
depth: the base array's type by default. Returns (stored samples, report).)");
    m.def("mip", &mip, "normals"_a, py::kw_only(), "filter"_a = "box", "edge"_a = "wrap",
          "levels"_a = 0, "kaiser_width"_a = kKaiserWidth, "kaiser_alpha"_a = kKaiserAlpha,
          "y"_a = "up", "encoding"_a = "auto", "reconstruct_z"_a = false,
          "shininess"_a = py::none(), "length_in_alpha"_a = false, "depth"_a = py::none(),
          "threads"_a = 0, "simd"_a = "auto", "copy"_a = true,
          R"(Normal-aware MIP chain (bumpkit mip).

filter: box|kaiser.  edge: wrap|clamp|mirror, or x,y (wrap,clamp).  levels: 0 = down to 1x1.
Returns a dict: levels (stored normals per level, convention y; with
length_in_alpha a fourth channel holds the length), lengths (float32 |Na|),
gloss (Toksvig maps, when shininess is given: the CLI's --gloss), mean_length,
min_length, replaced.)");
}

}  // namespace bumpkit::py_bindings
