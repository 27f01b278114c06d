// Private: height map -> normal map over streamed rows, in memory bounded by
// the width (never the height): rows come from a RowSource (a decoder),
// pass through the same kernel as height_to_normal_encoded in bands, and go
// to a RowSink (an encoder) in order. The bytes are those of
// height_to_normal_encoded for every option.
#pragma once

#include <cstddef>
#include <cstdint>

#include "bumpkit/height_to_normal.hpp"

namespace bumpkit::detail {

/// Rows of an image in order, as interleaved float samples (what read_image
/// gives: codes / max for integer files).
struct RowSource {
    virtual ~RowSource() = default;
    virtual int width() const = 0;
    virtual int height() const = 0;
    virtual int channels() const = 0;
    /// The next `count` rows into dst (count * width * channels floats).
    virtual Status read_rows(int count, float* dst) = 0;
    /// Back to row 0, for a second pass.
    virtual Status restart() = 0;
};

/// Rows of the output in order: `count` rows, interleaved, of the sample
/// type the stream was given (uint8 for u8, uint16 for u16, float for f16
/// and f32, as in PixelBuffer).
struct RowSink {
    virtual ~RowSink() = default;
    virtual Status write_rows(int count, const void* rows) = 0;
};

/// What a streamed conversion used.
struct StreamStats {
    std::size_t peak_buffer_bytes = 0;  ///< every buffer the stream allocates, together
    int band_rows = 0;                  ///< output rows per band
    int passes = 0;                     ///< passes over the source (2: wrap on a tall image)
    long rows_read = 0;                 ///< rows taken from the source, both passes
};

/// Output rows per band for an image `width` texels wide (about 1 Mpx of
/// rows, at least 16): chosen from the width alone.
int stream_band_rows(int width) noexcept;

/// Buffer bytes a stream of these dimensions allocates (what StreamStats
/// reports), for memory estimates before the run.
std::size_t stream_buffer_bytes(int width, int height, int channels,
                                const HeightToNormalOptions& options, PixelType type);

/// Pixels above which from-height streams by default (64 Mpx: the
/// whole-image path then holds about 2.5 GB).
inline constexpr std::uint64_t kStreamAbovePixels = std::uint64_t{64} << 20;

/// Whether streaming pays for an image: above kStreamAbovePixels, or when
/// the whole-image path's estimate (estimated_memory, io.hpp: `whole_bytes`)
/// exceeds `max_memory` (0 = no limit) while the stream's fits.
bool stream_pays(int width, int height, std::uint64_t whole_bytes, std::uint64_t stream_bytes,
                 std::uint64_t max_memory) noexcept;

/// Converts the source's rows and writes every output row to `sink` in
/// order. The sink's bytes, concatenated, are exactly height_to_normal_encoded's
/// output for the whole image with the same options. Errors: those of
/// validate_height_input and of the kernel (the same messages), and any
/// error of the source or the sink, returned as it is. Output may already
/// have gone to the sink when an error is returned (a non-finite height
/// found late): the sink's owner discards it (a temporary file).
/// Memory: O(width * (band + 2 * radius) * channels), independent of height.
/// With EdgeMode::wrap on an image taller than one band the source is read
/// twice (the first output rows need the last input rows).
/// `band_rows` > 0 overrides stream_band_rows() (tests: bands of a few rows
/// on small images; any value gives the same bytes).
Status height_to_normal_stream(RowSource& source, const HeightToNormalOptions& options,
                               PixelType type, RowSink& sink, StreamStats* stats = nullptr,
                               int band_rows = 0);

}  // namespace bumpkit::detail
