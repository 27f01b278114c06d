// Private: the texture containers as rows of io.cpp's codec table: KTX2
// read through decode_ktx2 (every level a subimage), DDS and KTX2 written
// from the subimages (MIP levels) of a write (texture.hpp).
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "bumpkit/image.hpp"
#include "bumpkit/io.hpp"
#include "bumpkit/texture.hpp"
#include "codec.hpp"

namespace bumpkit::detail {

/// A KTX2 file checked up to its level data: the texture's levels without
/// data, and where each level's bytes lie.
struct Ktx2Layout {
    Texture shape;
    std::vector<std::uint64_t> offset, length;
    bool zstd = false;
};
/// Every check of decode_ktx2 but the level data's content (input errors).
Status parse_ktx2(const std::uint8_t* bytes, std::size_t size, Ktx2Layout& out);
/// Level `k` of a parsed file (zstd inflated: its frame must state the
/// level's size before anything is allocated).
Status ktx2_level(const std::uint8_t* bytes, const Ktx2Layout& layout, int k, TextureLevel& out);

/// True when `bytes` start with the KTX2 identifier.
bool is_ktx2_signature(const unsigned char* bytes, std::size_t size) noexcept;

/// A decoder on KTX2 `bytes` (which outlive it): levels as subimages,
/// samples in [0, 1], the key/value data as attributes. Null with `error`
/// on a file decode_ktx2 refuses.
std::unique_ptr<codec::Reader> open_ktx2(const std::string& name, const unsigned char* bytes,
                                         std::size_t size, std::string& error);

/// Encodes `images` (level 0 first, a MIP chain) as the DDS or KTX2 file
/// `target`'s extension names, in `o.texture`'s format (or, when
/// o.texture_format_set is false, the buffer's: r8/rg8/rgba8 for 8-bit,
/// r16/rg16/rgba16 for 16-bit, rgba16f for half and float; 3 channels get
/// an opaque alpha). Metadata goes into KTX2 key/value data (DDS keeps
/// bumpkit:hash).
Status encode_texture_file(const std::string& target, std::span<const PixelBuffer> images,
                           const WriteOptions& o, std::vector<unsigned char>& bytes);

/// bumpkit:hash from a DDS header's reserved words ("" when absent).
std::string dds_stored_hash(const unsigned char* bytes, std::size_t size);

}  // namespace bumpkit::detail
