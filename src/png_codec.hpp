// Private: bumpkit's own PNG codec (issue 14): a fast decoder for the common
// layouts and a parallel encoder that writes one zlib stream.
//
// Decoder. PngDecoder::open() walks the signature and the chunks up to the
// first IDAT (every chunk CRC is checked); supported_fast() says whether the
// image is one this decoder handles (non-interlaced, 8 or 16 bits, grey,
// grey+alpha, RGB, RGBA, no PLTE and no tRNS). Anything else goes to
// OpenImageIO: the decoder declines, it is never wrong. Rows come out as
// float code / max (the same floats OpenImageIO gives: code * (1 / max)) or
// as native uint8 / uint16 in host order. Every malformed file is an error
// with a one-line cause (no file name; the caller adds it): truncation, a
// critical chunk's CRC, the zlib stream's Adler-32, too little or too much
// image data, a filter type over 4, a bad IHDR, IDAT chunks that are not
// consecutive, a missing IEND. An ancillary chunk whose CRC is wrong is
// skipped, as libpng does by default.
//
// Text. header().text holds what OpenImageIO reports for the same file:
// tIME as "DateTime" ("YYYY:MM:DD HH:MM:SS"), then the tEXt and uncompressed
// iTXt chunks before the first IDAT in file order, with "Description",
// "Author" and "Title" (any case) named "ImageDescription", "Artist" and
// "DocumentName"; a later chunk with the same name replaces the earlier
// value. zTXt and compressed iTXt are skipped (bumpkit drops them before OIIO
// sees them too). OIIO's own oiio:ColorSpace (from sRGB, gAMA or its default
// "sRGB") is not produced; a text chunk of that name is, first in the list,
// where OIIO has it. pHYs gives "ResolutionUnit" ("inch" for metres, else
// "none") last, as OIIO does (its float X/YResolution are not strings).
//
// Encoder. Rows are filtered per row by the minimum sum of absolute
// differences (libpng's heuristic), grouped in bands of a fixed number of
// rows (about 1 MiB of filtered bytes, from the row size only), each band
// deflated on its own thread into a byte-aligned, non-final piece of one zlib
// stream; pieces are written as IDAT chunks in order as they complete, so only
// the bands in flight are held. The output bytes are identical for every
// thread count. Levels (sizes: the 4096^2 16-bit RGB `bumpkit from-height`
// output of `bumpkit synth --size 4096 --depth 16`, 100.7 MB of filtered
// bytes; OIIO / libpng + zlib 6 writes 21,269,386 B, OpenCV's default 28.1 MB):
//   0      stored blocks                          100,676,424 B
//   1      ISA-L igzip level 1 (the fastest)       26,294,000 B
//   2..9   libdeflate level 2..9                   23,154,641 (2), 22,471,872 (3),
//          21,415,531 (6, the default: +0.7% over zlib 6), 19,926,941 (9)
// libdeflate ends each band in a final block: the band is walked with zlib's
// inflate(Z_BLOCK) to clear that block's BFINAL bit and append an empty
// stored block at its end bit (deflate_make_joinable; about 12% of the
// level-6 time, 40% of level 2's). ISA-L and stored bands join natively.
// Filters: libpng's heuristic picks the same filter per row as libpng does;
// fixed Sub or Up would be 5% smaller on this smooth map but 3.5% larger on a
// noise map, so the heuristic stays.
// The text entries are written as tEXt chunks the way OpenImageIO writes them:
// "ImageDescription", "Artist" and "DocumentName" as "Description", "Author"
// and "Title"; "DateTime" as a tIME chunk (none when it is empty or not
// "YYYY:MM:DD HH:MM:SS"); "compression", "planarconfig", "ResolutionUnit",
// "XResolution" and "YResolution" are not written; every other name is
// (OIIO 2.4 writes "oiio:ColorSpace" too).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bumpkit/execution.hpp"
#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit::detail {

struct PngText {
    std::string key, value;
};

struct PngHeader {
    int width = 0, height = 0, channels = 0;
    int bit_depth = 0;
    bool interlaced = false;
    int color_type = 0;
    bool has_plte = false, has_trns = false;
    std::vector<PngText> text;
    /// False when the file holds metadata OpenImageIO decodes into more
    /// attributes than `text` has (an ICC profile, eXIf, an XMP or Exif text
    /// chunk, cICP): a caller that needs every attribute asks OIIO.
    bool text_complete = true;
};

