// bumpkit Python bindings: arrays in and out, errors, small arguments.
#include "common.hpp"

#include <climits>
#include <cstdint>
#include <cstring>

namespace bumpkit::py_bindings {

namespace {

const char* error_class(ErrorCode code) {
    switch (code) {
    case ErrorCode::usage: return "UsageError";
    case ErrorCode::input: return "InputError";
    case ErrorCode::output: return "OutputError";
    default: return "InternalError";
    }
}

std::string shape_text(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
        s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtype_text(const py::array& a) {
    return py::str(a.dtype()).cast<std::string>();
}

// Why a float32 array cannot be read in place ("" when it can).
std::string in_place_refusal(const py::array& a, int h, int w, int c) {
    if (!py::array_t<float>::check_(a)) return "dtype " + dtype_text(a) + " is not float32";
    const auto s = [&](int i) { return a.strides(i); };
    const py::ssize_t f = sizeof(float);
    if (reinterpret_cast<std::uintptr_t>(a.data()) % alignof(float) != 0)
        return "the data is not 4-byte aligned";
    if (a.ndim() == 3 && c > 1 && s(2) != f) return "its channels are not adjacent";
    if (w > 1 && s(1) != f * c) return "its pixels are not adjacent (a strided view)";
    if (h > 1 && (s(0) < f * c * w || s(0) % f != 0))
        return "its rows are not in order (a transposed or reversed view)";
    return {};
}

}  // namespace

void raise_status(const Status& s) {
    py::object cls = py::module_::import("bumpkit._errors").attr(error_class(s.code()));
    py::object err = cls(s.message(), static_cast<int>(s.code()), s.what(), s.file(), s.cause());
    PyErr_SetObject(cls.ptr(), err.ptr());
    throw py::error_already_set();
}

void raise_usage(const std::string& what, const std::string& cause) {
    raise_status(Status::error(ErrorCode::usage, what, "", cause));
}

Execution exec_arg(int threads, const std::string& simd) {
    if (threads < 0 || threads > 1024) raise_usage("threads", "must be 0 (all) .. 1024");
    Execution e;
    e.threads = threads;
    e.simd = enum_arg<SimdMode>("simd", simd);
    return e;
}

Samples samples_arg(py::handle obj, const char* keyword, bool copy, bool codes_as_they_are) {
    if (obj.is_none()) raise_usage(keyword, "is None, not an array");
    py::array a;
    if (py::isinstance<py::array>(obj)) {
        a = py::reinterpret_borrow<py::array>(obj);
    } else {
        if (!copy) raise_usage(keyword, "is not a numpy array (copy=False refuses to convert it)");
        a = py::array::ensure(obj);
        if (!a)
            raise_usage(keyword, "is not array-like (" + py::repr(obj).cast<std::string>() + ")");
    }
    if (a.ndim() != 2 && a.ndim() != 3)
        raise_usage(keyword, "has shape " + shape_text(a) + ": needs (H, W) or (H, W, C)");
    for (py::ssize_t i = 0; i < a.ndim(); ++i)
        if (a.shape(i) > INT_MAX)
            raise_usage(keyword, "has shape " + shape_text(a) + ": a side above 2^31");
    const int h = static_cast<int>(a.shape(0)), w = static_cast<int>(a.shape(1));
    const int c = a.ndim() == 3 ? static_cast<int>(a.shape(2)) : 1;
    if (h == 0 || w == 0 || c == 0) raise_usage(keyword, "is empty (shape " + shape_text(a) + ")");
    if (c > kMaxChannels)
        raise_usage(keyword, "has " + std::to_string(c) + " channels (shape " + shape_text(a) +
                                 "): at most " + std::to_string(kMaxChannels) +
                                 "; images are (H, W, C)");
    const char kind = a.dtype().kind();
    const auto size = a.dtype().itemsize();
    Samples out;
    float scale = 0;  // integer codes: 1 / max
    if (kind == 'f' && (size == 4 || size == 8)) {
        out.type = PixelType::f32;
    } else if (kind == 'f' && size == 2) {
        out.type = PixelType::f16;
    } else if (kind == 'u' && size == 1) {
        out.type = PixelType::u8;
        scale = 1.0f / 255.0f;
    } else if (kind == 'u' && size == 2) {
        out.type = PixelType::u16;
        scale = 1.0f / 65535.0f;
    } else {
        raise_usage(keyword, "has dtype " + dtype_text(a) +
                                 ": bumpkit reads float32 (in place), float16 or float64 "
                                 "(converted) or uint8 / uint16 (converted to code / max)");
    }
    if (codes_as_they_are && scale != 0) {
        out.keep = a;
        out.view = ConstImageView(nullptr, w, h, c, static_cast<std::ptrdiff_t>(w) * c);
        return out;
    }
    const std::string refusal = in_place_refusal(a, h, w, c);
    if (refusal.empty()) {
        out.keep = a;
        out.view = ConstImageView(
            static_cast<const float*>(a.data()), w, h, c,
            h > 1 ? a.strides(0) / py::ssize_t{sizeof(float)} : static_cast<std::ptrdiff_t>(w) * c);
        return out;
    }
    if (!copy) raise_usage(keyword, "needs a copy: " + refusal + " (copy=False)");
    if (scale != 0) {  // integer codes -> float code / max, as read_image reads files
        py::array_t<float> f({static_cast<py::ssize_t>(h), static_cast<py::ssize_t>(w),
                              static_cast<py::ssize_t>(c)});
        py::array_t<float, py::array::c_style | py::array::forcecast> conv(a);
        // The forcecast array holds the codes as floats; scale them as OIIO does.
        const float* src = conv.data();
        float* dst = f.mutable_data();
        const std::size_t n =
            static_cast<std::size_t>(h) * static_cast<std::size_t>(w) * static_cast<std::size_t>(c);
        for (std::size_t i = 0; i < n; ++i)
            dst[i] = src[i] * scale;
        out.keep = f;
    } else {
        out.keep = py::array_t<float, py::array::c_style | py::array::forcecast>(a);
        if (out.keep.ndim() == 2)
            out.keep = out.keep.reshape(
                {static_cast<py::ssize_t>(h), static_cast<py::ssize_t>(w), py::ssize_t{1}});
    }
    out.converted = true;
    out.view = ConstImageView(static_cast<const float*>(out.keep.data()), w, h, c,
                              static_cast<std::ptrdiff_t>(w) * c);
    return out;
}

Image to_image(const ConstImageView& v) {
    Image img = Image::uninitialized(v.width, v.height, v.channels);
    const std::size_t row =
        static_cast<std::size_t>(v.width) * static_cast<std::size_t>(v.channels);
    for (int y = 0; y < v.height; ++y)
        std::memcpy(img.view().row(y), v.row(y), row * sizeof(float));
    return img;
}

py::array image_array(Image&& image) {
    auto* owned = new Image(std::move(image));
    py::capsule owner(owned, [](void* p) { delete static_cast<Image*>(p); });
    const py::ssize_t h = owned->height(), w = owned->width(), c = owned->channels();
    const py::ssize_t f = sizeof(float);
    return py::array_t<float>({h, w, c}, {w * c * f, c * f, f}, owned->data(), owner);
}

py::array buffer_array(PixelBuffer&& buffer) {
    auto* owned = new PixelBuffer(std::move(buffer));
    py::capsule owner(owned, [](void* p) { delete static_cast<PixelBuffer*>(p); });
    const py::ssize_t h = owned->height(), w = owned->width(), c = owned->channels();
    const auto b = static_cast<py::ssize_t>(owned->sample_bytes());
    const std::vector<py::ssize_t> shape{h, w, c}, strides{w * c * b, c * b, b};
    switch (owned->type()) {
    case PixelType::u8:
        return py::array_t<std::uint8_t>(shape, strides, owned->row<std::uint8_t>(0), owner);
    case PixelType::u16:
        return py::array_t<std::uint16_t>(shape, strides, owned->row<std::uint16_t>(0), owner);
    default: return py::array_t<float>(shape, strides, owned->row<float>(0), owner);
    }
}

py::array stored_array(PixelBuffer&& buffer) {
    (void)clamp_to_storable(buffer);  // no Inf/NaN leaves as stored samples
    return buffer_array(std::move(buffer));
}

namespace {

std::vector<double> numbers(py::handle obj, const char* keyword, std::size_t n) {
    std::vector<double> v;
    try {
        for (py::handle x : obj)
            v.push_back(x.cast<double>());
    } catch (const py::cast_error&) {
        raise_usage(keyword, "needs numbers");
    }
    if (v.size() != n) raise_usage(keyword, "needs " + std::to_string(n) + " numbers");
    for (double x : v)
        if (!std::isfinite(x)) raise_usage(keyword, "needs finite numbers");
    return v;
}

}  // namespace

Vec3 vec3_arg(py::handle obj, const char* keyword) {
    if (py::isinstance<py::str>(obj)) {
        if (auto v = parse_vec3(obj.cast<std::string>())) return *v;
        raise_usage(keyword, "'" + obj.cast<std::string>() + "' is not x,y,z");
    }
    const auto v = numbers(obj, keyword, 3);
    return {v[0], v[1], v[2]};
}

Vec3 rgb_arg(py::handle obj, const char* keyword) {
    if (py::isinstance<py::str>(obj)) {
        if (auto v = parse_rgb(obj.cast<std::string>())) return *v;
        raise_usage(keyword, "'" + obj.cast<std::string>() + "' is not r,g,b or one value");
    }
    if (py::isinstance<py::float_>(obj) || py::isinstance<py::int_>(obj)) {
        const double x = obj.cast<double>();
        if (!std::isfinite(x)) raise_usage(keyword, "needs finite numbers");
        return {x, x, x};
    }
    const auto v = numbers(obj, keyword, 3);
    return {v[0], v[1], v[2]};
}

std::pair<double, double> pair_arg(py::handle obj, const char* keyword) {
    if (py::isinstance<py::str>(obj)) {
        if (auto v = parse_pair(obj.cast<std::string>())) return *v;
        raise_usage(keyword, "'" + obj.cast<std::string>() + "' is not a,b");
    }
    const auto v = numbers(obj, keyword, 2);
    return {v[0], v[1]};
}

std::pair<int, int> size_arg(py::handle obj, const char* keyword) {
    std::optional<std::pair<int, int>> s;
    if (py::isinstance<py::str>(obj)) {
        s = parse_size(obj.cast<std::string>());
    } else if (py::isinstance<py::int_>(obj)) {
        s = parse_size(std::to_string(obj.cast<long long>()));
    } else {
        const auto v = numbers(obj, keyword, 2);
        if (v[0] == std::floor(v[0]) && v[1] == std::floor(v[1]) && v[0] >= 0 && v[1] >= 0 &&
            v[0] < 1e9 && v[1] < 1e9)
            s = parse_size(std::to_string(static_cast<long>(v[0])) + "x" +
                           std::to_string(static_cast<long>(v[1])));
    }
    if (!s) raise_usage(keyword, "needs W x H: positive integers up to 65536 (N, (W, H) or 'WxH')");
    return *s;
}

NormalDecodeOptions decode_arg(const std::string& y, const std::string& encoding,
                               bool reconstruct_z, const std::string& layout) {
    NormalDecodeOptions d;
    d.y = enum_arg<YConvention>("y", y);
    d.encoding = enum_arg<SampleRange>("encoding", encoding);
    d.reconstruct_z = reconstruct_z;
    d.layout = enum_arg<ChannelLayout>("layout", layout);
    return d;
}

Image decode(const Samples& in, const NormalDecodeOptions& options, const Execution& exec) {
    Image normals;
    Status s;
    {
        py::gil_scoped_release release;
        s = decode_normals(in.view, in.type, options, normals, exec);
    }
    check(s);
    return normals;
}

py::array encoded_normals(const Image& normals, const std::optional<std::string>& depth,
                          YConvention y, const Execution& exec) {
    const PixelType type = depth ? enum_arg<PixelType>("depth", *depth) : PixelType::f32;
    PixelBuffer out;
    {
        py::gil_scoped_release release;
        out = encode_normals(normals.view(), type, y, exec);
    }
    return stored_array(std::move(out));
}

}  // namespace bumpkit::py_bindings
