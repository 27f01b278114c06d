// bumpkit: normal-aware MIP chains, with the length the averaging loses.
//
// Method. The input normals are made unit length (zero or non-finite texels
// become +Z and are counted). Every level is a filtered downsample of the
// previous level's *unnormalized* average vectors Na, component by component
// (averaging vectors is linear, so the separable filter is exact), so for
// the box filter Na at level k is the plain average of the 2^k x 2^k unit
// normals it covers. The stored normal of a level is Na / |Na| (+Z where
// |Na| = 0); |Na| itself, clamped to [0, 1], is the lost length.
//
// Level sizes: floor convention, next = max(1, floor(n / 2)) per axis, down
// to 1x1 (levels = 1 + floor(log2(max(w, h)))). Non-power-of-two sizes need
// no resampling: both filters are built for any ratio src / dst.
// - box: each destination texel averages the source interval it covers,
//   weighted by overlap (even sizes: the 2x2 average; 5 -> 2: weights
//   1, 1, 0.5 over 2.5 texels).
// - kaiser: a Kaiser-windowed sinc (as NVTT's KaiserFilter), radius `width`
//   destination texels, sinc(pi * t) * I0(alpha * sqrt(1 - (t / width)^2)) /
//   I0(alpha) at t = distance in destination texels, sampled at the source
//   texel centres and normalized to sum 1 (defaults width 3, alpha 4).
// Edges (the same names as from-height's --edge): wrap (tiling textures),
// clamp, mirror. The box filter on even sizes never reads outside.
//
// Toksvig (M. Toksvig, "Mipmapping Normal Maps", Journal of Graphics Tools
// 10(3), 2005): with |Na| the average normal's length and s the base
// Blinn-Phong specular power, the Toksvig factor is
//     ft = |Na| / (|Na| + s (1 - |Na|))
// and the shininess to shade the level with is ft * s. ft = 1 where the
// normals agree, smaller where they spread. The matching variance of a
// normal distribution is sigma^2 = (1 - |Na|) / |Na|.
//
// Determinism: outputs are identical for every thread count. The float32
// path (mip_chain) is held to the float64 reference (mip_chain_reference)
// by the tests: 1e-5 in |Na| and 1e-3 degrees in direction.
#pragma once

#include <array>
#include <string_view>
#include <utility>
#include <vector>

#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/height_to_normal.hpp"  // EdgeMode
#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// The downsampling filter of a MIP chain.
enum class MipFilter {
    box,     ///< area average (2x2 on even sizes)
    kaiser,  ///< Kaiser-windowed sinc (sharper, slight ringing)
};

template <>
struct EnumNames<MipFilter> {
    static constexpr std::array<std::pair<MipFilter, std::string_view>, 2> table{{
        {MipFilter::box, "box"},
        {MipFilter::kaiser, "kaiser"},
    }};
};

/// Default Kaiser radius in destination texels and window parameter (NVTT's).
inline constexpr double kKaiserWidth = 3.0;
inline constexpr double kKaiserAlpha = 4.0;
/// Default base specular power of the Toksvig factor.
inline constexpr double kDefaultShininess = 32.0;

struct MipOptions {
    MipFilter filter = MipFilter::box;
    EdgeModes edge = EdgeMode::wrap;  ///< per axis (x, y)
    /// Levels to make, the input included; 0 = the full chain down to 1x1.
    /// Larger than the full chain is an error.
    int levels = 0;
    double kaiser_width = kKaiserWidth;  ///< > 0, at most 8
    double kaiser_alpha = kKaiserAlpha;  ///< >= 0
    Execution exec;
};

/// One level of a chain.
struct MipLevel {
    Image normals;  ///< 3 channels, unit length, Y-up (+Z where |Na| = 0)
    Image length;   ///< 1 channel: |Na| clamped to [0, 1] (1 at level 0)
    double mean_length = 1, min_length = 1;
};

struct MipChain {
    std::vector<MipLevel> levels;  ///< level 0 is the (normalized) input
    long replaced = 0;             ///< zero or non-finite input texels made +Z
};

/// Number of levels of the full chain of a width x height image.
int mip_level_count(int width, int height) noexcept;
/// Size of level `level` (floor convention): max(1, size >> level).
int mip_level_size(int size, int level) noexcept;

/// One tap of a separable filter: source index (edges resolved) and weight.
struct MipTap {
    int index = 0;
    double weight = 0;
    friend bool operator==(const MipTap&, const MipTap&) = default;
};
/// The taps of destination texel `dst` when `src` texels shrink to `dst`
/// (weights sum to 1; a source index appears once). For tests and tools.
std::vector<MipTap> mip_taps(MipFilter filter, EdgeMode edge, int src, int dst, int index,
                             double kaiser_width = kKaiserWidth,
                             double kaiser_alpha = kKaiserAlpha);

/// Checks options against a width x height input (usage errors).
Status validate_mip_options(const MipOptions& options, int width, int height);

/// The chain of `normals` (3+ channels, signed, Y-up; channels past the
/// third are ignored). Fast float32 path.
Status mip_chain(ConstImageView normals, const MipOptions& options, MipChain& out);

/// The same in float64, one texel at a time (the reference of the tests).
Status mip_chain_reference(ConstImageView normals, const MipOptions& options, MipChain& out);

/// The MIP chain of any image, channel by channel, with the same filters,
/// edges and level sizes and without normalization (height maps of BC4 and
/// r8/r16 textures). Level 0 is a copy of `image`; non-finite samples are an
/// input error. Sums in float64, stored as float; any thread count gives the
/// same result.
Status mip_chain_linear(ConstImageView image, const MipOptions& options, std::vector<Image>& out);

/// The Toksvig factor ft = len / (len + s (1 - len)) (see above); len is
/// clamped to [0, 1]; 0 where len = 0.
double toksvig_factor(double length, double shininess) noexcept;

/// A 1-channel image of toksvig_factor over a level's lengths.
Image toksvig_map(ConstImageView length, double shininess);

}  // namespace bumpkit