/// What the fast decoder handles (see the top of this file).
bool supported_fast(const PngHeader& header) noexcept;

/// Decodes rows in order from a PNG file's bytes in memory; the bytes must
/// outlive the decoder.
class PngDecoder {
public:
    PngDecoder();
    ~PngDecoder();
    PngDecoder(const PngDecoder&) = delete;
    PngDecoder& operator=(const PngDecoder&) = delete;

    /// Signature, IHDR and the chunks up to the first IDAT.
    Status open(const unsigned char* bytes, std::size_t size);
    const PngHeader& header() const noexcept { return header_; }
    bool supported_fast() const noexcept { return detail::supported_fast(header_); }

    /// The next `count` rows as float code / max, channels interleaved
    /// (count * width * channels floats). Memory: a few rows and the inflate
    /// state. Precondition: open() succeeded and supported_fast().
    Status read_rows(int count, float* dst);
    /// Same, as native uint8 / uint16 samples in host byte order.
    Status read_rows_raw(int count, void* dst);
    /// The whole image (height * width * channels floats): one-shot inflate
    /// of the whole filtered image, then unfiltering and a parallel float
    /// conversion. Must be the first read after open().
    Status read_all(float* dst, const Execution& exec);

    /// Bytes of one unfiltered row.
    std::size_t row_bytes() const noexcept { return row_bytes_; }

private:
    struct Stream;
    Status fail(std::string cause);
    Status next_row(unsigned char* out);  // one unfiltered row into out
    Status finish_stream();               // after the last row: stream end, IEND
    Status check_tail(std::size_t pos);   // chunks after the IDAT run up to IEND
    Status whole_image(float* dst, const Execution& exec);

    const unsigned char* bytes_ = nullptr;
    std::size_t size_ = 0;
    std::size_t idat_pos_ = 0;  // offset of the first IDAT chunk
    PngHeader header_;
    std::size_t row_bytes_ = 0;
    int bpp_ = 0;  // bytes per complete pixel (filter distance)
    int rows_done_ = 0;
    bool failed_ = false;
    std::unique_ptr<Stream> stream_;
    std::vector<unsigned char> prev_, cur_;
};

struct PngWriteOptions {
    int level = 6;  ///< 0..9, see the top of this file
    Execution exec;
    std::vector<PngText> text;
    /// Filtered bytes per band, 0 = 1 MiB (the default; tests use small
    /// bands to cross band boundaries on small images). Part of the output's
    /// identity: the bytes depend on it, never on exec.threads.
    std::size_t band_bytes = 0;
};

/// Writes a PNG row by row; output goes to the sink as it is made.
class PngEncoder {
public:
    using Sink = std::function<Status(const unsigned char*, std::size_t)>;
    PngEncoder();
    ~PngEncoder();
    PngEncoder(const PngEncoder&) = delete;
    PngEncoder& operator=(const PngEncoder&) = delete;

    Status begin(int width, int height, int channels, int bit_depth, const PngWriteOptions& o,
                 Sink sink);
    /// count * width * channels uint8 or uint16 (host order) samples.
    Status write_rows(int count, const void* rows);
    /// Writes the last IDAT and IEND; every row must have been written.
    Status finish();

    /// Rows per band for a row of `row_bytes` unfiltered bytes and bands of
    /// about `band_bytes` filtered bytes (0: the default 1 MiB).
    static int band_rows(std::size_t row_bytes, std::size_t band_bytes = 0) noexcept;

private:
    struct State;
    std::unique_ptr<State> s_;
};

/// Whole u8 / u16 buffer to PNG bytes.
Status png_encode(const PixelBuffer& px, const PngWriteOptions& o, std::vector<unsigned char>& out);

/// Marks the end bit of a raw deflate stream that ends in a final block as a
/// join point: clears the final block's BFINAL bit and appends an empty
/// stored block at the bit where the stream ends, so that another raw
/// deflate stream may follow. `data` holds the whole stream (it may be
/// resized); false when it is not a valid complete stream.
bool deflate_make_joinable(std::vector<unsigned char>& data, std::size_t size);

}  // namespace bumpkit::detail
