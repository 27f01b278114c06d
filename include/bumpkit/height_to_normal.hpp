// bumpkit: height map -> tangent-space normal map.
//
// Formula. With h the height channel in [0, 1] (8/16-bit codes divided by
// their maximum; float data as is), g_x, g_y the kernel's slope estimates in
// height units per texel (x to the right, y down the rows), and the gain
//
//     k = strength * width            (strength: height range / texture width)
//     k = texel_strength              (when set: gain per texel, as other tools)
//
// the normal is  n = normalize(-k * g_x, s * k * g_y, 1)  with s = +1 for
// YConvention::up (OpenGL, +Y toward the top) and s = -1 for down (DirectX).
// The normal leans away from uphill: a height rising to the right tilts it
// toward -X, a height rising toward the top row toward -Y (up convention).
//
// Every kernel is normalized to slope units: on a linear ramp h = a*x + b*y
// (per texel) every kernel returns exactly (g_x, g_y) = (a, b), so one
// strength gives the same normals whichever kernel is picked.
//
// Resolution independence: strength is the height range divided by the width
// the texture covers, so a 2x downsampled height map gives the same normals
// up to filtering. Non-square maps use square texels (the width sets k).
//
// Thread safety: all functions are reentrant; outputs are identical for every
// Execution setting (thread count, SIMD on or off).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "bumpkit/conventions.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// Gradient estimators. Each is separable: a smoothing filter across the
/// derivative direction and a derivative filter along it.
enum class GradientKernel {
    central,     ///< [-1 0 1]/2, no smoothing (sharpest, noisiest)
    sobel,       ///< 3x3: smooth [1 2 1]/4, derivative [-1 0 1]/2
    scharr,      ///< 3x3: smooth [3 10 3]/16, derivative [-1 0 1]/2 (most isotropic)
    prewitt,     ///< 3x3: smooth [1 1 1]/3, derivative [-1 0 1]/2
    sobel5,      ///< 5x5: smooth [1 4 6 4 1]/16, derivative [-1 -2 0 2 1]/8
    multiscale,  ///< Sobel 3, 5, 7, 9 blended 8:4:2:1 (weights 8/15, 4/15, 2/15, 1/15)
};

/// How samples outside the image are read.
enum class EdgeMode {
    wrap,    ///< periodic (tiling textures): x = -1 reads x = w - 1
    clamp,   ///< repeat the edge texel
    mirror,  ///< mirrored repeat (GL_MIRRORED_REPEAT): x = -1 reads x = 0
};

/// The edge mode of each axis: x (columns: the left and right borders) and
/// y (rows: the top and bottom borders), e.g. wrap across and clamp at the
/// poles for a latitude-longitude map. One mode converts to both
/// (`options.edge = EdgeMode::clamp`). Text form (parse_edge_modes,
/// to_string): "clamp" for both, or "wrap,clamp" (x, then y).
struct EdgeModes {
    EdgeMode x = EdgeMode::wrap;
    EdgeMode y = EdgeMode::wrap;
    constexpr EdgeModes() noexcept = default;
    constexpr EdgeModes(EdgeMode both) noexcept : x(both), y(both) {}  // NOLINT: implicit
    constexpr EdgeModes(EdgeMode along_x, EdgeMode along_y) noexcept : x(along_x), y(along_y) {}
    constexpr bool uniform() const noexcept { return x == y; }
    friend constexpr bool operator==(const EdgeModes&, const EdgeModes&) = default;
};

/// Which channel of the input holds the height.
enum class HeightChannel {
    r,
    g,
    b,
    a,
    luma,  ///< Rec.709 weights 0.2126 R + 0.7152 G + 0.0722 B of the stored values
    avg,   ///< (R + G + B) / 3
};

template <>
struct EnumNames<GradientKernel> {
    static constexpr std::array<std::pair<GradientKernel, std::string_view>, 6> table{{
        {GradientKernel::central, "central"},
        {GradientKernel::sobel, "sobel"},
        {GradientKernel::scharr, "scharr"},
        {GradientKernel::prewitt, "prewitt"},
        {GradientKernel::sobel5, "sobel5"},
        {GradientKernel::multiscale, "multiscale"},
    }};
};

template <>
struct EnumNames<EdgeMode> {
    static constexpr std::array<std::pair<EdgeMode, std::string_view>, 3> table{{
        {EdgeMode::wrap, "wrap"},
        {EdgeMode::clamp, "clamp"},
        {EdgeMode::mirror, "mirror"},
    }};
};

