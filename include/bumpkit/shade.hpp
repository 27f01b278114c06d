// bumpkit: lit previews of normal maps (Blinn-Phong as in the paper), with
// the classic TBN transform and the polar-coordinate transform side by side.
//
// Shading, per light l (I_l intensity, C_l colour), in linear Rec.709:
//     c = ambient * albedo
//       + sum_l I_l C_l (kd * albedo * max(0, L'.N') + ks * gloss * max(0, H'.N')^n)
// with L' and H' = normalize(L + V) brought into the tangent frame of the
// surface point, N' the map's normal. A light below the geometric surface
// (L . Ng <= 0) contributes nothing. L = -V (zero half vector) uses H' = +Z.
//
// Geometry (framing is fixed; --view and --projection set the view vector V
// used for shading, not the camera framing):
//   plane     the image is the texture (--tile repeats it), frame = identity
//   sphere    unit sphere seen from +Z, axis Y, lat-long UV: u along the
//             longitude b_G, v along the latitude a_G; its UV tangent frame is
//             exactly the frame the polar transform implies
//   cylinder  radius 1, axis Y, height 2, seen from +Z; u around, v along Y
// Texel lookup is nearest. Albedo and gloss maps are resampled (nearest) to
// the normal map's size, so all three share texel coordinates.
//
// Methods: `reference` float64 TBN with normalization and exact trig, the
// yardstick; `tbn` float32 TBN as a renderer does it; `polar` eq. 5 with
// exact sin/cos; `polar-lut` eq. 5 with sin/cos from a SinCosTable, angles
// as Turns so bL - bN is an integer subtraction. `auto` picks per the plan
// (see ShadePlan). The plan computes only what the scene needs.
//
// `polar-table`: when the shaded value depends on the texel's normal alone
// (plane geometry, at the map's size or tiled; directional lights; ortho
// view), the lighting is evaluated once per polar code pair per image with
// the reference's float64 arithmetic, and each pixel is one table lookup:
//   8 or 10-bit polar maps  an exact table of 2^bits x 2^bits entries (only
//                           the code pairs the map uses are evaluated); its
//                           result is the reference's on the same map up to
//                           float rounding (bit-identical without albedo
//                           and gloss, which multiply the terms afterwards)
//   normal maps             converted to polar codes first (table_bits: 8 or
//                           10), with the storage error that brings
//                           (ShadePlan::storage_bound_levels)
//   12/16-bit, float maps   a bilinear 2D table over the two angles (its
//                           size from the shininess), error bounded by
//                           ShadePlan::table_bound_levels
// Other scenes (sphere, cylinder, point lights, perspective) are a usage
// error with polar-table.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bumpkit/color.hpp"
#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/lut.hpp"
#include "bumpkit/polar.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

enum class ShadeMethod { reference, tbn, polar, polar_lut, automatic, polar_table };
enum class Geometry { plane, sphere, cylinder };
enum class LightType { directional, point };
enum class Projection { ortho, perspective };

template <>
struct EnumNames<ShadeMethod> {
    static constexpr std::array<std::pair<ShadeMethod, std::string_view>, 6> table{{
        {ShadeMethod::reference, "reference"},
        {ShadeMethod::tbn, "tbn"},
        {ShadeMethod::polar, "polar"},
        {ShadeMethod::polar_lut, "polar-lut"},
        {ShadeMethod::polar_table, "polar-table"},
        {ShadeMethod::automatic, "auto"},
    }};
};
template <>
struct EnumNames<Geometry> {
    static constexpr std::array<std::pair<Geometry, std::string_view>, 3> table{{
        {Geometry::plane, "plane"},
        {Geometry::sphere, "sphere"},
        {Geometry::cylinder, "cylinder"},
    }};
};
template <>
struct EnumNames<LightType> {
    static constexpr std::array<std::pair<LightType, std::string_view>, 2> table{{
        {LightType::directional, "directional"},
        {LightType::point, "point"},
    }};
};
template <>
struct EnumNames<Projection> {
    static constexpr std::array<std::pair<Projection, std::string_view>, 2> table{{
        {Projection::ortho, "ortho"},
        {Projection::perspective, "perspective"},
    }};
};

struct Vec3 {
    double x = 0, y = 0, z = 0;
};

struct Light {
    Vec3 vector{-0.4, 0.5, 1.0};  ///< direction toward the light, or its position (point)
    Vec3 color{1, 1, 1};          ///< linear RGB
    double intensity = 1.0;
};

struct ShadeScene {
    Geometry geometry = Geometry::plane;
    double tile_u = 1, tile_v = 1;
    int width = 0, height = 0;  ///< 0: the map's size (plane) or 512 x 512
    LightType light_type = LightType::directional;
    std::vector<Light> lights = std::vector<Light>(1);  ///< one default light
    Vec3 ambient{0.03, 0.03, 0.03};
    Vec3 view{0, 0, 1};  ///< direction toward the viewer (ortho), camera direction (perspective)
    Projection projection = Projection::ortho;
    double camera_distance = 3.0;  ///< perspective: camera at view * distance
    bool transparent_background = false;
    Vec3 background{0.02, 0.02, 0.02};  ///< linear RGB outside the object
    double kd = 0.7, ks = 0.25, shininess = 64.0;
};

