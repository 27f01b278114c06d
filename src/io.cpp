// The core of bumpkit's image I/O, the only code that touches image files:
// reading each input's bytes once, sniffing and checking them, the limits,
// the output checks and atomic writes. Decoding and encoding go through a
// table of codecs (kCodecs below): bumpkit's own (OpenEXR, io_exr.cpp) or
// the OpenImageIO module, loaded on first need (codec_module.hpp), so a run
// that needs no OIIO codec never loads OIIO. Codec errors and exceptions
// stop here and become a one-line Status.
#include <Imath/half.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <span>
#include <system_error>

#include "atomic_file.hpp"
#include "bumpkit/content_hash.hpp"
#include "bumpkit/io.hpp"
#include "codec.hpp"
#include "codec_module.hpp"
#include "format_guard.hpp"
#include "io_exr.hpp"
#include "io_png.hpp"
#include "io_texture.hpp"
#include "io_timings.hpp"

namespace bumpkit {
namespace {

namespace fs = std::filesystem;
using codec::lower_extension;
using codec::one_line;
using codec::Sample;

Status input_error(const std::string& path, std::string cause) {
    return Status::error(ErrorCode::input, "read", path, std::move(cause));
}

Status output_error(const std::string& path, std::string cause) {
    return Status::error(ErrorCode::output, "write", path, std::move(cause));
}

// The most bytes an input may have: they are read whole into memory.
std::uint64_t input_byte_limit(const ReadOptions& o) {
    if (o.max_memory > 0) return o.max_memory;
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0)
        return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 2;
    return std::uint64_t{1} << 32;
}

std::string mib(std::uint64_t bytes) {
    return std::to_string((bytes + (1u << 20) - 1) >> 20) + " MiB";
}

// The bytes of one input, read once: the structural checks and the decoder
// both see these, never the file again.
struct InputBytes {
    std::vector<unsigned char> bytes;
    std::uint64_t hash = 0;
};

std::string sniff_format(const std::string& path, const std::vector<unsigned char>& bytes);

Status unknown_stdin_format() {
    return input_error("-",
                       "cannot tell the format of standard input (PNG, EXR, TIFF, JPEG, WebP, "
                       "JPEG 2000 or TGA)");
}

// Reads all of `fd` (at most `limit` bytes; more is an error), in blocks,
// so memory grows with what arrives. `expected` reserves room up front for
// regular files.
Status read_all(int fd, const std::string& path, std::uint64_t limit, std::size_t expected,
                std::vector<unsigned char>& out) {
    out.clear();
    out.reserve(expected);
    std::vector<unsigned char> block(std::size_t{1} << 16);
    for (;;) {
        const ssize_t k = ::read(fd, block.data(), block.size());
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) {
            const int err = errno;
            out = {};
            return input_error(path, std::string("reading failed: ") + std::strerror(err));
        }
        if (k == 0) return {};
        // Standard input of no format bumpkit reads is refused from its first
        // bytes, not read to the end (cat /dev/zero | bumpkit from-height -).
        if (path == "-" && out.size() < 18 && out.size() + static_cast<std::size_t>(k) >= 18) {
            std::vector<unsigned char> head(out);
            head.insert(head.end(), block.data(), block.data() + k);
            if (sniff_format("-", head).empty()) {
                out = {};
                return unknown_stdin_format();
            }
        }
        if (out.size() + static_cast<std::size_t>(k) > limit) {
            out = {};
            return input_error(path, std::string(path == "-" ? "standard input" : "the file") +
                                         " is larger than ReadOptions::max_memory " + mib(limit));
        }
        out.insert(out.end(), block.data(), block.data() + k);
    }
}

// Standard input ("-"), read once and kept: it can be consumed only once.
struct StdinImage {
    InputBytes data;
    Status status;
    bool loaded = false;
};

StdinImage& stdin_image() {
    static StdinImage s;
    return s;
}

Status load_stdin(const ReadOptions& o) {
    StdinImage& s = stdin_image();
    if (s.loaded) return s.status;
    s.loaded = true;
    s.status = read_all(0, "-", input_byte_limit(o), 0, s.data.bytes);
    if (s.status.ok() && s.data.bytes.empty())
        s.status = input_error("-", "standard input is empty");
    if (s.status.ok()) s.data.hash = content_hash(s.data.bytes.data(), s.data.bytes.size());
    return s.status;
}

