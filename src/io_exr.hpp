// Private: bumpkit's own OpenEXR codec (OpenEXR's C++ API, on bytes in
// memory), one row of io.cpp's codec table. It reads and writes what the
// OpenImageIO module did before it: the same channel names and order
// (OIIO's sort: R, G, B, A first, by layer), the same string attributes
// under OIIO's names (capDate as DateTime, comments as ImageDescription,
// owner as Copyright, a part's name as oiio:subimagename), ZIP compression,
// and one part per subimage.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "codec.hpp"

namespace bumpkit::detail {

/// A decoder on the EXR `bytes` (which outlive it); null with `error` when
/// the headers cannot be read.
std::unique_ptr<codec::Reader> open_exr(const std::string& name, const unsigned char* bytes,
                                        std::size_t size, std::string& error);

/// Encodes the request's images as the parts of one EXR file into `out`.
bool encode_exr(const codec::EncodeRequest& request, std::vector<unsigned char>& out,
                std::string& error);

}  // namespace bumpkit::detail