struct ShadeOptions {
    ShadeMethod method = ShadeMethod::automatic;
    int lut_size = 4096;
    LutInterp lut_interp = LutInterp::linear;
    double tolerance_levels = 0.5;  ///< auto: max error vs reference, in 8-bit levels
    /// auto: the measurements to choose from, the CSV text `bumpkit bench
    /// --save` writes (the library reads no file: the caller passes the
    /// contents); empty uses the table measured for the built-in corpus
    /// (src/shade_auto_table.inc).
    std::string auto_table_csv;
    /// What auto_table_csv is called in errors and --explain (its file).
    std::string auto_table_name = "auto table";
    /// polar-table, normal-map input: the polar codes it is stored at (b8 or b10).
    PolarBits table_bits = PolarBits::b10;
    /// polar-table on 12/16-bit and float maps: grid nodes per angle axis
    /// (16..4096); 0 chooses from the shininess (256..2048).
    int table_axis = 0;
    Execution exec;
};

/// What shading reads. Exactly one of normals and polar is set. Normals are
/// 3 channels in the Y-up frame (decode_normals); maps of any size.
struct ShadeInputs {
    const Image* normals = nullptr;
    const PolarMap* polar = nullptr;
    const Image* albedo = nullptr;  ///< linear RGB (3+ channels), optional
    const Image* gloss = nullptr;   ///< first channel scales ks, optional
};

/// Per-pixel operation counts of a method in a plan (per light, for the
/// terms the plan computes), next to the paper's 6 mul + 3 add + 6 lookups.
struct OpCounts {
    int mul = 0, add = 0, lookups = 0, sqrt = 0, div = 0, trig = 0;
};

/// What a scene needs, decided once per image.
struct ShadePlan {
    ShadeMethod method = ShadeMethod::tbn;  ///< resolved, never automatic
    std::string why;                        ///< how auto chose, or "requested"
    int lut_size = 4096;                    ///< polar-lut: the table used
    LutInterp lut_interp = LutInterp::linear;
    PolarBits polar_bits =
        PolarBits::b16;            ///< polar methods: angle bits a normal-map input is stored at
    bool identity_frame = true;    ///< plane: no tangent transform at all
    bool light_per_pixel = false;  ///< point lights
    bool view_per_pixel = false;   ///< perspective
    bool specular = true;          ///< ks > 0
    bool polar_input = false;      ///< the input is a polar map
    int width = 0, height = 0;     ///< output size
    int lights = 1;
    OpCounts ops;  ///< per pixel and light, of the chosen method

    // polar-table
    int table_axis = 0;               ///< entries per angle axis (2^bits exact, or grid nodes)
    bool table_interpolated = false;  ///< bilinear 2D table (12/16-bit and float maps)
    /// Interpolated table: bound of its error against `reference` on the same
    /// map, in levels of linear x255 (0 for the exact table: float rounding).
    double table_bound_levels = 0;
    /// Normal-map input: first-order bound of the error the conversion to
    /// table_bits polar codes brings, in levels of linear x255.
    double storage_bound_levels = 0;

    /// The plan as text (--explain): per image, per pixel, the op counts.
    std::string explain() const;
};

/// A scene made ready to render: the plan decided, the map converted to what
/// the method reads, the geometry buffer and the sin/cos table built. Render
/// it as often as needed (the benchmark times render() alone). The inputs
/// passed to prepare_shade must outlive it.
class PreparedShade {
public:
    const ShadePlan& plan() const noexcept;
    /// Renders into `out` (linear RGB, or RGBA with a transparent background).
    Status render(Image& out) const;
    /// Renders display samples: render()'s linear result converted from the
    /// config's scene_linear space to `colorspace` and stored as `type` (u8
    /// or u16), the very bytes ColorConfig::convert_to_buffer gives for it.
    /// polar-table without albedo and gloss converts each used table entry
    /// once and writes the pixels straight from the table (no float image,
    /// no per-pixel conversion); every other case renders, then converts.
    Status render_display(const ColorConfig& color, const std::string& colorspace, PixelType type,
                          PixelBuffer& out) const;
    /// True when render_display writes straight from the table.
    bool display_from_table() const noexcept;

private:
    friend Result<PreparedShade> prepare_shade(const ShadeInputs&, const ShadeScene&,
                                               const ShadeOptions&);
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

Result<PreparedShade> prepare_shade(const ShadeInputs& inputs, const ShadeScene& scene,
                                    const ShadeOptions& options);

/// Validates the scene and decides the plan (no pixels touched).
Result<ShadePlan> plan_shade(const ShadeInputs& inputs, const ShadeScene& scene,
                             const ShadeOptions& options);

/// Renders: `out` becomes width x height, linear RGB (or RGBA with a
/// transparent background). Never NaN or Inf.
Status shade(const ShadeInputs& inputs, const ShadeScene& scene, const ShadeOptions& options,
             Image& out, ShadePlan* plan = nullptr);

/// Op counts of any method in a plan's situation (for bench and --explain).
OpCounts shade_op_counts(ShadeMethod method, const ShadePlan& situation);

}  // namespace bumpkit