// Reads a file's bytes through one descriptor, after checking that it is a
// non-empty regular file (so the common mistakes get a precise cause).
Status load_file(const std::string& path, const ReadOptions& o, InputBytes& in) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) {
        const int err = errno;
        if (err == ENOENT || err == ENOTDIR) return input_error(path, "no such file");
        return input_error(path, std::string("cannot open: ") + std::strerror(err));
    }
    struct stat st {};
    Status status;
    if (::fstat(fd, &st) != 0)
        status = input_error(path, std::string("cannot open: ") + std::strerror(errno));
    else if (S_ISDIR(st.st_mode))
        status = input_error(path, "is a directory, not an image file");
    else if (!S_ISREG(st.st_mode))
        status = input_error(path, "not a regular file");
    else if (st.st_size == 0)
        status = input_error(path, "empty file (0 bytes)");
    else if (static_cast<std::uint64_t>(st.st_size) > input_byte_limit(o))
        status = input_error(
            path, "the file is larger than ReadOptions::max_memory " + mib(input_byte_limit(o)));
    else
        status =
            read_all(fd, path, input_byte_limit(o), static_cast<std::size_t>(st.st_size), in.bytes);
    ::close(fd);
    if (status.ok() && in.bytes.empty()) status = input_error(path, "empty file (0 bytes)");
    if (status.ok()) in.hash = content_hash(in.bytes.data(), in.bytes.size());
    return status;
}

// A TGA header (18 bytes) as written for true-colour, grey or colour-mapped
// images, raw or RLE: what standard input, which has no name, is taken as
// TGA by. Zeros (cat /dev/zero) and text fail it.
bool looks_like_tga_header(const unsigned char* b, std::size_t n) {
    if (n < 18) return false;
    const unsigned type = b[2], map = b[1], bpp = b[16], descriptor = b[17];
    const bool known_type =
        type == 1 || type == 2 || type == 3 || type == 9 || type == 10 || type == 11;
    const bool mapped = type == 1 || type == 9;
    const unsigned width = b[12] | (b[13] << 8), height = b[14] | (b[15] << 8);
    return known_type && map == (mapped ? 1u : 0u) && width > 0 && height > 0 &&
           (bpp == 8 || bpp == 15 || bpp == 16 || bpp == 24 || bpp == 32) &&
           (descriptor & 0xc0) == 0;
}

// The format of an input, from its first bytes (TGA, which has no
// signature, from its name, or on standard input from its header); "" when
// it is none bumpkit reads.
std::string sniff_format(const std::string& path, const std::vector<unsigned char>& bytes) {
    const unsigned char* b = bytes.data();
    const std::size_t n = bytes.size();
    auto starts = [&](std::initializer_list<unsigned char> magic) {
        return n >= magic.size() && std::equal(magic.begin(), magic.end(), b);
    };
    if (detail::is_png_signature(b, n)) return "png";
    if (starts({0x76, 0x2f, 0x31, 0x01})) return "openexr";
    if (starts({'I', 'I', 42, 0}) || starts({'M', 'M', 0, 42})) return "tiff";
    if (starts({0xff, 0xd8, 0xff})) return "jpeg";
    if (n >= 12 && starts({'R', 'I', 'F', 'F'}) && std::equal(b + 8, b + 12, "WEBP")) return "webp";
    if (starts({0, 0, 0, 0x0c, 'j', 'P', ' ', ' ', 0x0d, 0x0a, 0x87, 0x0a}) ||
        starts({0xff, 0x4f, 0xff, 0x51}))
        return "jpeg2000";  // the JP2 box signature, or a raw J2K codestream
    if (path == "-") return looks_like_tga_header(b, n) ? "targa" : "";  // no name to go by
    if (starts({'B', 'M'})) return "bmp";
    if (starts({'D', 'D', 'S', ' '})) return "dds";
    if (detail::is_ktx2_signature(b, n)) return "ktx2";
    if (starts({'#', '?'})) return "hdr";
    if (n >= 2 && b[0] == 'P' && b[1] >= '1' && b[1] <= '6') return "pnm";
    if (lower_extension(path) == ".tga") return "targa";
    return {};
}

