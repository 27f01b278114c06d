// Structural checks of untrusted image files, run before a decoder sees them.
//
// Decoders trust some length fields more than they should: libpng (as OIIO
// 2.4 drives it) allocates whatever a chunk's length field claims before it
// finds the file is shorter, so a 60-byte PNG claiming a 2 GiB tEXt chunk
// costs 2.2 GB of memory and 5 s. Walking the chunk layout first costs a few
// reads and refuses such files from their headers. OIIO's TGA reader looks
// colour-map indices up without a bound: an index past the map reads
// whatever memory follows it (the output differed run to run), so colour-
// mapped TGA indices are checked here first.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace bumpkit::detail {

/// Reads up to n bytes at offset into dst; returns how many it read.
using ReadAt = std::function<std::size_t(std::uint64_t offset, unsigned char* dst, std::size_t n)>;

/// True when the first bytes are the PNG signature.
bool is_png_signature(const unsigned char* bytes, std::size_t n) noexcept;

/// "" when the chunk layout of a PNG of `size` bytes is sound (every chunk
/// up to IEND fits in the file and has a legal length and type), else the
/// cause, e.g. "truncated PNG: chunk 'tEXt' at byte 33 claims 2147483647
/// bytes, the file ends 27 bytes later". Pixel data is not decoded.
std::string png_layout_problem(const ReadAt& read, std::uint64_t size);

/// Removes the zTXt chunks and the compressed iTXt chunks of a PNG whose
/// layout png_layout_problem() found sound; returns how many it removed.
/// libpng inflates every compressed text chunk in full and OIIO keeps a copy
/// of each: a 927 KB file of 300 zTXt chunks inflating to 3 MB each cost
/// 1.98 GB and 20 s. bumpkit writes and reads tEXt only.
std::size_t drop_png_compressed_text(std::vector<unsigned char>& png);

/// "" when every attribute of an OpenEXR header (each header of a multi-part
/// file) fits in the file of `size` bytes, else the cause. OpenEXR 3.1
/// allocates what an attribute's size field claims before reading it: a
/// 781-byte file claiming a 1.9 GB string took 1.9 GB and 6 s (found by
/// fuzz_image_read).
std::string exr_header_problem(const ReadAt& read, std::uint64_t size);

/// "" when every colour index of a colour-mapped TGA (types 1 and 9) of
/// `size` bytes lies inside its colour map, else the cause. Other TGA types
/// pass; truncation is left to the decoder.
std::string tga_colormap_problem(const ReadAt& read, std::uint64_t size);

}  // namespace bumpkit::detail
