// bumpkit Python bindings: from_height, to_height, synth (cli/cmd_from_height.cpp,
// cmd_to_height.cpp and cmd_synth.cpp make the same library calls).
#include <algorithm>
#include <cfloat>
#include <cmath>

#include "common.hpp"

namespace bumpkit::py_bindings {

namespace {

py::array from_height(py::handle height, const std::string& kernel, std::optional<double> strength,
                      std::optional<double> texel_strength, const std::string& edge,
                      const std::string& y, const std::string& channel, bool invert,
                      bool keep_alpha, const std::optional<std::string>& depth,
                      std::optional<double> nan_as, int threads, const std::string& simd,
                      bool copy) {
    if (strength && texel_strength)
        raise_usage("texel_strength", "excludes strength (give one of them)");
    HeightToNormalOptions o;
    o.kernel = enum_arg<GradientKernel>("kernel", kernel);
    if (strength) o.strength = *strength;
    o.texel_strength = texel_strength;
    o.edge = edge_arg(edge);
    o.y = enum_arg<YConvention>("y", y);
    o.channel = enum_arg<HeightChannel>("channel", channel);
    o.invert = invert;
    o.exec = exec_arg(threads, simd);
    if (nan_as) {
        if (!std::isfinite(*nan_as)) raise_usage("nan_as", "needs a finite number");
        o.nan_as = static_cast<float>(std::clamp(*nan_as, -double{FLT_MAX}, double{FLT_MAX}));
    }
    const PixelType type = depth ? enum_arg<PixelType>("depth", *depth) : PixelType::f32;
    const Samples in = samples_arg(height, "height", copy);
    // As the CLI: keep_alpha keeps the alpha when the input has one (2 or 4+ channels).
    o.keep_alpha = keep_alpha && (in.view.channels == 2 || in.view.channels >= 4);
    PixelBuffer out;
    Status s;
    {
        py::gil_scoped_release release;
        s = height_to_normal_encoded(in.view, o, type, out);
    }
    check(s);
    return buffer_array(std::move(out));
}

py::tuple to_height(py::handle normals, std::optional<double> strength,
                    std::optional<double> texel_strength, const std::string& edge,
                    const std::string& range, const std::string& y, const std::string& encoding,
                    bool reconstruct_z, const std::optional<std::string>& depth, int threads,
                    const std::string& simd, bool copy) {
    if (strength && texel_strength)
        raise_usage("texel_strength", "excludes strength (give one of them)");
    NormalToHeightOptions o;
    if (strength) o.strength = *strength;
    o.texel_strength = texel_strength;
    o.edge = edge_arg(edge);
    o.range = enum_arg<HeightRange>("range", range);
    const Execution exec = exec_arg(threads, simd);
    const PixelType type = depth ? enum_arg<PixelType>("depth", *depth) : PixelType::f32;
    const Samples in = samples_arg(normals, "normals", copy);
    const Image n = decode(in, decode_arg(y, encoding, reconstruct_z), exec);
    Image heights;
    NormalToHeightReport r;
    PixelBuffer stored;
    Status s;
    {
        py::gil_scoped_release release;
        s = normals_to_height(n.view(), o, heights, &r);
        if (s) stored = quantize(heights.view(), type, exec);
    }
    check(s);
    py::dict report;
    report["solver"] = r.solver;
    report["residual_rms"] = r.residual_rms;
    report["residual_relative"] = r.residual_relative;
    report["raw_range"] = r.raw_range;
    report["clamped_nz"] = r.clamped_nz;
    report["flat_fallback"] = r.flat_fallback;
    return py::make_tuple(stored_array(std::move(stored)), report);
}

py::array synth(const std::string& pattern, std::optional<py::object> size, int width, int height,
                std::uint32_t seed, const std::optional<std::string>& depth) {
    SynthOptions o;
    o.pattern = enum_arg<HeightPattern>("pattern", pattern);
    o.width = width;
    o.height = height;
    o.seed = seed;
    if (size) std::tie(o.width, o.height) = size_arg(*size, "size");
    if (o.width < 1 || o.height < 1 || o.width > 65536 || o.height > 65536)
        raise_usage("width x height", "needs 1 .. 65536 texels a side");
    const PixelType type = depth ? enum_arg<PixelType>("depth", *depth) : PixelType::f32;
    PixelBuffer out;
    {
        py::gil_scoped_release release;
        const Image img = synth_height(o);
        out = quantize(img.view(), type);
    }
    return stored_array(std::move(out));
}

}  // namespace

void bind_height(py::module_& m) {
    using namespace py::literals;
    m.def("from_height", &from_height, "height"_a, py::kw_only(), "kernel"_a = "sobel",
          "strength"_a = py::none(), "texel_strength"_a = py::none(), "edge"_a = "wrap",
          "y"_a = "up", "channel"_a = "luma", "invert"_a = false, "keep_alpha"_a = false,
          "depth"_a = py::none(), "nan_as"_a = py::none(), "threads"_a = 0, "simd"_a = "auto",
          "copy"_a = true,
          R"(Height map -> tangent-space normal map (bumpkit from-height).

height: (H, W) or (H, W, C) array. float32 with packed pixels (C-contiguous
  rows; a crop of a larger array too) is read in place; float16/float64 are
  converted to float32 once, uint8/uint16 once to code / max (what reading an
  8/16-bit file gives); copy=False refuses any conversion (UsageError).
kernel: central|sobel|scharr|prewitt|sobel5|multiscale.  strength: height
  range / texture width (default 1/32); texel_strength: gain per texel.
edge: wrap|clamp|mirror, or x,y (wrap,clamp).  y: up|down (gl, dx, ...).  channel: r|g|b|a|luma|avg.
invert: heights as depths.  keep_alpha: copy the input's alpha (2 or 4+
  channels) to output channel 3.  nan_as: value for NaN/Inf heights
  (default: InputError naming the first one).
depth: None or "float" -> float32 signed normals (what an EXR stores);
  "half" -> float32, the floats a half file is written from (write_image
  with depth="half" rounds them); "8" / "16" -> uint8 / uint16 codes
  round((n * 0.5 + 0.5) * max), the samples the CLI writes.
Returns (H, W, 3) or (H, W, 4). The GIL is released during the work.)");
    m.def("to_height", &to_height, "normals"_a, py::kw_only(), "strength"_a = py::none(),
          "texel_strength"_a = py::none(), "edge"_a = "wrap", "range"_a = "normalize", "y"_a = "up",
          "encoding"_a = "auto", "reconstruct_z"_a = false, "depth"_a = py::none(), "threads"_a = 0,
          "simd"_a = "auto", "copy"_a = true,
          R"(Normal map -> height map by a least-squares Poisson solve (bumpkit to-height).

normals: a stored normal map as an array (uint8/uint16 codes, or float; the
  dtype says which, as a file's sample type does), decoded with y, encoding
  (auto|signed|unsigned, float maps) and reconstruct_z as the CLI does.
range: normalize|raw.  depth: None/"float" -> float32, "8"/"16" -> codes.
Returns (heights (H, W, 1), report dict).)");
    m.def("synth", &synth, py::kw_only(), "pattern"_a = "bumps", "size"_a = py::none(),
          "width"_a = 256, "height"_a = 256, "seed"_a = 1, "depth"_a = py::none(),
          R"(A deterministic synthetic height map (bumpkit synth).

pattern: flat|ramp|bumps|noise|steep|dome.  size: N, (W, H) or "WxH"
  (overrides width/height).  depth: None/"float" -> float32 in [0, 1],
  "8"/"16" -> uint8/uint16 codes (the CLI's default file is 16-bit).
Returns (H, W, 1).)");
}

}  // namespace bumpkit::py_bindings