// Refuses inputs whose container layout a decoder would trust too far (see
// format_guard.hpp), and drops PNG text chunks whose inflation is unbounded.
Status check_layout(const std::string& path, const std::string& format,
                    std::vector<unsigned char>& b) {
    const detail::ReadAt read = [&](std::uint64_t off, unsigned char* dst,
                                    std::size_t n) -> std::size_t {
        if (off >= b.size()) return 0;
        n = std::min<std::size_t>(n, b.size() - static_cast<std::size_t>(off));
        std::copy_n(b.data() + off, n, dst);
        return n;
    };
    std::string problem;
    if (format == "png") {
        problem = detail::png_layout_problem(read, b.size());
        if (problem.empty()) detail::drop_png_compressed_text(b);
    } else if (format == "openexr") {
        problem = detail::exr_header_problem(read, b.size());
    } else if (format == "targa") {
        problem = detail::tga_colormap_problem(read, b.size());
    }
    return problem.empty() ? Status{} : input_error(path, problem);
}

// --- the codec table ----------------------------------------------------
//
// Which codec decodes a sniffed format and which encodes an output
// extension. A null `open` or `encode` means the OpenImageIO module does
// it (loaded on first need); an `open` that returns null with no error
// declines the file (bumpkit's PNG decoder does for palettes, interlacing,
// colour profiles: io_png.hpp), which then goes to the module too.
using OpenFn = std::unique_ptr<codec::Reader> (*)(const std::string& name,
                                                  const unsigned char* bytes, std::size_t size,
                                                  std::string& error);
using EncodeFn = bool (*)(const codec::EncodeRequest& request, std::vector<unsigned char>& out,
                          std::string& error);

struct Codec {
    std::string_view format;  // sniff_format's name
    std::initializer_list<std::string_view> extensions;
    OpenFn open;          // null: the OIIO module decodes
    EncodeFn encode;      // null: the OIIO module encodes
    bool several_images;  // one file holds several subimages
};

const Codec kCodecs[] = {
    {"png", {".png"}, detail::open_png, detail::encode_png, false},
    {"openexr", {".exr"}, detail::open_exr, detail::encode_exr, true},
    {"tiff", {".tif", ".tiff"}, nullptr, nullptr, true},
    {"jpeg", {".jpg", ".jpeg"}, nullptr, nullptr, false},
    {"targa", {".tga"}, nullptr, nullptr, false},
    {"bmp", {".bmp"}, nullptr, nullptr, false},
    {"pnm", {".ppm", ".pgm"}, nullptr, nullptr, false},
    // DDS is read by the module; DDS and KTX2 are written by
    // io_texture.cpp (encode() below), their subimages the MIP levels.
    {"dds", {".dds"}, nullptr, nullptr, true},
    {"ktx2", {".ktx2"}, detail::open_ktx2, nullptr, true},
    {"hdr", {}, nullptr, nullptr, false},
    {"webp", {}, nullptr, nullptr, false},
    {"jpeg2000", {}, nullptr, nullptr, false},
};

const Codec* codec_for_format(const std::string& format) {
    for (const Codec& c : kCodecs)
        if (c.format == format) return &c;
    return nullptr;
}

const Codec* codec_for_extension(const std::string& ext) {
    for (const Codec& c : kCodecs)
        for (std::string_view e : c.extensions)
            if (e == ext) return &c;
    return nullptr;
}

// An input opened on its bytes in memory. Members are destroyed in reverse:
// the decoder before the bytes.
struct OpenInput {
    InputBytes own;  // a file's bytes (standard input's live in stdin_image())
    const InputBytes* data = nullptr;
    std::unique_ptr<codec::Reader> in;
};

