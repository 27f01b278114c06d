// bumpkit: converting normal maps between stored encodings (three-channel
// RGB, two-channel RG with Z rebuilt by the reader, octahedral), Y
// conventions, Z ranges, depths and channel orders. Polar maps are made by
// polar.hpp; `bumpkit convert --to polar` calls it.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "bumpkit/conventions.hpp"
#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/normal_codec.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// How a unit normal is stored in a texel's channels.
enum class NormalEncoding {
    rgb,         ///< X, Y, Z in R, G, B
    rg,          ///< X, Y in R, G; the reader rebuilds z = sqrt(1 - x^2 - y^2) (Z >= 0 only)
    octahedral,  ///< (u, v) of the octahedral map in R, G (Cigolle et al. 2014); the full sphere
};

template <>
struct EnumNames<NormalEncoding> {
    static constexpr std::array<std::pair<NormalEncoding, std::string_view>, 3> table{{
        {NormalEncoding::rgb, "rgb"},
        {NormalEncoding::rg, "rg"},
        {NormalEncoding::octahedral, "octahedral"},
    }};
};

/// How Z maps to a stored unorm value (8/16-bit). Float storage is always
/// signed, and Z is stored as it is.
enum class ZRange {
    full,      ///< code = (z * 0.5 + 0.5) * max, as X and Y: the common encoding
    positive,  ///< code = z * max: twice the Z precision, hemisphere only (Z < 0 stored as 0)
};

template <>
struct EnumNames<ZRange> {
    static constexpr std::array<std::pair<ZRange, std::string_view>, 2> table{{
        {ZRange::full, "full"},
        {ZRange::positive, "positive"},
    }};
};

/// A channel order: output channel k takes source channel `source[k]`
/// (0..3), or a constant (kZero, kOne: 0 and the type's maximum).
struct Swizzle {
    static constexpr int kZero = -1, kOne = -2;
    std::array<int, 4> source{0, 1, 2, 3};
    int channels = 0;  ///< 1..4; 0 means "keep the channels as they are"
    bool identity() const noexcept { return channels == 0; }
};

/// Parses 1-4 letters of r, g, b, a (or x, y, z, w), 0 and 1, e.g. "rgb",
/// "agb1", "1g0r". Empty text is the identity.
std::optional<Swizzle> parse_swizzle(std::string_view text);
std::string to_string(const Swizzle& s);

/// How a normal map is stored: everything needed to decode it.
struct NormalLayout {
    NormalEncoding encoding = NormalEncoding::rgb;
    ZRange z_range = ZRange::full;
    YConvention y = YConvention::up;
    Swizzle swizzle;  ///< applied to the stored channels before decoding
};

/// Decodes stored samples (as read_image returns them: integer types as
/// code / max) into signed normals, 3 channels, Y-up frame, not normalized
/// (for rgb; rg and octahedral give unit vectors). Z rebuilt from two
/// channels is clamped, never NaN. Too few channels is an input error. Rows
/// in parallel (`exec`), the same bits for every setting.
Status decode_layout(ConstImageView stored, PixelType type, const NormalLayout& layout, Image& out,
                     const Execution& exec = {});

struct ConvertOptions {
    NormalLayout to;  ///< output encoding, Z range, Y convention, swizzle
    PixelType type = PixelType::u16;
    bool normalize = true;   ///< renormalize (rgb only may keep lengths; others always unit)
    bool keep_alpha = true;  ///< copy `alpha` to a fourth channel (rgb) or third (rg, octahedral)
    Execution exec;          ///< threads: the same bytes and report for every setting
};

struct ConvertReport {
    long texels = 0;
    long renormalized = 0;   ///< length differed from 1 by more than 1e-3
    long zero = 0;           ///< zero length, stored as +Z
    long nonfinite = 0;      ///< NaN or Inf, stored as +Z
    long below_horizon = 0;  ///< Z < 0 where the encoding keeps only Z >= 0 (rg, positive)
    AngularError error;      ///< stored result decoded back vs the unit input
};

/// Encodes signed normals (3 channels, Y-up frame, any length) in the
/// layout `options.to`, with `alpha` (1 channel, same size, or empty) kept
/// when asked. The report counts what was fixed and measures the storage
/// error. Computed per texel in double precision (rows in parallel); the
/// storage error is angular_error's, held to its reference.
Result<PixelBuffer> convert_normals(ConstImageView normals, ConstImageView alpha,
                                    const ConvertOptions& options, ConvertReport* report);

}  // namespace bumpkit
