// bumpkit: reading and writing image files.
//
// This is the only part of bumpkit that touches files. OpenEXR is read and
// written by bumpkit itself; the other formats (PNG, TIFF, JPEG, TGA, BMP,
// DDS, HDR, PNM) through OpenImageIO, in a module (bumpkit_oiio.so) loaded
// on the first read or write that needs it: a missing or broken module is an
// input error (or an output error for a write) naming the file and the
// module path looked for. $BUMPKIT_OIIO_MODULE names the module file.
// Conventions:
// - Pixel values are read raw: no colour conversion, no gamma, and alpha is
//   never premultiplied or un-premultiplied (OIIO's default for PNG and TGA is
//   turned off on read and on write), because normal, height and gloss maps
//   are data.
// - Integer samples read as code / max, so 8- and 16-bit inputs keep every
//   bit; the original sample type is reported in ImageInfo::type.
// - The first subimage and MIP level is read.
// - Each read takes the input's bytes once, into memory: the structural checks
//   (format_guard) and the decoder see the same bytes, so swapping the file
//   in between changes nothing. PNG zTXt and compressed iTXt chunks are
//   dropped before the decoder sees them (bumpkit's own metadata is tEXt).
// - The path "-" reads standard input (PNG, EXR, TIFF or JPEG, told by their
//   magic bytes; read once per process) or writes standard output
//   (WriteOptions::format names the format).
// - Writes are atomic: a temporary file in the target folder, renamed over the
//   target only after the image was completely written. A failed write leaves
//   no partial file and leaves an existing target untouched. A target that is
//   a FIFO or a device is refused. Nothing is written to the system temp
//   folder.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"
#include "bumpkit/texture.hpp"

namespace bumpkit {

/// Largest image (width x height) read unless the caller raises it: 2^30.
inline constexpr std::uint64_t kDefaultMaxPixels = std::uint64_t{1} << 30;
/// Most channels an input may have.
inline constexpr int kMaxChannels = 64;

struct ImageInfo {
    int width = 0;
    int height = 0;
    int channels = 0;
    int alpha_channel = -1;          ///< index of the alpha channel, -1 if none
    PixelType type = PixelType::u8;  ///< closest PixelType of the stored samples
    std::string format;              ///< OIIO format name: "png", "openexr", ...
    std::vector<std::string> channel_names;
    /// MIP levels of a MIP-mapped file (tiled EXR, TIFF, DDS; 1: none).
    /// read_image reads level 0, read_image_subimages every level.
    int mip_levels = 1;
    /// String-valued metadata of the file (name, value), e.g. provenance.
    std::vector<std::pair<std::string, std::string>> attributes;
    /// XXH3-64 of the exact bytes the image was decoded from (file or
    /// standard input); 0 from read_image_info.
    std::uint64_t content_hash = 0;

