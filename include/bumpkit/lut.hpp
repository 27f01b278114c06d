// bumpkit: sin/cos tables over a full turn, the ones the polar transform
// (docs/polar-transform.md) reads instead of calling sin and cos.
//
// Domain and mapping: entry i holds sin and cos of i * 2pi / K for i in
// [0, K), K a power of two, plus a guard entry K equal to entry 0 (so linear
// interpolation never wraps). Angles are addressed as fixed-point turns
// (Turn: 2^32 = one full turn), so angle differences such as bL - bN are
// integer subtractions that wrap modulo a turn for free, and a turn maps to
// a table index with one shift.
//
// Values: computed in double from the first quadrant and reflected, so the
// quadrant points are exact (sin 0 = 0, sin pi/2 = 1, sin pi = 0, ...), then
// rounded to float. One generator (make) builds every table: the exports of
// `bumpkit lut` and the shading code read the same bits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bumpkit/enum_names.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// An angle as a fraction of a full turn: 2^32 = 2pi.
using Turn = std::uint32_t;
/// The Turn nearest to `radians` (any finite value; wraps modulo 2pi).
Turn turn_from_radians(double radians) noexcept;
/// The angle of a Turn in [0, 2pi).
double radians_from_turn(Turn t) noexcept;

enum class LutInterp {
    nearest,  ///< the entry nearest to the angle; sin and cos from the same entry
    linear,   ///< linear interpolation between the two nearest entries
};

template <>
struct EnumNames<LutInterp> {
    static constexpr std::array<std::pair<LutInterp, std::string_view>, 2> table{{
        {LutInterp::nearest, "nearest"},
        {LutInterp::linear, "linear"},
    }};
};

inline constexpr int kMinLutSize = 4;
inline constexpr int kMaxLutSize = 1 << 20;

class SinCosTable {
public:
    /// The table of `size` entries (a power of two in [kMinLutSize, kMaxLutSize]).
    static Result<SinCosTable> make(int size);

    int size() const noexcept { return size_; }
    int log2_size() const noexcept { return log2_; }
    /// size() + 1 entries; entry size() repeats entry 0.
    const float* sin_data() const noexcept { return sin_.data(); }
    const float* cos_data() const noexcept { return cos_.data(); }

    /// sin and cos of `t`. Nearest takes both from one entry: a vector
    /// rotated with them keeps unit length up to float rounding.
    void sincos(Turn t, LutInterp interp, float& s, float& c) const noexcept {
        const int shift = 32 - log2_;
        if (interp == LutInterp::nearest) {
            const auto i = static_cast<std::uint32_t>((t + (Turn{1} << (shift - 1))) >> shift) &
                           static_cast<std::uint32_t>(size_ - 1);
            s = sin_[i];
            c = cos_[i];
        } else {
            const std::uint32_t i = t >> shift;
            const float f = static_cast<float>(t & ((Turn{1} << shift) - 1)) *
                            (1.0f / static_cast<float>(Turn{1} << shift));
            s = sin_[i] + f * (sin_[i + 1] - sin_[i]);
            c = cos_[i] + f * (cos_[i + 1] - cos_[i]);
        }
    }

    /// Largest |error| of sin or cos over the whole domain for `interp`:
    /// nearest sin(pi / K), linear (2pi / K)^2 / 8, each plus float rounding
    /// (2^-24 per entry and per interpolation step). Tests hold the table to it.
    double error_bound(LutInterp interp) const noexcept;

private:
    int size_ = 0, log2_ = 0;
    std::vector<float> sin_, cos_;
};

enum class LutFormat {
    exr,   ///< 1-row float image, channels "cos" then "sin" (EXR sorts by name), size + 1 columns
    bin,   ///< little-endian: "BKSINCOS", u32 version 1, u32 size, u32 interp, then size + 1 float
           ///< sin, size + 1 float cos
    c,     ///< a C header with static const float arrays an engine compiles in
    json,  ///< {"size", "interp", "mapping", "sin": [...], "cos": [...]}
};

template <>
struct EnumNames<LutFormat> {
    static constexpr std::array<std::pair<LutFormat, std::string_view>, 4> table{{
        {LutFormat::exr, "exr"},
        {LutFormat::bin, "bin"},
        {LutFormat::c, "c"},
        {LutFormat::json, "json"},
    }};
};

/// The text of a table in the bin, c or json format (exr is written through
/// the image writer: see write_lut in io.hpp). Floats are printed with 9
/// significant digits, which read back to the same bits.
std::string serialize_lut(const SinCosTable& table, LutInterp interp, LutFormat format);

/// Reads the bin format back (for tests and engines' loaders to compare).
Result<SinCosTable> parse_lut_bin(const std::string& bytes);

/// Shading error a table causes, from a deterministic study: normals within
/// 60 degrees of +Z and lights on the upper hemisphere, transformed with the
/// polar transform (eq. 5) using table sin/cos for all six terms, against
/// exact double-precision trig. Errors in 8-bit levels (x255) of
/// max(0, L'.z) (diffuse) and max(0, H'.z)^n (specular).
struct LutShadingError {
    double sin_cos_max = 0;        ///< largest |sin/cos error| seen in the study
    double diffuse_levels = 0;     ///< max error of the diffuse term, 8-bit levels
    double specular_levels = 0;    ///< max error of the specular term, 8-bit levels
    double unit_length_error = 0;  ///< max | |L'| - 1 |
};
LutShadingError measure_lut_shading_error(const SinCosTable& table, LutInterp interp,
                                          double shininess, int samples = 200000);

}  // namespace bumpkit
