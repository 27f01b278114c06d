// bumpkit: polar maps, per-texel polar angles of a normal map.
//
// Angles (the Y-up frame of conventions.hpp):
//     a = atan2(Ny, hypot(Nx, Nz))   latitude in [-pi/2, pi/2]; not asin(Ny),
//                                    which float32 cannot resolve near +-Y and
//                                    which misreads non-unit normals
//     b = atan2(Nx, Nz)              longitude over the full circle; not the
//                                    paper's atan(Nx / Nz), which mirrors
//                                    every normal with Nz < 0
// so N = (cos a sin b, sin a, cos a cos b). Zero-length, NaN and Inf texels
// store the documented fallback +Z (a = b = 0) and are counted.
//
// Storage and index-to-angle mapping. Quantized angles are indices into a
// sin/cos table (lut.hpp) of T = 2^(bits+1) entries, step pi / 2^bits:
//     a:              code in [0, 2^bits), index = code - 2^(bits-1),
//                     angle = index * 2pi / T, so a in [-pi/2, pi/2 - step]
//     b, range 180:   the same mapping as a (normals with Nz < 0 cannot be
//                     stored: they are moved to the horizon and counted)
//     b, range 360:   code in [0, 2^bits), index = 2 * code, angle = code * 2pi / 2^bits
// Float storage keeps radians (EXR). The layout travels with the file as
// metadata (PolarLayout::metadata), so a polar map describes itself.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "bumpkit/conventions.hpp"
#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

enum class PolarBits { b8, b10, b12, b16, f32 };

template <>
struct EnumNames<PolarBits> {
    static constexpr std::array<std::pair<PolarBits, std::string_view>, 5> table{{
        {PolarBits::b8, "8"},
        {PolarBits::b10, "10"},
        {PolarBits::b12, "12"},
        {PolarBits::b16, "16"},
        {PolarBits::f32, "float"},
    }};
};

/// Range of the stored longitude b.
enum class BRange {
    half,       ///< b in [-90, 90) degrees: the Nz >= 0 hemisphere, twice the resolution
    full,       ///< b over the full circle: any normal
    automatic,  ///< half when no texel has Nz < 0, else full (the choice is reported)
};

template <>
struct EnumNames<BRange> {
    static constexpr std::array<std::pair<BRange, std::string_view>, 3> table{{
        {BRange::half, "180"},
        {BRange::full, "360"},
        {BRange::automatic, "auto"},
    }};
};

/// Everything needed to interpret a polar map's samples.
/// The metadata key every polar map carries (its format version, "1"); a
/// file with it is a polar map. The one spelling of it: the CLI and the
/// library both test for it through this name.
inline constexpr const char* kPolarVersionKey = "bumpkit:polar:version";

struct PolarLayout {
    PolarBits bits = PolarBits::b16;
    BRange b_range = BRange::half;           ///< half or full, never automatic
    YConvention source_y = YConvention::up;  ///< convention of the normal map it came from

    int code_bits() const noexcept;   ///< 8..16, 0 for float
    int table_size() const noexcept;  ///< T = 2^(bits+1), 0 for float
    /// Sample type the codes are stored as (u8, u16 or f32).
    PixelType storage() const noexcept;

    /// File metadata describing this layout (bumpkit:polar:* attributes).
    std::vector<std::pair<std::string, std::string>> metadata() const;
    /// Parses metadata written by metadata(); an error names what is missing
    /// or inconsistent.
    static Result<PolarLayout> from_metadata(
        const std::vector<std::pair<std::string, std::string>>& attributes);
};

/// A polar map in memory: 2 channels (a, b), each sample a code held
/// exactly as a float for quantized layouts, or radians for float.
struct PolarMap {
    PolarLayout layout;
    Image angles;
};

struct PolarOptions {
    PolarBits bits = PolarBits::b16;
    BRange b_range = BRange::automatic;
    YConvention source_y = YConvention::up;  ///< recorded in the layout
    Execution exec;
};

/// Storage error of a conversion: the angle between each (normalized) input
/// normal and the normal its stored angles decode to.
struct PolarReport {
    long texels = 0;
    long zero = 0;                  ///< zero-length texels (stored as +Z)
    long nonfinite = 0;             ///< NaN/Inf texels (stored as +Z)
    long below_horizon = 0;         ///< texels with Nz < 0
    long clamped = 0;               ///< texels moved to the horizon (range 180 with Nz < 0)
    BRange b_range = BRange::half;  ///< the range used
    double max_deg = 0, mean_deg = 0, p99_deg = 0;  ///< over finite, non-zero texels
};

/// Normals (3 channels, Y-up frame, any length) -> polar map. `report` may
/// be null; computing it costs a decode per texel.
Status normals_to_polar(ConstImageView normals, const PolarOptions& options, PolarMap& out,
                        PolarReport* report);

/// float64 reference of normals_to_polar (libm atan2, exact rounding): the
/// yardstick the fast path is tested against.
Status normals_to_polar_reference(ConstImageView normals, const PolarOptions& options,
                                  PolarMap& out);

/// Polar map -> unit normals (3 channels, Y-up frame). Quantized layouts use
/// the sin/cos table of their size (exact entries, no interpolation).
Status polar_to_normals(const PolarMap& polar, const Execution& exec, Image& normals);

/// The stored samples of a polar map, ready for write_image with
/// PolarLayout::storage(): codes as u8/u16, or radians as f32.
PixelBuffer polar_storage(const PolarMap& polar);

/// A polar map from an image read from a file (read_image): its metadata
/// must describe a layout this version understands, it must have 2
/// channels, a sample type matching the layout, and codes in range.
/// Integer samples are turned back into codes (value * max).
/// `channel_names` (from ImageInfo) puts "latitude" and "longitude" in order
/// whatever order the file returned them in.
Result<PolarMap> polar_from_stored(
    const Image& stored, PixelType stored_type,
    const std::vector<std::pair<std::string, std::string>>& attributes,
    const std::vector<std::string>& channel_names = {});

/// Channel names polar maps are written with: "latitude", "longitude".
std::vector<std::string> polar_channel_names();

/// The angles (radians) a stored sample pair stands for.
void decode_polar_angles(const PolarLayout& layout, float code_a, float code_b, double& a,
                         double& b) noexcept;

}  // namespace bumpkit