    /// The value of attribute `name`, or "" when absent.
    std::string attribute(const std::string& name) const;
};

struct ReadOptions {
    std::uint64_t max_pixels =
        kDefaultMaxPixels;  ///< checked from the header, before any pixel is read
    /// Refuse inputs whose estimated_memory() exceeds this many bytes (0 = no
    /// limit), and files or standard input larger than this (they are read
    /// whole into memory; with 0, larger than half the physical memory).
    std::uint64_t max_memory = 0;
    /// The caller's peak as a multiple of estimated_memory() (a stage that
    /// keeps copies: blend 2.25, convert 1.75, ...), for the max_memory check.
    double working_set = 1.0;
};

/// Bytes a load of a width x height x channels file needs at peak: the float
/// image plus decode buffers and the working copies a typical stage makes.
[[nodiscard]] std::uint64_t estimated_memory(int width, int height, int channels) noexcept;

struct LoadedImage {
    Image pixels;
    ImageInfo info;
};

/// Reads the header only (size, channels, type, metadata), checking limits.
Result<ImageInfo> read_image_info(const std::string& path, const ReadOptions& options = {});

/// Reads the whole image as float samples (see conventions above).
Result<LoadedImage> read_image(const std::string& path, const ReadOptions& options = {});

/// The bytes of a (text) file, with read_image's checks and limits (no
/// such file, a folder, empty, over max_memory): how the CLI hands files
/// that are not images (shade --auto-table) to the library as data.
Result<std::string> read_text_file(const std::string& path, const ReadOptions& options = {});

struct WriteOptions {
    /// Stored sample type. Must match the buffer: u8 and u16 buffers are
    /// written as is; f32 buffers as f32 or rounded to f16.
    PixelType type = PixelType::u8;
    /// Compression effort where the format has one (PNG zlib level 0-9,
    /// EXR/TIFF zip level); -1 uses the format's default (PNG: 6).
    int compression = -1;
    /// Metadata written where the format allows (PNG text chunks, TIFF and
    /// EXR attributes): provenance such as ("Software", "bumpkit 0.1.0").
    std::vector<std::pair<std::string, std::string>> metadata;
    /// Files this write must never replace (the inputs of the run).
    std::vector<std::string> protected_paths;
    /// Channel names (default R, G, B, A by count).
    std::vector<std::string> channel_names;
    /// Threads the encoder may use (0 = all cores). The bytes written do not
    /// depend on it.
    int threads = 0;
    /// Format ("png", "exr", "tif", ...) when writing to standard output
    /// (path "-"), where no extension says it.
    std::string format;
    /// Several images in one .exr or .tif are the MIP levels of one image
    /// (level 0 first, sizes max(1, n >> k)): a MIP-mapped file (tiled EXR
    /// with MIPMAP_LEVELS, which holds the full chain to 1x1; TIFF
    /// reduced-resolution pages) that texture tools and renderers read as
    /// levels. false: one subimage each (EXR parts level0, level1, ...; TIFF
    /// pages).
    bool mip_levels = false;
    /// .dds and .ktx2 outputs (texture.hpp): the subimages are the MIP
    /// levels; stored as `texture.format` when texture_format_set, else as
    /// the buffer is (8-bit r8/rg8/rgba8, 16-bit r16/rg16/rgba16, half and
    /// float rgba16f; 3 channels get an opaque alpha).
    bool texture_format_set = false;
    TextureOptions texture;
};

/// Sample types the format chosen by `path`'s extension can store, best
/// first. Unknown extensions give an empty list.
std::vector<PixelType> storable_types(const std::string& path);

/// The stored type an output gets when none is requested: 8-bit inputs give
/// 8-bit, 16-bit give 16-bit (never squeezed through 8 bits), half and float
/// give half. Where the format cannot store that: half, then 16-bit, then
/// 8-bit, the first it can. Empty when the format is unknown.
std::optional<PixelType> default_output_type(PixelType input, const std::string& path);

/// Writes atomically (see above). Refuses to write over a protected path.
Status write_image(const std::string& path, const PixelBuffer& pixels, const WriteOptions& options);

/// One file of write_images: its subimages in order (several need a
/// format that holds them: .exr parts, .tif pages; named level0, level1, ...
/// where the format names them) and its options.
struct ImageFile {
    std::string path;
    std::vector<PixelBuffer> subimages;
    WriteOptions options;
};

/// Writes several files, all or none: every file is checked and encoded in
/// memory first, then written to temporaries that are renamed over the
/// targets only when all were written (see write_image). The old targets are
/// kept aside (hard links) until every new file is in place: a failed rename,
/// or a signal during the renames, puts the old set back byte for byte and
/// removes the files that did not exist before. Standard output is refused.
/// Several subimages in one TIFF are encoded through a scratch file in a
/// private folder (mkdtemp) beside the target, never in the system temp
/// folder (EXR parts are encoded in memory). read_image reads the first subimage;
/// read_image_subimages all.
Status write_images(const std::vector<ImageFile>& files);

/// Every subimage of a file (levels of a MIP file written by write_images;
/// in a MIP-mapped file its MIP levels), each as read_image reads the first. The limits apply to
/// each.
Result<std::vector<LoadedImage>> read_image_subimages(const std::string& path,
                                                      const ReadOptions& options = {});

/// The float samples reading a written `pixels` back would give (what
/// read_image returns): code / max for integer types, floats rounded to half
/// for f16, floats as they are for f32. For measuring storage error without
/// a file.
Image stored_samples(const PixelBuffer& pixels);

/// Writes a text or binary file atomically (same guarantees as write_image),
/// refusing to replace any of `protected_paths`.
Status write_file(const std::string& path, const std::string& bytes,
                  const std::vector<std::string>& protected_paths = {});

/// Removes the temporary files of writes in progress in this process. Safe
/// to call from a signal handler or an exit handler (no locks, no
/// allocation): the CLI calls it on SIGINT/SIGTERM and on unexpected exits.
void remove_pending_temp_files() noexcept;

/// Removes the temporary files that writes of processes no longer running
/// left in `folder` (not its subfolders): regular files named exactly
/// ".<name>.bumpkit-tmp-<pid>-<n>" whose <pid> is no live process here
/// (kill(pid, 0) fails with ESRCH) and whose status did not change for
/// `min_age_seconds` (a process on another host sharing the folder is not
/// seen by kill(); its files in use keep changing). Never touches this
/// process's or another live local process's temporaries, nor any other
/// file. Returns how many it removed.
std::size_t remove_stale_temp_files(const std::string& folder,
                                    long min_age_seconds = 3600) noexcept;

/// What identifies the image codecs outside libbumpkit, for cache keys:
/// the GNU build IDs of the OpenImageIO module file (bumpkit_oiio.so, the
/// one a read or write would load) and of the OpenImageIO libraries it was
/// linked with, read from the files without loading them; "none" when no
/// module is found.
std::string codec_module_identity();

/// The OpenImageIO module file a read or write would load (absolute when
/// found beside the library or installed), "" when none is found.
std::string codec_module_file();

/// True when both paths name the same existing file, or the same path.
bool same_file(const std::string& a, const std::string& b);

}  // namespace bumpkit