/// "wrap" or "wrap,clamp" (x, then y) into EdgeModes; nullopt otherwise.
constexpr std::optional<EdgeModes> parse_edge_modes(std::string_view text) {
    const std::size_t comma = text.find(',');
    if (comma == std::string_view::npos) {
        const auto both = parse_enum<EdgeMode>(text);
        if (!both) return std::nullopt;
        return EdgeModes(*both);
    }
    const auto x = parse_enum<EdgeMode>(text.substr(0, comma));
    const auto y = parse_enum<EdgeMode>(text.substr(comma + 1));
    if (!x || !y) return std::nullopt;
    return EdgeModes(*x, *y);
}

/// The text form parse_edge_modes reads: one name when both axes agree.
inline std::string to_string(const EdgeModes& e) {
    if (e.uniform()) return std::string(to_string(e.x));
    return std::string(to_string(e.x)) + "," + std::string(to_string(e.y));
}

template <>
struct EnumNames<HeightChannel> {
    static constexpr std::array<std::pair<HeightChannel, std::string_view>, 6> table{{
        {HeightChannel::r, "r"},
        {HeightChannel::g, "g"},
        {HeightChannel::b, "b"},
        {HeightChannel::a, "a"},
        {HeightChannel::luma, "luma"},
        {HeightChannel::avg, "avg"},
    }};
};

/// Default strength: height range / texture width. 1/32: a texture 1 m wide
/// whose heights 0..1 span 31 mm. Calibrated on the Cube 2 wooden planks,
/// whose artist normal map ships with its height map: the mean angle to the
/// artist's normals is 10.4 deg at 1/64, 9.7 at 1/32, 9.3 at 1/16, 10.2 at 1/8
/// (the artist's map has grain the height map lacks, so no strength gets 0).
inline constexpr double kDefaultStrength = 1.0 / 32.0;
/// Strength limits accepted by the CLI (a bound catches typos like 1e6).
inline constexpr double kMaxStrength = 1000.0;

struct HeightToNormalOptions {
    GradientKernel kernel = GradientKernel::sobel;
    double strength = kDefaultStrength;    ///< height range / texture width (>= 0)
    std::optional<double> texel_strength;  ///< gain per texel; overrides strength
    EdgeModes edge = EdgeMode::wrap;       ///< per axis (x, y)
    YConvention y = YConvention::up;
    /// Height channel. For 1- and 2-channel (grey, grey+alpha) inputs r, g, b,
    /// luma and avg all read the grey channel.
    HeightChannel channel = HeightChannel::luma;
    bool invert = false;  ///< use 1 - h (heights as depths)
    bool keep_alpha =
        false;  ///< copy the input alpha to output channel 3 (data, not premultiplied)
    /// Non-finite heights are an error unless this is set; then they read as it.
    std::optional<float> nan_as;
    Execution exec;
};

/// The options as "key=value" pairs separated by spaces, in a fixed order and
/// with round-trip number formatting (provenance metadata, cache keys).
/// Execution settings are left out: they never change the result.
std::string describe(const HeightToNormalOptions& options);

/// The gain k of the formula above for an image `width` texels wide.
double texel_gain(const HeightToNormalOptions& options, int width) noexcept;

/// Checks options against the input: non-empty image, the height channel
/// exists, alpha exists when keep_alpha, strength in [0, kMaxStrength],
/// nan_as finite. (Non-finite heights are found by the conversion itself: it
/// fails with ErrorCode::input naming the first one, unless nan_as is set.)
Status validate_height_input(ConstImageView height, const HeightToNormalOptions& options);

/// Float normals: `out` becomes width x height x (3 or 4 with keep_alpha),
/// signed components, unit length.
Status height_to_normal(ConstImageView height, const HeightToNormalOptions& options, Image& out);

/// Normals encoded for storage: unorm codes (conventions.hpp) for u8/u16,
/// signed floats for f16/f32. Alpha (keep_alpha) is stored as round(a * max).
/// This is the fused fast path: heights in, stored codes out, one pass.
Status height_to_normal_encoded(ConstImageView height, const HeightToNormalOptions& options,
                                PixelType type, PixelBuffer& out);

/// float64 reference of the same formula with direct (unseparated, untiled)
/// evaluation of every tap: normals as x, y, z doubles per texel, row-major.
/// The yardstick the fast paths are tested against; slow by design.
Status height_to_normal_reference(ConstImageView height, const HeightToNormalOptions& options,
                                  std::vector<double>& normals_xyz);

}  // namespace bumpkit