// Reads the input's bytes once, checks them and opens a decoder on them.
Status open_input(const std::string& path, const ReadOptions& o, OpenInput& oi) {
    if (path == "-") {
        if (Status s = load_stdin(o); !s) return s;
        oi.data = &stdin_image().data;  // checked in place: the same result every time
    } else if (Status s = load_file(path, o, oi.own); !s) {
        return s;
    } else {
        oi.data = &oi.own;
    }
    InputBytes& d = path == "-" ? stdin_image().data : oi.own;
    const std::string format = sniff_format(path, d.bytes);
    if (format.empty()) {
        if (path == "-") return unknown_stdin_format();
        return input_error(path,
                           "not a readable image: the content is not PNG, OpenEXR, "
                           "TIFF, JPEG, WebP, JPEG 2000, BMP, DDS, HDR or PNM (and the "
                           "name does not end in .tga)");
    }
    if (Status s = check_layout(path, format, d.bytes); !s) return s;
    const std::string name = path == "-" ? "stdin" : path;
    std::string error;
    if (const Codec* c = codec_for_format(format); c != nullptr && c->open != nullptr)
        oi.in = c->open(name, d.bytes.data(), d.bytes.size(), error);
    if (!oi.in && error.empty()) {
        codec::CodecModule* module = detail::oiio_module(error);
        if (module == nullptr) return input_error(path, error);
        oi.in = module->open(format, name, d.bytes.data(), d.bytes.size(), error);
    }
    if (!oi.in) return input_error(path, error);
    return {};
}

PixelType pixel_type_of(Sample s) {
    switch (s) {
    case Sample::u8: return PixelType::u8;
    case Sample::u16: return PixelType::u16;
    case Sample::f16: return PixelType::f16;
    default: return PixelType::f32;
    }
}

Result<ImageInfo> info_from_header(const std::string& path, const codec::Header& h,
                                   const ReadOptions& o) {
    if (h.width <= 0 || h.height <= 0)
        return input_error(path, "image has no pixels (" + std::to_string(h.width) + "x" +
                                     std::to_string(h.height) + ")");
    if (h.depth > 1) return input_error(path, "volume images are not supported");
    if (h.deep) return input_error(path, "deep images are not supported");
    if (h.format == "tiff" && h.tile_width > 0 && h.sample == Sample::f64)
        return input_error(path,
                           "tiled TIFF of 64-bit float samples is not supported (OpenImageIO 2.4 "
                           "reads it wrong); store it in strips or as 32-bit float");
    if (h.channels < 1 || h.channels > kMaxChannels)
        return input_error(path, std::to_string(h.channels) + " channels (at most " +
                                     std::to_string(kMaxChannels) + " are read)");
    const auto pixels = static_cast<std::uint64_t>(h.width) * static_cast<std::uint64_t>(h.height);
    if (pixels > o.max_pixels)
        return input_error(path, std::to_string(h.width) + "x" + std::to_string(h.height) +
                                     " exceeds ReadOptions::max_pixels " +
                                     std::to_string(o.max_pixels));
    if (const auto need = static_cast<std::uint64_t>(
            static_cast<double>(estimated_memory(h.width, h.height, h.channels)) *
            std::max(o.working_set, 1.0));
        o.max_memory > 0 && need > o.max_memory)
        return input_error(path, std::to_string(h.width) + "x" + std::to_string(h.height) +
                                     " needs about " + std::to_string(need >> 20) +
                                     " MiB, over ReadOptions::max_memory " +
                                     std::to_string(o.max_memory >> 20) + " MiB");
    ImageInfo info;
    info.width = h.width;
    info.height = h.height;
    info.channels = h.channels;
    info.alpha_channel = h.alpha_channel;
    info.mip_levels = std::max(h.mip_levels, 1);
    info.type = pixel_type_of(h.sample);
    info.format = h.format;
    info.channel_names = h.channel_names;
    info.channel_names.resize(static_cast<std::size_t>(h.channels));
    info.attributes = h.attributes;
    return info;
}

// The name whose extension picks the format: the path, or for standard
// output ("-") "stdout.<format>".
std::string format_path(const std::string& path, const WriteOptions& o) {
    return path == "-" ? "stdout." + o.format : path;
}

