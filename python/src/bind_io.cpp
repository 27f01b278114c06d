// bumpkit Python bindings: reading and writing image files (io.hpp).
#include <cstring>

#include "common.hpp"

namespace bumpkit::py_bindings {

namespace {

py::dict info_dict(const ImageInfo& info) {
    py::dict d;
    d["width"] = info.width;
    d["height"] = info.height;
    d["channels"] = info.channels;
    d["alpha_channel"] = info.alpha_channel;
    d["depth"] = name_of(info.type);
    d["format"] = info.format;
    d["channel_names"] = info.channel_names;
    py::dict attributes;
    for (const auto& [k, v] : info.attributes)
        attributes[py::str(k)] = v;
    d["attributes"] = attributes;
    d["content_hash"] = info.content_hash;
    return d;
}

ReadOptions read_options(std::uint64_t max_pixels, std::uint64_t max_memory) {
    ReadOptions r;
    r.max_pixels = max_pixels;
    r.max_memory = max_memory;
    return r;
}

py::tuple read(const std::string& path, std::uint64_t max_pixels, std::uint64_t max_memory) {
    Result<LoadedImage> loaded = Status{};
    {
        py::gil_scoped_release release;
        loaded = read_image(path, read_options(max_pixels, max_memory));
    }
    if (!loaded) raise_status(loaded.status());
    LoadedImage& img = loaded.value();
    const PixelType type = img.info.type;
    py::array pixels;
    if (type == PixelType::u8 || type == PixelType::u16) {
        PixelBuffer codes;
        {
            py::gil_scoped_release release;
            codes = quantize(img.pixels.view(), type);  // code / max back to the exact codes
        }
        pixels = buffer_array(std::move(codes));
    } else {
        pixels = image_array(std::move(img.pixels));
        if (type == PixelType::f16) pixels = pixels.attr("astype")("float16");
    }
    return py::make_tuple(pixels, info_dict(img.info));
}

py::dict read_info(const std::string& path, std::uint64_t max_pixels) {
    Result<ImageInfo> info = Status{};
    {
        py::gil_scoped_release release;
        info = read_image_info(path, read_options(max_pixels, 0));
    }
    if (!info) raise_status(info.status());
    return info_dict(info.value());
}

template <class T>
void copy_rows(const py::array& a, PixelBuffer& out) {
    py::array_t<T, py::array::c_style | py::array::forcecast> c(a);
    const std::size_t row = out.row_bytes();
    for (int y = 0; y < out.height(); ++y)
        std::memcpy(out.row<T>(y), c.data() + static_cast<std::size_t>(y) * row / sizeof(T), row);
}

void write(const std::string& path, py::handle pixels, const std::optional<std::string>& depth,
           int compression, std::optional<py::dict> metadata,
           std::optional<std::vector<std::string>> channel_names, int threads) {
    if (compression < -1 || compression > 9) raise_usage("compression", "needs -1 or 0 .. 9");
    // Integer codes are copied once, straight into the buffer written.
    const Samples in = samples_arg(pixels, "pixels", true, true);
    const std::optional<PixelType> asked = optional_enum_arg<PixelType>("depth", depth);
    PixelType type = asked.value_or(in.type == PixelType::f16 ? PixelType::f16 : in.type);
    const bool integer_array = in.type == PixelType::u8 || in.type == PixelType::u16;
    if (integer_array && type != in.type)
        raise_usage("depth", "a " + name_of(in.type) + "-bit array is written as it is (depth \"" +
                                 name_of(in.type) + "\"), not as " + name_of(type));
    const py::array& a = in.keep;
    PixelBuffer buffer;
    if (integer_array) {
        buffer.reset(type, in.view.width, in.view.height, in.view.channels);
        if (type == PixelType::u8)
            copy_rows<std::uint8_t>(a, buffer);
        else
            copy_rows<std::uint16_t>(a, buffer);
    } else {
        py::gil_scoped_release release;
        // Float samples: stored as float or half; 8/16 bits as unorm codes of data.
        buffer = quantize(in.view, is_float(type) ? PixelType::f32 : type);
        if (type == PixelType::f16)
            buffer.reset(PixelType::f16, buffer.width(), buffer.height(), buffer.channels());
    }
    (void)clamp_to_storable(buffer);  // no Inf or NaN into a file
    WriteOptions w;
    w.type = type;
    w.compression = compression;
    w.threads = threads;
    if (metadata)
        for (auto [k, v] : *metadata)
            w.metadata.emplace_back(py::str(k).cast<std::string>(), py::str(v).cast<std::string>());
    if (channel_names) w.channel_names = *channel_names;
    Status s;
    {
        py::gil_scoped_release release;
        s = write_image(path, buffer, w);
    }
    check(s);
}

}  // namespace

void bind_io(py::module_& m) {
    using namespace py::literals;
    m.def("read_image", &read, "path"_a, py::kw_only(), "max_pixels"_a = kDefaultMaxPixels,
          "max_memory"_a = 0,
          R"(Reads an image file: (pixels, info).

pixels: (H, W, C) in the file's sample type: uint8 / uint16 codes, float16
  (half files) or float32, raw (no colour conversion, alpha as stored).
info: width, height, channels, alpha_channel, depth ("8"|"16"|"half"|
  "float"), format, channel_names, attributes (dict), content_hash.
Every bumpkit function reads these arrays as the CLI reads the file.
max_pixels / max_memory: the CLI's --max-pixels / --max-memory (bytes).)");
    m.def("read_image_info", &read_info, "path"_a, py::kw_only(),
          "max_pixels"_a = kDefaultMaxPixels, "The header of an image file (info as read_image).");
    m.def("write_image", &write, "path"_a, "pixels"_a, py::kw_only(), "depth"_a = py::none(),
          "compression"_a = -1, "metadata"_a = py::none(), "channel_names"_a = py::none(),
          "threads"_a = 0,
          R"(Writes an image atomically (a temporary file renamed over the target).

pixels: (H, W) or (H, W, C). uint8 / uint16 arrays are written as those
  codes; float arrays as float (depth None or "float"), half ("half") or
  unorm codes round(clamp(v, 0, 1) * max) ("8", "16"; data such as heights).
  NaN is stored as 0 and values beyond the type's range are clamped.
The extension picks the format (.png, .exr, .tif, .tga, ...).
metadata: {name: value} text attributes (PNG text chunks, EXR/TIFF
  attributes). channel_names: default R, G, B, A.)");
}

}  // namespace bumpkit::py_bindings
