// bumpkit: the conventions every stage shares (see docs/conventions.md).
//
// Tangent space:  +X points along increasing image column (u, right).
//                 +Y points up the image (OpenGL, YConvention::up, rows
//                 decreasing) or down the image (DirectX, YConvention::down).
//                 +Z points out of the surface. A flat surface is (0, 0, 1).
// Image origin:   row 0 is the top row of the file.
// Encoding:       integer files store round((n * 0.5 + 0.5) * max) per
//                 component (round half up, max = 255 or 65535), so 8-bit
//                 (128, 128, 255) is (0.0039, 0.0039, 1) and (0,0,1) encodes
//                 as (128, 128, 255). Float files (EXR, float/half TIFF) store
//                 the signed components n directly.
#pragma once

#include <cmath>
#include <cstdint>

#include "bumpkit/enum_names.hpp"
#include "bumpkit/image.hpp"

namespace bumpkit {

/// Direction of the tangent-space +Y axis in the image.
enum class YConvention {
    up,    ///< OpenGL / Blender / Unity / Maya: +Y toward the top row
    down,  ///< DirectX / Unreal / 3ds Max: +Y toward the bottom row
};

template <>
struct EnumNames<YConvention> {
    static constexpr std::array<std::pair<YConvention, std::string_view>, 2> table{{
        {YConvention::up, "up"},
        {YConvention::down, "down"},
    }};
    /// What other tools call them: OpenGL (Blender, Maya, Unity) and
    /// DirectX (Unreal, Substance's DirectX preset).
    static constexpr std::array<std::pair<YConvention, std::string_view>, 4> aliases{{
        {YConvention::up, "gl"},
        {YConvention::up, "opengl"},
        {YConvention::down, "dx"},
        {YConvention::down, "directx"},
    }};
};

/// The unorm code of a signed component n in [-1, 1] (clamped):
/// round((n * 0.5 + 0.5) * max), rounding halves up. float64 reference of the
/// encoding every fast path must match within one code.
inline std::uint32_t encode_unorm_reference(double n, int max_code) {
    const double v = std::fmin(std::fmax(n * 0.5 + 0.5, 0.0), 1.0);
    return static_cast<std::uint32_t>(std::floor(v * max_code + 0.5));
}

/// The signed component a unorm code stands for: code / max * 2 - 1.
inline double decode_unorm(std::uint32_t code, int max_code) {
    return static_cast<double>(code) / max_code * 2.0 - 1.0;
}

/// Angle in degrees between two (not necessarily unit) vectors, computed with
/// atan2(|a x b|, a . b), which stays accurate for tiny angles where acos does
/// not. Returns 0 when either vector is zero.
double angle_between_deg(const double a[3], const double b[3]);

}  // namespace bumpkit
