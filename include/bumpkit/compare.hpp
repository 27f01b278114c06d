// bumpkit: comparing two images, as normal maps (angular error) or as plain
// images (per-channel error in levels). The statistics `bumpkit compare`
// prints and the tolerance it checks.
#pragma once

#include <array>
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

/// How two images are compared.
enum class CompareAs {
    automatic,  ///< normals when both look like normal maps, else image
    normals,    ///< decode both as normal maps, angle between them
    image,      ///< sample by sample, in levels
};

template <>
struct EnumNames<CompareAs> {
    static constexpr std::array<std::pair<CompareAs, std::string_view>, 3> table{{
        {CompareAs::automatic, "auto"},
        {CompareAs::normals, "normals"},
        {CompareAs::image, "image"},
    }};
};

/// One input of a comparison: samples as read_image returns them (integer
/// types as code / max) and their stored type.
struct CompareInput {
    ConstImageView samples;
    PixelType type = PixelType::f32;
    NormalDecodeOptions decode;  ///< Y convention, Z reconstruction (normals only)
};

/// Per-channel error in 8-bit levels (a difference of 1/255 is one level;
/// 16-bit levels are 257 times these).
struct ChannelError {
    double max_levels = 0, mean_levels = 0, rms_levels = 0;
};

struct CompareResult {
    CompareAs as = CompareAs::normals;   ///< what was compared (never automatic)
    AngularError angular;                ///< CompareAs::normals
    std::vector<ChannelError> channels;  ///< CompareAs::image, one per channel
    double max_levels = 0;               ///< CompareAs::image: max over channels
    /// Per-texel error, 1 channel: degrees (normals; 180 where only one side
    /// is zero or non-finite, 0 where both are) or the largest channel
    /// difference in 8-bit levels (image).
    Image heatmap;
};

/// True when the samples look like a normal map: 3 or 4 channels (or 2 with
/// reconstruction) whose decoded vectors have a median length within
/// 0.75 .. 1.25.
bool looks_like_normal_map(const CompareInput& in);

/// Compares a with b. Sizes must match, and for CompareAs::image the
/// channel counts too (input errors otherwise; the caller names the files).
/// Rows in parallel (`exec`); the result is the same for every setting.
Result<CompareResult> compare_images(const CompareInput& a, const CompareInput& b, CompareAs as,
                                     const Execution& exec = {});

}  // namespace bumpkit
