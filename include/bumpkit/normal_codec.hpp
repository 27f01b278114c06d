// bumpkit: decoding stored normal maps into signed vectors, and the
// octahedral encoding (for comparisons and conversions).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <utility>

#include "bumpkit/conventions.hpp"
#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// Where a stored normal map keeps its components.
enum class ChannelLayout {
    automatic,  ///< detect_normal_layout decides (decoding options only)
    xyz,        ///< R, G, B = X, Y, Z (3+ channels)
    xy,         ///< R, G = X, Y (2 channels, BC5): Z rebuilt
    dxt5nm,     ///< G = Y, A = X (4 channels, BC3n / DXT5nm; R and B constant): Z rebuilt
};

template <>
struct EnumNames<ChannelLayout> {
    static constexpr std::array<std::pair<ChannelLayout, std::string_view>, 4> table{{
        {ChannelLayout::automatic, "auto"},
        {ChannelLayout::xyz, "xyz"},
        {ChannelLayout::xy, "xy"},
        {ChannelLayout::dxt5nm, "dxt5nm"},
    }};
};

/// How a float map stores its components (integer maps are always codes:
/// code / max * 2 - 1).
enum class SampleRange {
    automatic,      ///< detect_sample_range decides
    signed_values,  ///< float samples are the components, in [-1, 1]
    unit_interval,  ///< float samples are v = n * 0.5 + 0.5, in [0, 1] (what oiiotool makes of a
                    ///< PNG, and many bakers write)
};
template <>
struct EnumNames<SampleRange> {
    static constexpr std::array<std::pair<SampleRange, std::string_view>, 3> table{{
        {SampleRange::automatic, "auto"},
        {SampleRange::signed_values, "signed"},
        {SampleRange::unit_interval, "unsigned"},
    }};
};

struct NormalDecodeOptions {
    /// Convention the map was made in; decoding returns the Y-up frame
    /// (YConvention::down negates the green component).
    YConvention y = YConvention::up;
    /// Rebuild Z from X and Y (R, G) even when the map has a third channel
    /// (a BC5 map decoded to RGB with a blue of 0). Two-channel maps and
    /// DXT5nm maps (detect_normal_layout) always rebuild it:
    /// z = sqrt(max(0, 1 - x^2 - y^2)), never NaN.
    bool reconstruct_z = false;
    /// automatic: detect_normal_layout on the samples decoded (callers that
    /// decode a map row by row detect once on the whole map and set it).
    ChannelLayout layout = ChannelLayout::automatic;
    /// Float maps only (integer codes are unsigned whatever this says).
    SampleRange encoding = SampleRange::automatic;
};

/// What decode_normals read a map as.
struct DecodedAs {
    ChannelLayout layout = ChannelLayout::xyz;
    SampleRange encoding = SampleRange::signed_values;  ///< unit_interval for integer maps
};

/// The encoding of stored samples: unit_interval for integer types; for
/// float types with 3+ channels, unit_interval when every sampled component
/// (1024 texels) lies in [0, 1] and the median length of 2v - 1 is closer to
/// 1 than that of v (a float map stored 0..1 has v around (0.5, 0.5, 1),
/// length 1.22; a flat signed map (0, 0, 1) stays signed); else signed.
SampleRange detect_sample_range(ConstImageView stored, PixelType stored_type) noexcept;

/// The layout of stored samples (code / max, as read_image returns them):
/// 2 channels: xy; 4 channels whose R and B are constant (within 2 codes of
/// 8 bits on 1024 sampled texels) while alpha varies, and whose (A, G) as
/// (X, Y) lie within the unit disc (x^2 + y^2 <= 1.05 on 99%) while (R, G, B)
/// are not unit vectors: dxt5nm; else xyz. 1 channel is xyz too (refused by
/// decode_normals: a height map).
ChannelLayout detect_normal_layout(ConstImageView stored, PixelType stored_type) noexcept;

/// Signed components of a normal map read from a file: integer types decode
/// as v * 2 - 1 (v = code / max, what read_image returns), float types are
/// already signed. `out` gets 3 channels in the Y-up frame, not normalized
/// (non-unit, zero and non-finite texels are kept as they are). Channels
/// beyond the third (alpha) are ignored.
/// `decoded_as`, when given, gets the layout and encoding decoded (xy for
/// reconstruct_z on an xyz map).
Status decode_normals(ConstImageView stored, PixelType stored_type,
                      const NormalDecodeOptions& options, Image& out, const Execution& exec = {},
                      DecodedAs* decoded_as = nullptr);

/// Encodes signed normals (3 channels, Y-up frame) for storage in the
/// convention `y`: unorm codes round((n * 0.5 + 0.5) * max) for u8/u16,
/// signed floats for f16/f32. Non-finite components store as 0.
/// Rows in parallel (`exec`); the same bytes for every setting and as
/// encode_normals_reference.
PixelBuffer encode_normals(ConstImageView normals, PixelType type, YConvention y,
                           const Execution& exec = {});
/// Serial float64 reference of encode_normals (encode_unorm_reference per
/// sample), for tests.
PixelBuffer encode_normals_reference(ConstImageView normals, PixelType type, YConvention y);

/// Angle statistics between two normal images of the same size (3+
/// channels, any length), over texels where both are finite and non-zero.
struct AngularError {
    double max_deg = 0, mean_deg = 0, rms_deg = 0, p99_deg = 0;
    long texels = 0;   ///< texels compared
    long skipped = 0;  ///< zero or non-finite in either image
};
/// Rows in parallel (`exec`), the same result for every setting; held to
/// angular_error_reference (serial, libm atan2, one double sum) within
/// 1e-9 degrees and 1e-12 relative (tests/unit/test_pipeline_fast.cpp).
AngularError angular_error(ConstImageView a, ConstImageView b, const Execution& exec = {});
AngularError angular_error_reference(ConstImageView a, ConstImageView b);

/// Octahedral encoding of a unit vector into (u, v) in [-1, 1]^2 and back
/// (Cigolle et al. 2014, "A Survey of Efficient Representations for
/// Independent Unit Vectors"). decode returns a unit vector.
void octahedral_encode(const double n[3], double& u, double& v) noexcept;
void octahedral_decode(double u, double v, double n[3]) noexcept;

/// What clamp_to_storable changed, in texels (a texel counts once however
/// many of its samples changed).
struct StoreClamp {
    std::uint64_t clamped = 0;  ///< a sample beyond the type's largest finite value (or +-Inf)
    std::uint64_t nan = 0;      ///< a NaN sample, stored as 0
    bool any() const noexcept { return clamped > 0 || nan > 0; }
};

/// Makes a float buffer (f16 or f32) safe to store: samples beyond the type's
/// largest finite value (65504 for half, FLT_MAX for float) and +-Inf are
/// clamped to +-that value, NaN becomes 0, so no Inf or NaN reaches a file
/// (half conversion would round anything from 65520 up to Inf). Integer
/// buffers are left as they are (their codes are finite by construction).
/// Every stage calls this on a float buffer before writing it.
StoreClamp clamp_to_storable(PixelBuffer& pixels) noexcept;

/// The largest finite value of a float pixel type (65504 for f16, FLT_MAX
/// for f32; 0 for integer types).
float largest_finite(PixelType type) noexcept;

}  // namespace bumpkit
