// bumpkit: checking a normal map: what kind of map it is, which texels are
// bad, and which Y convention it was made in.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bumpkit/conventions.hpp"
#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/normal_codec.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// What a file holds, as far as its samples tell.
enum class MapKind {
    unit_normals,  ///< 3+ channels, vectors of unit length (within the storage's precision)
    unnormalized,  ///< 3+ channels, vectors of other lengths (a median outside 0.9 .. 1.1,
                   ///< or more than 1% of the texels non-unit)
    two_channel,   ///< X and Y only (2 channels, or DXT5nm: X in alpha): Z is rebuilt
    height_map,  ///< one channel, or grey (3+ channels within 4/255 on 95% of texels): a height map
                 ///< given by mistake
};

template <>
struct EnumNames<MapKind> {
    static constexpr std::array<std::pair<MapKind, std::string_view>, 4> table{{
        {MapKind::unit_normals, "unit-normals"},
        {MapKind::unnormalized, "unnormalized"},
        {MapKind::two_channel, "two-channel"},
        {MapKind::height_map, "height-map"},
    }};
};

struct ValidateReport {
    MapKind kind = MapKind::unit_normals;
    long texels = 0;
    long zero = 0;              ///< length below 1e-6
    long nonfinite = 0;         ///< NaN or Inf in a component
    long negative_z = 0;        ///< Z < 0 (pointing into the surface)
    long non_unit = 0;          ///< | length - 1 | above unit_tolerance
    double unit_tolerance = 0;  ///< from the data's precision: 8-bit codes are 1/127.5 apart
    /// Bits of precision the samples really hold: 8 for a 16-bit file whose
    /// codes are all multiples of 257 (8-bit data scaled up) or of 256
    /// (shifted up); else the storage's (8, 16; 0 for float).
    int data_bits = 0;
    /// Where the components are: xyz, xy (2 channels) or dxt5nm (X in alpha).
    ChannelLayout layout = ChannelLayout::xyz;
    /// How float samples were read (detect_sample_range); unit_interval for codes.
    SampleRange encoding = SampleRange::unit_interval;
    double median_length = 0;
    /// The Y convention whose slope field is closer to curl-free: a map made
    /// from a height field is curl-free only under its own convention.
    YConvention y_guess = YConvention::up;
    /// 0 (cannot tell: both fit alike, e.g. a flat or a random map) .. 1
    /// (one fits exactly, the other not at all): 1 - min(R) / max(R) of the
    /// two curl residuals.
    double y_confidence = 0;
    double curl_up = 0, curl_down = 0;  ///< RMS curl of the slopes under each convention
    /// Per texel, 1 channel: 0 fine, else a bit set per finding (1 zero,
    /// 2 non-finite, 4 Z < 0, 8 non-unit).
    Image findings;

    long problems() const noexcept { return zero + nonfinite + negative_z + non_unit; }
};

/// Whether the samples (as read_image returns them, code / max) look like a
/// tangent-space normal map rather than a height map: 3+ channels, and on
/// at least 90% of up to 4096 evenly spread texels, 2v - 1 is a vector of
/// length 1 +- 0.1 with Z above 0.3, and the texel is not grey (R = G = B).
/// What from-height warns about.
bool looks_like_normal_map(ConstImageView samples) noexcept;

/// Validates the samples of a map as read_image returns them (integer types
/// as code / max) with their stored type.
/// Rows in parallel (`exec`); the report is the same for every setting.
Result<ValidateReport> validate_normal_map(ConstImageView samples, PixelType type,
                                           const Execution& exec = {});

/// The Y confidence from which a report's Y guess is stated (and an
/// expected convention can be met).
inline constexpr double kYConfident = 0.5;

/// What fails a strict check, one phrase each, in report order: a kind other
/// than unit-normals, the counts of bad texels (not for height maps), and
/// `expect_y` when the guess is not confidently that convention ("expected Y
/// down not found"). Empty: the map passes.
std::vector<std::string> strict_findings(const ValidateReport& report,
                                         std::optional<YConvention> expect_y = std::nullopt);

}  // namespace bumpkit
