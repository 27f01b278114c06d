// Private: shared pieces of the shading family (plan, geometry, kernels).
#pragma once

#include "bumpkit/allocator.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "bumpkit/shade.hpp"

namespace bumpkit::detail {

/// One output pixel's surface point, in double precision (shared by every
/// method, so all of them read the same texel).
struct SurfacePoint {
    bool covered = false;
    double p[3] = {0, 0, 0};  ///< world position
    double a = 0, b = 0;      ///< polar angles of the geometric normal (frame)
    int texel = -1;           ///< index into the map grid (y * w + x)
};

/// Everything fixed per image: sizes, unit light/view vectors, constants.
struct ShadeSetup {
    ShadeScene scene;
    ShadePlan plan;
    int map_w = 0, map_h = 0;
    std::vector<Vec3> light_dirs;  ///< unit directions (directional) or positions (point)
    Vec3 view_dir;                 ///< unit
    double aspect = 1;             ///< width / height of the output
};

/// The surface point under output pixel (x, y).
SurfacePoint surface_at(const ShadeSetup& s, int x, int y) noexcept;

/// Unit vector of v, or `fallback` when v is zero or not finite.
inline Vec3 normalized(Vec3 v, Vec3 fallback) noexcept {
    const double l = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    if (!(l > 1e-300) || !std::isfinite(l)) return fallback;
    return {v.x / l, v.y / l, v.z / l};
}

/// Float geometry per output pixel for the fast methods (built once per
/// image when the frame or position varies per pixel).
///
/// `direct`: the plane at the map's size, untiled: texel = pixel and the
/// frame is the identity, so only the positions are kept, per column
/// (col_px) and per row (row_py; z = 0). Otherwise every vector has one
/// entry per output pixel, but sin_a and cos_a, one per row (the sphere's
/// latitude and the cylinder's 0 depend on the row alone); the frame only
/// for a curved geometry (empty for the plane), the positions only when L
/// or V varies per pixel.
struct GeometryBuffer {
    int width = 0, height = 0;
    bool direct = false;
    std::vector<float> col_px, row_py;                              ///< direct only
    std::vector<std::int32_t, ImageAllocator<std::int32_t>> texel;  ///< -1 = background
    std::vector<float> sin_a, cos_a;                                ///< frame, per row
    std::vector<float, ImageAllocator<float>> sin_b, cos_b;         ///< frame, per pixel
    std::vector<float, ImageAllocator<float>> px, py, pz;           ///< world position
};
GeometryBuffer build_geometry(const ShadeSetup& s, int threads);

/// Per-texel normal data in the form each method reads.
struct MapData {
    int width = 0, height = 0;
    // Default-initialized storage (first touched by the parallel preparation).
    std::vector<float, ImageAllocator<float>> nx, ny, nz;  ///< tbn: unit normals
    /// tbn: the input map's interleaved RGB when every texel is unit length
    /// already (read in place; nx, ny, nz stay empty).
    const float* normals_in = nullptr;
    std::vector<float, ImageAllocator<float>> a, b;  ///< polar: angles in radians
    /// polar: interleaved (a, b) radians of a float polar map, read in place
    /// (a, b stay empty); owned_polar holds it when shade converted the map.
    const float* angles_in = nullptr;
    PolarMap owned_polar;
    std::vector<Turn, ImageAllocator<Turn>> turn_a, turn_b;  ///< polar-lut: angles as Turns
    std::vector<float> albedo_r, albedo_g, albedo_b;         ///< empty: albedo 1
    std::vector<float> gloss;                                ///< empty: gloss 1
};

/// Unit normals of a normal map's first three channels, planar (zero and
/// non-finite texels: +Z): detail::normalized's result rounded to float,
/// but for 3 channels where X / l lies within 1.5e-14 of a float rounding
/// edge (1 ulp).
void unit_normals(ConstImageView src, const Execution& exec, float* nx, float* ny, float* nz);

/// Runs the fast method the plan names into `out` (linear RGB[A]).
Status shade_fast(const ShadeSetup& s, const MapData& map, const GeometryBuffer* geometry,
                  const SinCosTable* table, const ShadeOptions& o, Image& out);

/// The float64 reference. Reads normals (or decodes the polar map with
/// exact trig) itself; takes albedo and gloss from `aux` (the same
/// resampled values the fast methods read).
Status shade_reference(const ShadeSetup& s, const ShadeInputs& in, const MapData& aux, Image& out);

/// `--method auto` (shade_auto.cpp): one configuration of the auto table as
/// the model sees it for a scene.
struct AutoCandidate {
    ShadeMethod method = ShadeMethod::tbn;
    int lut_size = 0;                      ///< polar-lut only
    LutInterp interp = LutInterp::linear;  ///< polar-lut only
    PolarBits bits = PolarBits::f32;       ///< polar methods: the angles' storage
    double ns = 0;                         ///< at the measured shininess nearest the scene's
    double unit_error = 0;  ///< the table's error bounded at the scene's shininess (levels)
    double predicted = 0;   ///< unit_error times the margin and the scene's weights (levels)
    double measured_min_n = 1e300, measured_max_n = 0;  ///< shininess range of its rows
};

/// The measured errors of `points` (shininess, error) bounded at shininess n:
/// min(running max at the first measured n_i >= n, min over n_i <= n of
/// running max * n / n_i).
double auto_error_at(std::vector<std::pair<double, double>> points, double n);

/// The scene's weights against the bench scenes' (sum of intensity times
/// colour over the lights, times max(kd * albedo / 0.7, ks * gloss / 0.25)).
double auto_scene_scale(const ShadeScene& s, const ShadeInputs& in);

/// The float32 rounding the model adds for `method`: 255 * 2.4e-7 * sum of
/// intensity times colour * (kd * albedo + ks * gloss * n), in 8-bit levels
/// (0 for a method that shades in float64).
double auto_rounding_levels(const ShadeScene& s, const ShadeInputs& in, double n,
                            ShadeMethod method);

/// Every configuration of the auto table (o.auto_table or the built-in one)
/// that applies to the plan's scene class and input, with its prediction.
/// `source_out`: "built-in" or the table's path.
Result<std::vector<AutoCandidate>> auto_candidates(const ShadePlan& p, const ShadeScene& s,
                                                   const ShadeInputs& in, const ShadeOptions& o,
                                                   std::string* source_out = nullptr);

/// "polar-lut K=4096 linear 16-bit", as BenchConfig::name() spells it.
std::string candidate_name(const AutoCandidate& c);

/// Resolves ShadeMethod::automatic in `p` (method, table, bits, why).
Status choose_automatic(ShadePlan& p, const ShadeOptions& o, const ShadeScene& s,
                        const ShadeInputs& in);

}  // namespace bumpkit::detail