// Checks every output shares: not an input, not a folder, in an existing folder.
Status check_output_path(const std::string& path, const std::vector<std::string>& protected_paths) {
    for (const std::string& p : protected_paths)
        if (same_file(p, path)) return output_error(path, "refusing to overwrite an input file");
    std::error_code ec;
    const auto st = fs::status(path, ec);
    if (fs::is_directory(st)) return output_error(path, "is a directory");
    // Renaming over a FIFO or a device would replace it with a regular file.
    if (fs::exists(st) && !fs::is_regular_file(st))
        return output_error(path, "is a FIFO/device, not a regular file");
    fs::path dir = fs::path(path).parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec)) return output_error(path, "folder does not exist");
    return {};
}

Status check_output_target(const std::string& path, const WriteOptions& o) {
    if (path != "-")
        if (Status s = check_output_path(path, o.protected_paths); !s) return s;
    const auto types = storable_types(format_path(path, o));
    if (types.empty())
        return Status::error(
            ErrorCode::usage, "write", path,
            "unsupported output format (use .png, .exr, .tif, .tga, .jpg, .bmp, .dds, "
            ".ktx2)");
    if (std::find(types.begin(), types.end(), o.type) == types.end())
        return Status::error(
            ErrorCode::usage, "write", path,
            "this format cannot store WriteOptions::type " + std::string(to_string(o.type)));
    return {};
}

Sample sample_of(PixelType t) {
    switch (t) {
    case PixelType::u8: return Sample::u8;
    case PixelType::u16: return Sample::u16;
    case PixelType::f16: return Sample::f16;
    default: return Sample::f32;
    }
}

// What the codecs are asked to encode. EXR parts share their display
// window (OpenEXR requires it): level 0's size; the codec names them.
codec::EncodeRequest encode_request(const std::string& name, std::span<const PixelBuffer> images,
                                    const WriteOptions& o) {
    codec::EncodeRequest r;
    r.name = name;
    for (const PixelBuffer& px : images)
        r.images.push_back({px.width(), px.height(), px.channels(),
                            px.type() == PixelType::u8    ? Sample::u8
                            : px.type() == PixelType::u16 ? Sample::u16
                                                          : Sample::f32,
                            px.bytes(), px.row_bytes()});
    r.stored = sample_of(o.type);
    r.compression = o.compression;
    r.mip_levels = o.mip_levels;
    r.threads = o.threads;
    r.channel_names = o.channel_names;
    // No wall-clock time in outputs, so reruns are byte-identical (OIIO would
    // stamp EXR files with the current time): see reproducible_datetime().
    r.metadata = detail::write_metadata(o);
    return r;
}

// Several subimages cannot be encoded in memory with OIIO 2.4: appending a
// TIFF directory re-reads the file, which its output proxies do not allow
// (fixed upstream in OIIO PR #4300). (EXR, bumpkit's own codec, encodes
// its parts in memory.) They are encoded by name into a scratch file in a private folder
// (mkdtemp, mode 0700) beside the target, never in the system temp folder:
// no other user can place a link there or swap the content, and a full
// $TMPDIR does not matter. The scratch file is created with O_EXCL and
// O_NOFOLLOW, OIIO's writer must have written that very file (same inode),
// and it is read back through the descriptor that created it. The target
// itself is still written by write_file_atomically.
Status encode_through_scratch_file(const std::string& target, std::span<const PixelBuffer> images,
                                   const WriteOptions& o, std::vector<unsigned char>& bytes) {
    fs::path dir = fs::path(target).parent_path();
    if (dir.empty()) dir = ".";
    std::string folder = (dir / ".bumpkit-scratch-XXXXXX").string();
    if (::mkdtemp(folder.data()) == nullptr)
        return output_error(target, std::string("cannot create a scratch folder in its folder: ") +
                                        std::strerror(errno));
    const std::string ext = lower_extension(target);
    const std::string scratch = folder + "/scratch" + ext;
    const detail::PendingFile pending_folder(folder);  // removed on a signal too
    const detail::PendingFile pending_file(scratch);
    struct Cleanup {
        const std::string &file, &folder;
        int fd = -1;
        ~Cleanup() {
            ::unlink(file.c_str());
            ::rmdir(folder.c_str());
            if (fd >= 0) ::close(fd);
        }
    } cleanup{scratch, folder};
    cleanup.fd = ::open(scratch.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (cleanup.fd < 0)
        return output_error(target, std::string("cannot create a scratch file in its folder: ") +
                                        std::strerror(errno));
    std::string error;
    codec::CodecModule* module = detail::oiio_module(error);
    if (module == nullptr) return output_error(target, error);
    if (!module->encode(encode_request(scratch, images, o), nullptr, error))
        return output_error(target, error);
    struct stat by_fd {
    }, by_name{};
    if (::fstat(cleanup.fd, &by_fd) != 0 || ::lstat(scratch.c_str(), &by_name) != 0 ||
        by_fd.st_dev != by_name.st_dev || by_fd.st_ino != by_name.st_ino ||
        !S_ISREG(by_fd.st_mode) || by_fd.st_size <= 0)
        return output_error(target, "encoding failed: the scratch file was replaced or is empty");
    bytes.resize(static_cast<std::size_t>(by_fd.st_size));
    for (std::size_t at = 0; at < bytes.size();) {
        const ssize_t k =
            ::pread(cleanup.fd, bytes.data() + at, bytes.size() - at, static_cast<off_t>(at));
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0)
            return output_error(target, "encoding failed: reading the scratch file back: " +
                                            std::string(k < 0 ? std::strerror(errno) : "short"));
        at += static_cast<std::size_t>(k);
    }
    return {};
}

