// The codec interface: what the core I/O (io.cpp) asks of a decoder or an
// encoder. bumpkit's own codecs (OpenEXR, io_exr.cpp) implement it in the
// library; the OpenImageIO module (bumpkit_oiio.so, oiio_module.cpp) is
// loaded with dlopen on first need and returns one CodecModule from its
// single extern "C" entry point. The boundary is plain and std types only:
// the module links no symbol of libbumpkit (which may be static), so all of
// this is header-only.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace bumpkit::codec {

/// Bumped whenever anything in this header changes shape; the loader
/// refuses a module built against another version.
inline constexpr int kInterfaceVersion = 3;

/// Stored sample kinds (the decoder's native type; the encoder's buffer and
/// stored type).
enum class Sample : int { u8, u16, f16, f32, f64, other };

/// What a decoder reports of its current subimage.
struct Header {
    std::string format;  ///< OIIO-style format name: "png", "openexr", "tiff", ...
    int width = 0, height = 0, depth = 1, channels = 0;
    int alpha_channel = -1;
    Sample sample = Sample::u8;
    bool deep = false;
    int tile_width = 0;  ///< 0 when stored in scanlines or strips
    /// MIP levels of the file's one image (1: none). In a MIP-mapped file
    /// the "subimages" of seek_subimage are its MIP levels, level 0 first.
    int mip_levels = 1;
    std::vector<std::string> channel_names;
    /// String attributes (name, value) under OIIO's names (DateTime,
    /// ImageDescription, ...).
    std::vector<std::pair<std::string, std::string>> attributes;
};

/// A decoder open on bytes in memory that outlive it.
class Reader {
public:
    virtual ~Reader() = default;
    virtual const Header& header() const = 0;
    /// Reads the current subimage as interleaved float (width x height x
    /// channels); false with `error` on corrupt or truncated data.
    virtual bool read_pixels(float* data, std::string& error) = 0;
    /// Moves to subimage `index` (in a MIP-mapped file: MIP level `index`);
    /// false when there is none (or it cannot be read, with `error` set).
    virtual bool seek_subimage(int index, std::string& error) = 0;
};

/// One image to encode: rows of width x channels samples of `sample`
/// (u8, u16 or f32), `row_bytes` apart.
struct Plane {
    int width = 0, height = 0, channels = 0;
    Sample sample = Sample::u8;
    const void* data = nullptr;
    std::size_t row_bytes = 0;
};

struct EncodeRequest {
    std::string name;  ///< its extension picks the format
    std::vector<Plane> images;
    /// The images are the MIP levels of one image (level 0 first, floor
    /// sizes max(1, n >> k)), stored as a MIP-mapped file (tiled EXR with
    /// MIPMAP_LEVELS, TIFF reduced-resolution directories), not as parts.
    bool mip_levels = false;
    Sample stored = Sample::u8;              ///< u8, u16, f16 or f32
    int compression = -1;                    ///< -1: the format's default
    int threads = 0;                         ///< encoder threads (0 = all cores)
    std::vector<std::string> channel_names;  ///< empty: R, G, B, A by count
    /// String metadata (OIIO names: Software, ImageDescription, bumpkit:*,
    /// ...); DateTime is among them (possibly empty).
    std::vector<std::pair<std::string, std::string>> metadata;
};

/// The OpenImageIO module's table of functions. Every function reports
/// failures through its return value and `error` (one line is made of it);
/// std::bad_alloc may propagate.
class CodecModule {
public:
    virtual ~CodecModule() = default;
    /// A decoder for `format` (a name sniff_format gave) on `bytes`; null
    /// with `error` when it cannot open them. `name` is for messages.
    virtual std::unique_ptr<Reader> open(const std::string& format, const std::string& name,
                                         const unsigned char* bytes, std::size_t size,
                                         std::string& error) = 0;
    /// Encodes into `memory`, or, when `memory` is null, into the file
    /// `request.name` (the core's scratch file for several subimages).
    virtual bool encode(const EncodeRequest& request, std::vector<unsigned char>* memory,
                        std::string& error) = 0;
    /// "OpenImageIO 2.4.7" (for --version).
    virtual std::string version() const = 0;
};

/// Library messages may span many lines (one per failed scanline): keep the
/// first and count the rest, so errors stay one line.
inline std::string one_line(const std::string& text) {
    std::string s = text;
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
        s.pop_back();
    if (s.empty()) return "unknown image library error";
    const auto nl = s.find('\n');
    if (nl == std::string::npos) return s;
    const auto more = std::count(s.begin() + static_cast<std::ptrdiff_t>(nl), s.end(), '\n');
    return s.substr(0, nl) + " (+" + std::to_string(more) + " more messages)";
}

/// The lower-case extension of `path` (".png"), or "".
inline std::string lower_extension(const std::string& path) {
    const auto slash = path.find_last_of('/');
    const auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash) ||
        dot == (slash == std::string::npos ? 0 : slash + 1))
        return {};
    std::string ext = path.substr(dot);
    for (char& ch : ext)
        ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return ext;
}

}  // namespace bumpkit::codec

/// The module's one entry point: its table, or null when built against
/// another interface version than `interface_version`.
extern "C" bumpkit::codec::CodecModule* bumpkit_oiio_module(int interface_version);
