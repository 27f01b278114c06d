// bumpkit: ASTC (LDR profile, UNORM) normal-map blocks through libastcenc.
//
// Blocks: 4x4, 5x5 or 6x6 texels in 16 bytes (8, 5.12 and 3.56 bits a
// texel). Partial blocks at the right and bottom edges are padded by the
// encoder; the decoder returns only the image's texels.
//
// Normal maps: the encoder runs astcenc's normal-map mode
// (ASTCENC_FLG_MAP_NORMAL: it weighs the angular error of the normal the
// shader rebuilds, not each channel's squared error) on the two-channel
// layout astcenc documents for normals: X in luminance (R = G = B) and Y in
// alpha (the "rrrg" swizzle). A shader samples X from .r (or .g) and Y from
// .a and rebuilds z = sqrt(1 - x^2 - y^2); astc_decode_normals does the same
// (X, Y, or X, Y and the rebuilt Z). Only UNORM is offered: normal maps are
// data, an sRGB transfer would distort them.
//
// Quality: fast = astcenc's "fast" preset (10), default = "medium" (60),
// best = "thorough" (98); measured in docs/accuracy.md and
// docs/performance.md.
//
// Determinism: the blocks depend only on the input samples, the block size
// and the quality, not on the thread count (astcenc schedules whole blocks
// dynamically over the threads of one context; each block is compressed
// alone).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "bumpkit/bcn.hpp"
#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// An ASTC block footprint (2D, square).
enum class AstcBlock { b4x4, b5x5, b6x6 };

template <>
struct EnumNames<AstcBlock> {
    static constexpr std::array<std::pair<AstcBlock, std::string_view>, 3> table{{
        {AstcBlock::b4x4, "4x4"},
        {AstcBlock::b5x5, "5x5"},
        {AstcBlock::b6x6, "6x6"},
    }};
};

struct AstcOptions {
    AstcBlock block = AstcBlock::b4x4;
    BcQuality quality = BcQuality::normal;  ///< fast, default, best (see above)
    Execution exec;                         ///< threads of the one astcenc context
};

/// Texels along each side of a block: 4, 5 or 6.
int astc_block_dim(AstcBlock block) noexcept;
/// Bytes of an encoded image: 16 per block, blocks covering width x height.
std::size_t astc_encoded_size(AstcBlock block, int width, int height) noexcept;

/// Encodes a normal map's stored X and Y (the first two channels of
/// `stored`, unorm codes in [0, 1]: (n + 1) / 2) into `out`. Usage errors
/// for an empty image or fewer than two channels; non-finite samples are
/// stored as 0.5 (a zero component). Internal errors name astcenc's cause.
Status astc_encode_normals(ConstImageView stored, const AstcOptions& options,
                           std::vector<std::uint8_t>& out);

/// Decodes `size` bytes of blocks (exactly astc_encoded_size) to stored X
/// and Y in [0, 1] (2 channels), or with `rebuild_z` to X, Y and the stored
/// Z rebuilt as the shader does (3 channels, Z = (sqrt(max(0, 1 - x^2 -
/// y^2)) + 1) / 2 with x, y = 2 s - 1). Input errors for a wrong size or an
/// invalid block (one astcenc decodes as its error colour).
Status astc_decode_normals(AstcBlock block, const std::uint8_t* data, std::size_t size, int width,
                           int height, Image& out, bool rebuild_z = false,
                           const Execution& exec = {});

}  // namespace bumpkit