// Encodes `images` in memory, in the format `target` names. Encoding into
// memory first means the file itself is written by write_file_atomically,
// whose writes are all checked: some OIIO writers ignore short writes, and
// libjpeg's default error handler would exit the process on a full disk.
Status encode(const std::string& target, std::span<const PixelBuffer> images, const WriteOptions& o,
              std::vector<unsigned char>& bytes) {
    if (texture_container(target) != TextureContainer::none)
        return detail::encode_texture_file(target, images, o, bytes);
    const Codec* c = codec_for_extension(lower_extension(target));
    if (images.size() > 1 && (c == nullptr || !c->several_images))
        return Status::error(ErrorCode::usage, "write", target,
                             "this format cannot hold several images in one file (use .exr or "
                             ".tif)");
    std::string error;
    if (c != nullptr && c->encode != nullptr) {
        if (!c->encode(encode_request(target, images, o), bytes, error))
            // Out of memory is exit 3 wherever it happens (status.hpp), also
            // inside an encoder (libdeflate's allocation under a tight limit).
            return error.find("out of memory") != std::string::npos
                       ? Status::error(ErrorCode::input, "write", target, error)
                       : output_error(target, error);
        return {};
    }
    if (images.size() > 1) return encode_through_scratch_file(target, images, o, bytes);
    codec::CodecModule* module = detail::oiio_module(error);
    if (module == nullptr) return output_error(target, error);
    if (!module->encode(encode_request(target, images, o), &bytes, error))
        return output_error(target, error);
    return {};
}

}  // namespace

std::uint64_t estimated_memory(int width, int height, int channels) noexcept {
    // The float input (4 bytes a channel) plus 36 bytes a pixel: float normals,
    // the encoded output and the decoder's and encoder's buffers. Measured
    // peaks over the 130 MB start-up footprint, 4096x4096 one-channel 16-bit:
    // from-height 29 B/px, from-height then shade 39 B/px (estimate: 40).
    const auto px = static_cast<std::uint64_t>(std::max(width, 0)) *
                    static_cast<std::uint64_t>(std::max(height, 0));
    return px * (4 * static_cast<std::uint64_t>(std::max(channels, 0)) + 36);
}

std::string ImageInfo::attribute(const std::string& name) const {
    for (const auto& [n, v] : attributes)
        if (n == name) return v;
    return {};
}

Result<ImageInfo> read_image_info(const std::string& path, const ReadOptions& o) {
    const detail::ScopedIoTimer timer(detail::IoKind::read);
    try {
        OpenInput oi;
        if (Status s = open_input(path, o, oi); !s) return s;
        auto info = info_from_header(path, oi.in->header(), o);
        // DDS has no metadata: bumpkit keeps its key in the header's
        // reserved words (texture.hpp).
        if (info && info.value().format == "dds")
            if (std::string h =
                    detail::dds_stored_hash(oi.data->bytes.data(), oi.data->bytes.size());
                !h.empty())
                info.value().attributes.emplace_back("bumpkit:hash", std::move(h));
        return info;
    } catch (const std::exception& e) {
        return input_error(path, one_line(e.what()));
    }
}

