// bumpkit: blending a detail normal map onto a base normal map.
//
// With base b and detail d (unit, tangent space, Y-up) the modes are those
// compared by Barre-Brisebois and Hill, "Blending in Detail" (2012):
// - rnm (reoriented normal mapping, the default): d rotated by the rotation
//   that takes +Z to b. With t = b + (0, 0, 1) and u = d * (-1, -1, 1):
//   r = t * dot(t, u) / t.z - u. Exact for unit inputs; a flat detail gives b,
//   a flat base gives d. For b.z < 0, t.z is computed as
//   (b.x^2 + b.y^2) / (1 - b.z), without cancellation, so bases near -Z
//   (0.01 degree away) blend to float precision; b = -Z exactly has no
//   defined rotation (the result is then (d.x, d.y, -d.z)).
// - udn (as in Unreal's "detail normal"): normalize(b.x + d.x, b.y + d.y, b.z).
// - whiteout (Hill): normalize(b.x + d.x, b.y + d.y, b.z * d.z).
// - linear: normalize(b + d), the plain average that flattens both.
//
// --detail-strength S scales the detail's slopes before blending:
// d' = normalize(S * d.x, S * d.y, d.z); S = 0 makes the detail flat, S = 1
// keeps it as it is.
#pragma once

#include <array>
#include <string_view>
#include <utility>

#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

enum class BlendMode { rnm, udn, whiteout, linear };

template <>
struct EnumNames<BlendMode> {
    static constexpr std::array<std::pair<BlendMode, std::string_view>, 4> table{{
        {BlendMode::rnm, "rnm"},
        {BlendMode::udn, "udn"},
        {BlendMode::whiteout, "whiteout"},
        {BlendMode::linear, "linear"},
    }};
};

struct BlendOptions {
    BlendMode mode = BlendMode::rnm;
    double detail_strength = 1.0;  ///< 0 .. 16
    /// How many times the detail repeats across the base, in x and y (nearest
    /// texel: base texel x reads detail texel floor((x + 0.5) * U * dw / bw)
    /// mod dw). 0: automatic, 1 for equal sizes, base / detail when each base
    /// side is a whole multiple of the detail's; other sizes need a count.
    double detail_tile_u = 0, detail_tile_v = 0;
    Execution exec;
};
inline constexpr double kMaxDetailTile = 65536.0;

inline constexpr double kMaxDetailStrength = 16.0;

/// Blends `detail` onto `base` (both 3+ channels, signed normals in the Y-up
/// frame; the detail tiled over the base per detail_tile_u/v; any length:
/// both are normalized first, and zero or
/// non-finite texels count as +Z). `out` gets 3 channels of unit normals.
/// float32, rows in parallel; the output does not depend on the thread count.
Status blend_normals(ConstImageView base, ConstImageView detail, const BlendOptions& options,
                     Image& out);

/// float64 reference of blend_normals: the yardstick its tests hold it to.
Status blend_normals_reference(ConstImageView base, ConstImageView detail,
                               const BlendOptions& options, Image& out);

}  // namespace bumpkit
