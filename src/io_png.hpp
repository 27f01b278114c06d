// Private: bumpkit's own PNG codec (png_codec.hpp) as one row of io.cpp's
// codec table, and the one mapping from a write's options to the PNG
// encoder's, which write_image and the streamed from-height
// (height_stream_png.cpp) share so that both write the same bytes.
//
// The fast decoder takes what it reads exactly as OpenImageIO does (8- and
// 16-bit grey, grey+alpha, RGB and RGBA, not interlaced, no palette or
// tRNS, no colour profile or Exif/XMP metadata: png_codec.hpp) and declines
// the rest, which then goes to the OpenImageIO module: open_png returns null
// with an empty error for those.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bumpkit/execution.hpp"
#include "bumpkit/io.hpp"
#include "codec.hpp"
#include "png_codec.hpp"

namespace bumpkit::detail {

/// The DateTime every output gets: from SOURCE_DATE_EPOCH when set (the
/// reproducible-builds convention), else empty (no wall-clock time in
/// outputs, so reruns are byte-identical).
std::string reproducible_datetime();

/// The string metadata a write stores: DateTime first, then the options'.
std::vector<std::pair<std::string, std::string>> write_metadata(const WriteOptions& options);

/// The PNG encoder's options for a write: `compression` (-1: the default
/// level 6), `metadata` as text chunks, the encoder's threads.
PngWriteOptions png_write_options(const std::vector<std::pair<std::string, std::string>>& metadata,
                                  int compression, const Execution& exec);

/// The channel names OpenImageIO gives a PNG of `channels` channels: Y, YA,
/// RGB or RGBA.
std::vector<std::string> png_channel_names(int channels);

/// A decoder on the PNG `bytes` (which outlive it); null with `error` on a
/// malformed file, null with an empty `error` when the fast decoder declines
/// the layout (the caller asks the OpenImageIO module).
std::unique_ptr<codec::Reader> open_png(const std::string& name, const unsigned char* bytes,
                                        std::size_t size, std::string& error);

/// Encodes the request's single 8- or 16-bit image as PNG into `out`.
bool encode_png(const codec::EncodeRequest& request, std::vector<unsigned char>& out,
                std::string& error);

}  // namespace bumpkit::detail