namespace {

// The current subimage of an open file.
Result<LoadedImage> read_current(const std::string& path, codec::Reader& in, const ReadOptions& o) {
    auto info = info_from_header(path, in.header(), o);
    if (!info) return info.status();
    LoadedImage img;
    img.info = std::move(info).value();
    img.pixels = Image::uninitialized(img.info.width, img.info.height, img.info.channels);
    if (std::string error; !in.read_pixels(img.pixels.data(), error))
        return input_error(path, "corrupt or truncated image: " + one_line(error));
    return img;
}

// Reads subimage 0 (all = false) or every subimage.
Result<std::vector<LoadedImage>> read_images(const std::string& path, const ReadOptions& o,
                                             bool all) {
    const detail::ScopedIoTimer timer(detail::IoKind::read);
    try {
        OpenInput oi;
        if (Status s = open_input(path, o, oi); !s) return s;
        std::vector<LoadedImage> images;
        std::string ignored;  // no further subimage ends the list
        for (int i = 0; i == 0 || (all && oi.in->seek_subimage(i, ignored)); ++i) {
            auto img = read_current(path, *oi.in, o);
            if (!img) return img.status();
            img.value().info.content_hash = oi.data->hash;
            images.push_back(std::move(img).value());
        }
        return images;
    } catch (const std::bad_alloc&) {
        return input_error(path, "out of memory while reading");
    } catch (const std::exception& e) {
        return input_error(path, one_line(e.what()));
    }
}

}  // namespace

Result<std::string> read_text_file(const std::string& path, const ReadOptions& o) {
    const detail::ScopedIoTimer timer(detail::IoKind::read);
    InputBytes in;
    if (Status s = load_file(path, o, in); !s) return s;
    return std::string(reinterpret_cast<const char*>(in.bytes.data()), in.bytes.size());
}

Result<LoadedImage> read_image(const std::string& path, const ReadOptions& o) {
    auto images = read_images(path, o, false);
    if (!images) return images.status();
    return std::move(images.value().front());
}

Result<std::vector<LoadedImage>> read_image_subimages(const std::string& path,
                                                      const ReadOptions& o) {
    return read_images(path, o, true);
}

