// bumpkit Python bindings: the BC1/BC3n/BC4/BC5 block encoders (bcn.hpp)
// and ASTC through libastcenc (astc.hpp).
#include "bumpkit/astc.hpp"
#include "common.hpp"

namespace bumpkit::py_bindings {

namespace {

py::bytes bc_encode_binding(py::handle image, const std::string& format, const std::string& quality,
                            bool normal_aware, int threads, const std::string& simd, bool copy) {
    BcOptions o;
    o.format = enum_arg<BcFormat>("format", format);
    o.quality = enum_arg<BcQuality>("quality", quality);
    o.normal_aware = normal_aware;
    o.exec = exec_arg(threads, simd);
    if (!py::isinstance<py::array_t<std::uint8_t>>(image))
        raise_usage("image",
                    "needs a uint8 array (8-bit codes: encode_normals(..., depth=\"8\") "
                    "or read_image of an 8-bit file)");
    auto a = py::reinterpret_borrow<py::array>(image);
    if (a.ndim() != 2 && a.ndim() != 3) raise_usage("image", "needs shape (H, W) or (H, W, C)");
    if (a.size() == 0) raise_usage("image", "is empty");
    const bool packed =
        (a.ndim() == 2 || a.shape(2) == 1 || a.strides(2) == 1) &&
        (a.shape(1) == 1 || a.strides(1) == (a.ndim() == 3 ? a.shape(2) : 1)) &&
        (a.shape(0) == 1 || a.strides(0) >= a.shape(1) * (a.ndim() == 3 ? a.shape(2) : 1));
    if (!packed) {
        if (!copy)
            raise_usage("image", "needs a copy: its pixels are not packed rows (copy=False)");
        a = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>(a);
    }
    ByteImageView v;
    v.data = static_cast<const std::uint8_t*>(a.data());
    v.height = static_cast<int>(a.shape(0));
    v.width = static_cast<int>(a.shape(1));
    v.channels = a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 1;
    v.row_stride = v.height > 1 ? a.strides(0) : static_cast<std::ptrdiff_t>(v.width) * v.channels;
    std::vector<std::uint8_t> out;
    Status s;
    {
        py::gil_scoped_release release;
        s = bc_encode(v, o, out);
    }
    check(s);
    return py::bytes(reinterpret_cast<const char*>(out.data()), out.size());
}

py::array bc_decode_binding(const py::bytes& blocks, const std::string& format, int width,
                            int height) {
    const BcFormat f = enum_arg<BcFormat>("format", format);
    if (width < 1 || height < 1) raise_usage("width x height", "needs positive sizes");
    const std::string_view bytes = blocks;
    std::vector<std::uint8_t> out;
    Status s;
    {
        py::gil_scoped_release release;
        s = bc_decode(f, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), width,
                      height, out);
    }
    check(s);
    const py::ssize_t c = bc_channels(f);
    py::array_t<std::uint8_t> a(
        {static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width), c});
    std::copy(out.begin(), out.end(), a.mutable_data());
    return a;
}

AstcBlock astc_block_arg(const std::string& block) {
    return enum_arg<AstcBlock>("block", block);
}

py::bytes astc_encode_binding(py::handle image, const std::string& block,
                              const std::string& quality, int threads, const std::string& simd,
                              bool copy) {
    AstcOptions o;
    o.block = astc_block_arg(block);
    o.quality = enum_arg<BcQuality>("quality", quality);
    o.exec = exec_arg(threads, simd);
    const Samples in = samples_arg(image, "image", copy);
    if (in.view.channels < 2)
        raise_usage("image", "needs the stored X and Y of a normal map (at least 2 channels)");
    std::vector<std::uint8_t> out;
    Status s;
    {
        py::gil_scoped_release release;
        s = astc_encode_normals(in.view, o, out);
    }
    check(s);
    return py::bytes(reinterpret_cast<const char*>(out.data()), out.size());
}

py::array astc_decode_binding(const py::bytes& blocks, const std::string& block, int width,
                              int height, bool rebuild_z, int threads) {
    const AstcBlock b = astc_block_arg(block);
    if (width < 1 || height < 1) raise_usage("width x height", "needs positive sizes");
    const std::string_view bytes = blocks;
    Image out;
    Status s;
    {
        py::gil_scoped_release release;
        s = astc_decode_normals(b, reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                bytes.size(), width, height, out, rebuild_z,
                                exec_arg(threads, "auto"));
    }
    check(s);
    return image_array(std::move(out));
}

}  // namespace

void bind_bcn(py::module_& m) {
    using namespace py::literals;
    m.def("bc_encode", &bc_encode_binding, "image"_a, py::kw_only(), "format"_a = "bc5",
          "quality"_a = "default", "normal_aware"_a = false, "threads"_a = 0, "simd"_a = "auto",
          "copy"_a = true,
          R"(Block-compresses 8-bit samples (bcn.hpp): the blocks as bytes.

image: uint8 (H, W, C), at least bc_channels(format) channels (bc4 1, bc5 and
bc3n 2: X, Y; bc1 3); packed rows are read in place. format: bc1|bc3n|bc4|bc5.
quality: fast|default|best. normal_aware: bc5/bc3n minimise the rebuilt
normal's angle.)");
    m.def("bc_decode", &bc_decode_binding, "blocks"_a, py::kw_only(), "format"_a, "width"_a,
          "height"_a,
          R"(Decodes blocks to uint8 (H, W, bc_channels(format)), as OpenImageIO's DDS
reader does.)");
    m.def("astc_encode", &astc_encode_binding, "image"_a, py::kw_only(), "block"_a = "4x4",
          "quality"_a = "default", "threads"_a = 0, "simd"_a = "auto", "copy"_a = true,
          R"(ASTC blocks (LDR, UNORM) of a normal map's stored X and Y (astc.hpp): bytes.

image: stored samples (H, W, C >= 2) in [0, 1] ((n + 1) / 2), as read_image
returns or encode_normals writes: uint8/uint16 codes or floats (float32 with
packed rows is read in place, others converted once). block: 4x4|5x5|6x6.
quality: fast|default|best (astcenc's fast, medium, thorough presets).
Encoded in astcenc's normal-map mode (X in luminance, Y in alpha), the
blocks `bumpkit encode --format astc4x4` stores for level 0.)");
    m.def("astc_decode", &astc_decode_binding, "blocks"_a, py::kw_only(), "block"_a = "4x4",
          "width"_a, "height"_a, "rebuild_z"_a = false, "threads"_a = 0,
          R"(Decodes ASTC normal-map blocks to float32 stored X, Y (H, W, 2) in [0, 1], or
with rebuild_z X, Y and the rebuilt stored Z (H, W, 3). An invalid block is an
InputError.)");
    m.def(
        "bc_channels",
        [](const std::string& f) { return bc_channels(enum_arg<BcFormat>("format", f)); },
        "format"_a, "Channels a format stores: bc4 1, bc5/bc3n 2, bc1 3.");
}

}  // namespace bumpkit::py_bindings
