// bumpkit: tangent-space normal map -> height map (the inverse of
// height_to_normal.hpp), by a least-squares Poisson solve.
//
// Slopes. A normal n (Y-up frame, as decode_normals returns it) gives the
// slopes from-height's formula n = normalize(-k * g_x, k * g_y, 1) stands for:
//
//     p = -n_x / (k * n_z)      height units per texel, x to the right
//     q =  n_y / (k * n_z)      height units per texel, y down the rows
//
// with the same gain k as from-height (k = strength * width, or
// texel_strength), so to-height with from-height's defaults inverts it. Normals
// need not be unit length (the slopes are ratios); n_z is clamped to at least
// kMinNz * |n| (normals at or below the horizon give large but finite slopes);
// zero-length and non-finite normals read as flat (0, 0, 1).
//
// Least squares. Every pair of neighbouring texels a -> b (b to the right of
// or below a) is an edge whose target difference is the mean of the two
// slopes, e = (s(a) + s(b)) / 2. The heights minimize sum_e (h(b) - h(a) - e)^2:
// the normal equations are the 5-point Poisson equation  lap h = div s.
//   EdgeMode::wrap          the edges wrap around (periodic, tileable maps);
//                           solved exactly with a 2-D real FFT.
//   EdgeMode::clamp/mirror  no edges leave the image (Neumann boundary);
//                           solved exactly with a 2-D DCT-II / DCT-III pair.
//   per axis (wrap,clamp)   wrap edges across x only (or y only): periodic
//                           along that axis, Neumann along the other, solved
//                           exactly with FFTW's r2r transforms per dimension
//                           (R2HC/HC2R along the periodic one, REDFT10/01
//                           along the other).
// Heights are determined up to a constant; the solve returns mean zero before
// the range mapping below.
//
// Round trip. For a sinusoid along x or y of angular frequency w (radians per
// texel) from-height's kernels measure sin(w) of slope w, and the solve turns
// that back into cos^2(w / 2) of the amplitude: the shape is exact up to a
// scale of 0.990 at a 32-texel period (1 at low frequencies, 0 at Nyquist,
// which from-height's kernels cannot see).
//
// Residual. rms over all edges of (h(b) - h(a) - e), in height units per
// texel: 0 for an integrable (curl-free) input, large for one that no height
// field explains. `residual_relative` divides it by the rms of e.
//
// Thread safety: reentrant (FFTW planning is serialized internally). The
// solve is single-threaded and deterministic: the same input gives
// byte-identical heights for every Execution setting.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bumpkit/enum_names.hpp"
#include "bumpkit/height_to_normal.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// How the solved heights are mapped to the output.
enum class HeightRange {
    normalize,  ///< minimum -> 0, maximum -> 1 (a flat result is 0 everywhere)
    raw,        ///< from-height's height units (0..1 = its full range), minimum -> 0
};

template <>
struct EnumNames<HeightRange> {
    static constexpr std::array<std::pair<HeightRange, std::string_view>, 2> table{{
        {HeightRange::normalize, "normalize"},
        {HeightRange::raw, "raw"},
    }};
};

/// Smallest n_z / |n| the slopes are computed with (|slope| <= 1 / (k * kMinNz)).
inline constexpr double kMinNz = 1e-3;

struct NormalToHeightOptions {
    double strength = kDefaultStrength;    ///< as from-height: height range / width (> 0)
    std::optional<double> texel_strength;  ///< gain per texel; overrides strength (> 0)
    EdgeModes edge = EdgeMode::wrap;  ///< per axis (x, y): wrap periodic; clamp, mirror Neumann
    HeightRange range = HeightRange::normalize;
};

struct NormalToHeightReport {
    std::string solver;       ///< "fft-periodic", "dct-neumann", "fft-x-dct-y" or "dct-x-fft-y"
    double residual_rms = 0;  ///< height units per texel (see above)
    double residual_relative = 0;  ///< residual_rms / rms of the edge slopes (0 if flat)
    double raw_range = 0;          ///< max - min of the solved heights, height units
    long clamped_nz = 0;           ///< texels whose n_z was raised to kMinNz
    long flat_fallback = 0;        ///< zero-length or non-finite normals read as flat
};

/// The gain k for an image `width` texels wide (texel_strength, or strength * width).
double to_height_gain(const NormalToHeightOptions& options, int width) noexcept;

/// "strength=... edge=... range=..." in a fixed order (provenance metadata).
std::string describe(const NormalToHeightOptions& options);

/// Heights from signed normals (3+ channels, Y-up frame; channels beyond 3
/// are ignored): `out` becomes width x height x 1 float. Usage error for a
/// gain that is not finite and > 0, input error for an empty image.
Status normals_to_height(ConstImageView normals, const NormalToHeightOptions& options, Image& out,
                         NormalToHeightReport* report = nullptr);

/// float64 reference: the same least-squares system solved by conjugate
/// gradients to a relative residual of 1e-13, heights with mean zero
/// (before any range mapping), row-major. Slow by design (small images).
Status normals_to_height_reference(ConstImageView normals, const NormalToHeightOptions& options,
                                   std::vector<double>& heights);

}  // namespace bumpkit
