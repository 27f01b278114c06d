// bumpkit: block compression (BC1, BC3 "DXT5nm", BC4, BC5) of 8-bit maps.
//
// Formats (4x4 texel blocks, row-major texels, little-endian fields):
// - bc4: one channel, 8 bytes a block: endpoints r0, r1 and 16 3-bit codes.
//   r0 > r1: 8 values, r0, r1 and ((7-i) r0 + i r1) / 7 for i = 1..6;
//   r0 <= r1: 6 values, r0, r1, ((5-i) r0 + i r1) / 5 for i = 1..4, plus 0
//   and 255.
// - bc5: two channels (X, Y of a normal map; Z is rebuilt by the shader),
//   16 bytes a block: a bc4 block of X, then one of Y.
// - bc3n: two channels in a BC3 (DXT5) block, the layout called DXT5nm:
//   X in alpha (a bc4-style block, first 8 bytes), Y in green of the colour
//   block (565 endpoints with red and blue 0, always read as 4 colours:
//   c0, c1, (2 c0 + c1) / 3, (c0 + 2 c1) / 3). 16 bytes a block.
// - bc1: three channels (RGB), 8 bytes a block: two 565 endpoints and 16
//   2-bit codes; c0 > c1 gives 4 colours as above, c0 <= c1 gives c0, c1,
//   (c0 + c1) / 2 and black (opaque: bumpkit never uses BC1 alpha).
// 5- and 6-bit endpoint fields expand to 8 bits by bit replication.
//
// Error. The encoders minimise the summed squared error of each block
// against the 8-bit input, with the decoded values taken exactly as the
// D3D specification defines them (the rational palette above, before any
// rounding), which is what a GPU samples. bc_block_error and the exhaustive
// bc4_optimal_error measure it the same way (squared error in 8-bit units).
// Partial blocks at the right and bottom edges repeat the edge texels.
//
// Quality: fast (endpoints from the block's range, no search), normal (the
// default: least-squares refinement of the endpoints against the chosen
// indices in both bc4 modes, then a local search), best (several starts and
// a wider search, for offline builds). Measured against the exhaustive
// optimum in docs/accuracy.md.
//
// normal_aware (bc5 and bc3n): X and Y endpoints and indices are chosen
// together to minimise the angle between the input normal and the one the
// shader rebuilds (z = sqrt(max(0, 1 - x^2 - y^2)), then normalized), with
// x, y = 2 code / 255 - 1, instead of each channel's squared error.
//
// Determinism: the output depends only on the input bytes and the options
// (not on the thread count or the SIMD path).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <utility>
#include <vector>

#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// A block-compressed texture format.
enum class BcFormat { bc1, bc3n, bc4, bc5 };

template <>
struct EnumNames<BcFormat> {
    static constexpr std::array<std::pair<BcFormat, std::string_view>, 4> table{{
        {BcFormat::bc1, "bc1"},
        {BcFormat::bc3n, "bc3n"},
        {BcFormat::bc4, "bc4"},
        {BcFormat::bc5, "bc5"},
    }};
};

/// How hard the encoder searches (see above).
enum class BcQuality { fast, normal, best };

template <>
struct EnumNames<BcQuality> {
    static constexpr std::array<std::pair<BcQuality, std::string_view>, 3> table{{
        {BcQuality::fast, "fast"},
        {BcQuality::normal, "default"},
        {BcQuality::best, "best"},
    }};
};

struct BcOptions {
    BcFormat format = BcFormat::bc5;
    BcQuality quality = BcQuality::normal;
    /// bc5 and bc3n: minimise the rebuilt normal's angular error (see above).
    bool normal_aware = false;
    Execution exec;
};

/// Read-only 8-bit interleaved samples; row y starts at data + y * row_stride
/// (in bytes, >= width * channels).
struct ByteImageView {
    const std::uint8_t* data = nullptr;
    int width = 0;
    int height = 0;
    int channels = 0;
    std::ptrdiff_t row_stride = 0;
};

/// Bytes of one 4x4 block: 8 (bc1, bc4) or 16 (bc3n, bc5).
int bc_block_bytes(BcFormat format) noexcept;
/// Channels the format stores and the decoder returns: bc4 1, bc5 and bc3n
/// 2 (X, Y), bc1 3. The encoder reads the first that many input channels.
int bc_channels(BcFormat format) noexcept;
/// Bytes of a width x height image: ceil(w/4) * ceil(h/4) blocks.
std::size_t bc_encoded_size(BcFormat format, int width, int height) noexcept;

/// Encodes `image` (at least bc_channels(format) channels; others are
/// ignored) into blocks, row of blocks after row of blocks. Usage errors for
/// an empty image or too few channels.
Status bc_encode(ByteImageView image, const BcOptions& options, std::vector<std::uint8_t>& out);

/// Decodes blocks to 8-bit samples (bc_channels(format) interleaved),
/// bit for bit as OpenImageIO's DDS reader does (tested): 565 fields to the
/// nearest 8-bit value of c / 31 and c / 63, colour thirds rounded, halves
/// truncated, bc4 values ((7 - i) r0 + i r1 + 1) / 7 (and / 5) truncated;
/// within one level of the exact palette. Input error when `size` is not
/// bc_encoded_size.
Status bc_decode(BcFormat format, const std::uint8_t* blocks, std::size_t size, int width,
                 int height, std::vector<std::uint8_t>& out);

/// Squared error (8-bit units, exact palette) of one block of `format`
/// against 16 texels of bc_channels(format) interleaved samples.
double bc_block_error(BcFormat format, const std::uint8_t* texels, const std::uint8_t* block);

/// The smallest squared error any bc4 block can reach on 16 one-channel
/// texels, by exhaustive search over all 65536 endpoint pairs (both modes),
/// and a block reaching it.
double bc4_optimal_error(const std::uint8_t texels[16], std::uint8_t block[8]);

/// Squared error of one 8-bit channel of a whole image when each block is
/// encoded as `quality` bc4 (or, with `optimal`, the exhaustive optimum),
/// summed over blocks; threaded by `exec`. For measuring modes.
double bc4_channel_error(ByteImageView image, int channel, BcQuality quality, bool optimal,
                         const Execution& exec = {});

}  // namespace bumpkit
