// bumpkit Python bindings: what every binding family shares (arrays in and
// out, errors, enum and option arguments). Only the public library API
// (include/bumpkit/) is used; nothing of the CLI.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bumpkit/bumpkit.hpp"

namespace bumpkit::py_bindings {

namespace py = pybind11;

/// Raises the bumpkit.Error subclass of s.code() (bumpkit/_errors.py) with
/// the library's one-line message and its parts (what, file, cause).
[[noreturn]] void raise_status(const Status& s);
/// A usage error raised by the bindings themselves (bad argument).
[[noreturn]] void raise_usage(const std::string& what, const std::string& cause);
/// Raises when `s` is an error; the GIL must be held.
inline void check(const Status& s) {
    if (!s) raise_status(s);
}

/// The enum value spelled `name` as on the command line (parse_enum, aliases
/// included); a usage error naming the keyword and the choices otherwise.
template <class E>
E enum_arg(const char* keyword, const std::string& name) {
    if (auto v = parse_enum<E>(name)) return *v;
    raise_usage(keyword, "'" + name + "' is not one of " + enum_choices<E>());
}
/// An edge argument: one name for both axes, or "x,y" ("wrap,clamp").
inline EdgeModes edge_arg(const std::string& name) {
    if (auto v = parse_edge_modes(name)) return *v;
    raise_usage("edge", "'" + name + "' is not one of " + enum_choices<EdgeMode>() +
                            " or two of them as x,y (wrap,clamp)");
}
template <class E>
std::optional<E> optional_enum_arg(const char* keyword, const std::optional<std::string>& name) {
    if (!name) return std::nullopt;
    return enum_arg<E>(keyword, *name);
}
template <class E>
std::string name_of(E value) {
    return std::string(to_string(value));
}

/// threads / simd keywords (the CLI's --threads, --simd).
Execution exec_arg(int threads, const std::string& simd);

/// Samples read from a numpy array: a (H, W, C) float view (a 2-D array is
/// C = 1) and the stored type the array's dtype stands for (uint8 -> "8",
/// uint16 -> "16", float16 -> "half", float32/float64 -> "float").
/// A C-contiguous-rows float32 array (row stride a positive multiple of the
/// pixel size, pixels and channels packed, 4-byte aligned) is read in place;
/// anything else is converted once into a new float32 array (uint8/uint16 as
/// code / max, as read_image reads files). copy=False makes that conversion
/// a usage error instead. `keep` holds the array the view points into.
/// With codes_as_they_are, a uint8/uint16 array is only checked: `keep` is
/// the array itself and view.data is null (its sizes are set).
struct Samples {
    py::array keep;
    ConstImageView view;
    PixelType type = PixelType::f32;
    bool converted = false;
};
Samples samples_arg(py::handle obj, const char* keyword, bool copy = true,
                    bool codes_as_they_are = false);

/// The samples copied into an owning Image (for library calls that take one).
Image to_image(const ConstImageView& v);

/// Array sharing an Image's storage (no copy): shape (H, W, C), float32.
py::array image_array(Image&& image);
/// Array sharing a PixelBuffer's storage: uint8, uint16 or float32 (f16
/// buffers hold floats), shape (H, W, C).
py::array buffer_array(PixelBuffer&& buffer);

/// A float buffer (f16/f32) as a float32 array after clamp_to_storable, or
/// the integer codes as they are.
py::array stored_array(PixelBuffer&& buffer);

/// The (x, y, z) of a 3-sequence or an "x,y,z" string (parse_vec3).
Vec3 vec3_arg(py::handle obj, const char* keyword);
/// A colour: a 3-sequence, one number, or an "r,g,b" / "v" string (parse_rgb).
Vec3 rgb_arg(py::handle obj, const char* keyword);
/// A pair (a, b) of a 2-sequence or an "a,b" string (parse_pair).
std::pair<double, double> pair_arg(py::handle obj, const char* keyword);
/// A size: an int N (N x N), a (W, H) sequence or a "WxH" string (parse_size).
std::pair<int, int> size_arg(py::handle obj, const char* keyword);

/// The CLI's decode options for a normal-map input (--y, --encoding,
/// --reconstruct-z, --layout).
NormalDecodeOptions decode_arg(const std::string& y, const std::string& encoding,
                               bool reconstruct_z, const std::string& layout = "auto");
/// decode_normals with the GIL released: 3 channels, Y-up, signed.
Image decode(const Samples& in, const NormalDecodeOptions& options, const Execution& exec);

/// Normals (3 channels, Y-up frame) encoded as the CLI writes them:
/// encode_normals(type, y) then clamp_to_storable; depth None is "float".
py::array encoded_normals(const Image& normals, const std::optional<std::string>& depth,
                          YConvention y, const Execution& exec);

/// Registration of each binding family.
void bind_io(py::module_& m);
void bind_height(py::module_& m);
void bind_normals(py::module_& m);
void bind_shade(py::module_& m);
void bind_checks(py::module_& m);
void bind_bcn(py::module_& m);

}  // namespace bumpkit::py_bindings
