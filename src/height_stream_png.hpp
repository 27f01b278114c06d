// Private: the PNG ends of a streamed from-height (height_stream.hpp): a
// RowSource over a PNG input and a RowSink that encodes a PNG into an
// AtomicFileWriter, both through bumpkit's own PNG codec (png_codec.hpp),
// which reads and writes rows in order.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "atomic_file.hpp"
#include "bumpkit/io.hpp"
#include "height_stream.hpp"

namespace bumpkit::detail {

/// A PNG sink needs a last call: the image end (IEND) and the final flush.
struct EncodedRowSink : RowSink {
    virtual Status finish() = 0;
};

/// An input opened for streaming: the header read_image() would report
/// (size, channels, sample type, format "png", text attributes and the
/// content hash of the exact bytes the rows are decoded from) and its rows.
struct StreamedInput {
    ImageInfo info;
    std::unique_ptr<RowSource> rows;
    std::uint64_t file_bytes = 0;  ///< the input's bytes this process holds while streaming
};

/// A PNG's size and layout from its first 33 bytes (signature and IHDR).
struct PngPeek {
    int width = 0, height = 0, channels = 0, bit_depth = 0;
    bool interlaced = false, paletted = false;
};

/// Reads only the signature and IHDR of `path` (std::nullopt: not a PNG, or
/// unreadable: the whole-image read then reports it), so that deciding
/// whether to stream costs no read of the file.
std::optional<PngPeek> peek_png(const std::string& path);

/// Opens `path` for streaming: reads its bytes once, runs the structural
/// checks a whole-image read runs (format_guard), hashes them, and opens the
/// decoder. std::nullopt (not an error) when the file is not a PNG the row
/// decoder reads (PngDecoder::supported_fast()):
/// the caller reads it whole instead. Errors name the file. `read`'s
/// max_pixels applies; its max_memory is the caller's to check against
/// stream_buffer_bytes() + file_bytes.
Result<std::optional<StreamedInput>> open_streamed_png(const std::string& path,
                                                       const ReadOptions& read);

/// A sink encoding `width` x `height` x `channels` rows of `type` (u8 or
/// u16) as the PNG write_image() would write with `options` (compression,
/// metadata), appending the bytes to `file` (already open, for `path`:
/// encoder errors are reported naming it); the encoder's
/// bands run on exec's threads (the bytes do not depend on them).
Result<std::unique_ptr<EncodedRowSink>> png_row_sink(AtomicFileWriter& file,
                                                     const std::string& path, int width, int height,
                                                     int channels, PixelType type,
                                                     const WriteOptions& options,
                                                     const Execution& exec);

/// Streams `rows` through height_to_normal_stream into the PNG file `path`
/// (type u8 or u16, `options` as write_image takes them), atomically: a
/// temporary file renamed over `path` only when every row was written and
/// the encoder finished; on any error it is removed and `path` untouched.
Status write_png_streamed(RowSource& rows, const HeightToNormalOptions& normal, PixelType type,
                          const std::string& path, const WriteOptions& options,
                          StreamStats* stats = nullptr);

}  // namespace bumpkit::detail