std::vector<PixelType> storable_types(const std::string& path) {
    const std::string ext = lower_extension(path);
    if (ext == ".png" || ext == ".ppm" || ext == ".pgm") return {PixelType::u8, PixelType::u16};
    if (ext == ".tif" || ext == ".tiff")
        return {PixelType::u8, PixelType::u16, PixelType::f16, PixelType::f32};
    if (ext == ".exr") return {PixelType::f16, PixelType::f32};
    if (ext == ".tga" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp") return {PixelType::u8};
    if (ext == ".dds" || ext == ".ktx2") return {PixelType::u8, PixelType::u16, PixelType::f16};
    return {};
}

std::optional<PixelType> default_output_type(PixelType input, const std::string& path) {
    const auto types = storable_types(path);
    if (types.empty()) return std::nullopt;
    // Integer inputs keep their depth; float inputs (half or float) get half.
    const PixelType preferred = is_float(input) ? PixelType::f16 : input;
    const PixelType float_order[] = {PixelType::f16, PixelType::u16, PixelType::u8};
    const PixelType int_order[] = {preferred, PixelType::f16, PixelType::u16, PixelType::u8};
    for (PixelType t : is_float(input) ? std::span<const PixelType>(float_order)
                                       : std::span<const PixelType>(int_order))
        if (std::find(types.begin(), types.end(), t) != types.end()) return t;
    return types.front();
}

std::string codec_module_identity() {
    return detail::oiio_module_identity();
}

std::string codec_module_file() {
    return detail::oiio_module_path();
}

bool same_file(const std::string& a, const std::string& b) {
    std::error_code ec;
    if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
    return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

// Image data to standard output ("-"), with checked writes.
Status write_stdout(const unsigned char* p, std::size_t n) {
    while (n > 0) {
        const ssize_t k = ::write(1, p, n);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0)
            return output_error(
                "-", std::string("writing standard output failed: ") + std::strerror(errno));
        p += k;
        n -= static_cast<std::size_t>(k);
    }
    return {};
}

namespace {

// Checks one file of a write and encodes it in memory.
Status encode_checked(const std::string& path, std::span<const PixelBuffer> images,
                      const WriteOptions& o, std::vector<unsigned char>& bytes) {
    if (Status s = check_output_target(path, o); !s) return s;
    if (images.empty())
        return Status::error(ErrorCode::internal, "write", path, "no image to write");
    for (const PixelBuffer& px : images) {
        const bool float_buffer = is_float(px.type());  // f16 buffers hold floats too
        if (float_buffer != is_float(o.type) || (!float_buffer && px.type() != o.type))
            return Status::error(ErrorCode::internal, "write", path,
                                 "buffer type does not match WriteOptions::type");
    }
    // libjpeg would print its own message and exit() on a larger image.
    if (const std::string ext = lower_extension(format_path(path, o));
        ext == ".jpg" || ext == ".jpeg")
        for (const PixelBuffer& px : images)
            if (px.width() > 65500 || px.height() > 65500)
                return output_error(
                    path, "JPEG stores at most 65500 pixels a side (this image is " +
                              std::to_string(px.width()) + "x" + std::to_string(px.height()) + ")");
    try {
        return encode(format_path(path, o), images, o, bytes);
    } catch (const std::bad_alloc&) {
        return Status::error(ErrorCode::input, "write", path, "out of memory while encoding");
    } catch (const std::exception& e) {
        return output_error(path, one_line(e.what()));
    }
}

}  // namespace

Status write_image(const std::string& path, const PixelBuffer& px, const WriteOptions& o) {
    const detail::ScopedIoTimer timer(detail::IoKind::write);
    std::vector<unsigned char> bytes;
    if (Status s = encode_checked(path, std::span<const PixelBuffer>(&px, 1), o, bytes); !s)
        return s;
    if (path == "-") return write_stdout(bytes.data(), bytes.size());
    return detail::write_file_atomically(path, bytes.data(), bytes.size());
}

Status write_images(const std::vector<ImageFile>& files) {
    const detail::ScopedIoTimer timer(detail::IoKind::write);
    std::vector<std::vector<unsigned char>> bytes(files.size());
    std::vector<detail::FileBytes> all;
    for (std::size_t i = 0; i < files.size(); ++i) {
        const ImageFile& f = files[i];
        if (f.path == "-")
            return Status::error(ErrorCode::usage, "write", f.path,
                                 "several images cannot go to standard output");
        for (std::size_t k = 0; k < i; ++k)
            if (same_file(files[k].path, f.path))
                return Status::error(ErrorCode::usage, "write", f.path,
                                     "the same file is written twice");
        if (Status s = encode_checked(f.path, f.subimages, f.options, bytes[i]); !s) return s;
        all.push_back({f.path, bytes[i].data(), bytes[i].size()});
    }
    return detail::write_files_atomically(all);
}

Image stored_samples(const PixelBuffer& px) {
    Image out = Image::uninitialized(px.width(), px.height(), px.channels());
    const int n = px.width() * px.channels();
    for (int y = 0; y < px.height(); ++y) {
        float* dst = out.view().row(y);
        for (int i = 0; i < n; ++i) {
            switch (px.type()) {
            case PixelType::u8: dst[i] = px.row<std::uint8_t>(y)[i] / 255.0f; break;
            case PixelType::u16: dst[i] = px.row<std::uint16_t>(y)[i] / 65535.0f; break;
            case PixelType::f16:
                dst[i] = static_cast<float>(Imath::half(px.row<float>(y)[i]));
                break;
            default: dst[i] = px.row<float>(y)[i]; break;
            }
        }
    }
    return out;
}

Status write_file(const std::string& path, const std::string& bytes,
                  const std::vector<std::string>& protected_paths) {
    const detail::ScopedIoTimer timer(detail::IoKind::write);
    if (Status s = check_output_path(path, protected_paths); !s) return s;
    return detail::write_file_atomically(path, reinterpret_cast<const unsigned char*>(bytes.data()),
                                         bytes.size());
}

}  // namespace bumpkit
