// bumpkit: GPU texture files (DDS and KTX2) holding a MIP chain in a block-
// compressed (bcn.hpp) or uncompressed format.
//
// DDS: the DX10 header (DXGI format, 2D texture, one array layer), or on
// request the legacy FourCC headers older engines read: DXT1 (bc1), DXT5
// (bc3n), ATI1 (bc4), ATI2 (bc5) and the RGBA8 bit masks (other formats
// have no legacy header). bumpkit writes its output key (bumpkit:hash)
// into the header's reserved words ("BKH1" + 16 hex digits), where
// readers ignore it.
// KTX2 (Khronos KTX 2.0): VkFormat, a basic data format descriptor
// (colour model RGBSDA, BC1A/BC3/BC4/BC5 or ASTC, BT.709 primaries, linear
// transfer: normal and height maps are data), levels stored smallest first,
// each optionally supercompressed with Zstandard (scheme 2); the metadata
// goes into key/value data (KTXwriter, bumpkit:hash, ...).
// Levels: level 0 is the largest; each next level is the floor-halved size
// (mip.hpp's convention), down to 1x1 for a full chain.
// bc3n stores X in alpha and Y in green (DXT5nm; red and blue 0).
// astc4x4, astc5x5, astc6x6 (ASTC LDR UNORM blocks, astc.hpp) store X in
// luminance and Y in alpha; they go in KTX2 only (DXGI has no ASTC format).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bumpkit/astc.hpp"
#include "bumpkit/bcn.hpp"
#include "bumpkit/enum_names.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

/// How a texture's texels are stored.
enum class TextureFormat {
    bc1,
    bc3n,
    bc4,
    bc5,
    r8,
    rg8,
    rgba8,
    r16,
    rg16,
    rgba16,
    rgba16f,
    astc4x4,
    astc5x5,
    astc6x6
};

template <>
struct EnumNames<TextureFormat> {
    static constexpr std::array<std::pair<TextureFormat, std::string_view>, 14> table{{
        {TextureFormat::bc1, "bc1"},
        {TextureFormat::bc3n, "bc3n"},
        {TextureFormat::bc4, "bc4"},
        {TextureFormat::bc5, "bc5"},
        {TextureFormat::r8, "r8"},
        {TextureFormat::rg8, "rg8"},
        {TextureFormat::rgba8, "rgba8"},
        {TextureFormat::r16, "r16"},
        {TextureFormat::rg16, "rg16"},
        {TextureFormat::rgba16, "rgba16"},
        {TextureFormat::rgba16f, "rgba16f"},
        {TextureFormat::astc4x4, "astc4x4"},
        {TextureFormat::astc5x5, "astc5x5"},
        {TextureFormat::astc6x6, "astc6x6"},
    }};
};

/// KTX2 supercompression.
enum class Supercompression { none, zstd };

template <>
struct EnumNames<Supercompression> {
    static constexpr std::array<std::pair<Supercompression, std::string_view>, 2> table{{
        {Supercompression::none, "none"},
        {Supercompression::zstd, "zstd"},
    }};
};

/// The container a path's extension picks: ".dds", ".ktx2" (any case).
enum class TextureContainer { none, dds, ktx2 };
TextureContainer texture_container(const std::string& path);

/// True for the block-compressed formats (BCn and ASTC).
bool is_block_compressed(TextureFormat format) noexcept;
/// True for astc4x4, astc5x5 and astc6x6.
bool is_astc(TextureFormat format) noexcept;
/// Stored channels: bc4/r8/r16 1, bc5/bc3n/astc*/rg8/rg16 2, bc1 3, rgba* 4.
int texture_channels(TextureFormat format) noexcept;
/// The bcn.hpp format of a BCn format.
BcFormat bc_format(TextureFormat format) noexcept;
/// The astc.hpp block of an ASTC format.
AstcBlock astc_block(TextureFormat format) noexcept;
/// Bytes of one level.
std::size_t texture_level_bytes(TextureFormat format, int width, int height) noexcept;

struct TextureLevel {
    int width = 0, height = 0;
    std::vector<std::uint8_t> data;  ///< blocks, or rows of texels (little-endian)
};

struct Texture {
    TextureFormat format = TextureFormat::bc5;
    std::vector<TextureLevel> levels;  ///< level 0 first
    /// Key/value metadata (KTX2 key/value data; DDS keeps only bumpkit:hash).
    std::vector<std::pair<std::string, std::string>> metadata;
};

struct TextureOptions {
    TextureFormat format = TextureFormat::bc5;
    BcQuality quality = BcQuality::normal;  ///< BCn and ASTC
    bool normal_aware = false;              ///< bc5 and bc3n (bcn.hpp)
    bool legacy_dds = false;                ///< DDS: FourCC header instead of DX10
    Supercompression supercompression = Supercompression::none;  ///< KTX2 only
    int zstd_level = 19;                                         ///< 1..22
    Execution exec;
};

/// Makes a texture from levels of stored samples in [0, 1] (unorm codes:
/// (n + 1) / 2 for normals; rgba16f keeps the values as they are), each
/// with at least as many channels as the format reads (bc5, bc3n, rg* take
/// the first two; rgba* fill a missing alpha with 1, missing colour with 0).
/// Usage errors for level sizes that are not a chain (each the floor half
/// of the previous). ASTC formats compress the stored X and Y (astc.hpp).
Status make_texture(const std::vector<ConstImageView>& levels, const TextureOptions& options,
                    Texture& out);

/// The container bytes (`container` dds or ktx2). Usage errors: a legacy
/// DDS header for a format without one, zstd in DDS, ASTC in DDS.
Status encode_texture(const Texture& texture, TextureContainer container,
                      const TextureOptions& options, std::vector<std::uint8_t>& out);

/// Parses a KTX2 file of a format bumpkit writes (input errors otherwise:
/// truncated, offsets outside the file, an unknown VkFormat, a level of the
/// wrong size, a bad zstd frame). Level data is not decoded here
/// (texture_level_image does).
Status decode_ktx2(const std::uint8_t* bytes, std::size_t size, Texture& out);

/// One level as float samples in [0, 1] (texture_channels(format)
/// channels; bc3n, bc5 and astc* give X, Y). Input errors for blocks that
/// do not decode (invalid ASTC blocks).
Status texture_level_image(const Texture& texture, int level, Image& out);

/// Encodes and writes atomically (temporary file + rename; the container
/// from the extension); refuses to overwrite any of `protected_paths`.
Status write_texture(const std::string& path, const Texture& texture, const TextureOptions& options,
                     const std::vector<std::string>& protected_paths = {});

}  // namespace bumpkit
