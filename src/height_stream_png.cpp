// The PNG ends of a streamed from-height (see height_stream_png.hpp).
//
// Both ends go through bumpkit's PNG codec (png_codec.hpp) with the options
// write_image() uses for a PNG (png_write_options, io_png.hpp), so a streamed
// output is byte for byte the whole-image one.
#include "height_stream_png.hpp"

#include "height_kernels.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "format_guard.hpp"

#include "bumpkit/content_hash.hpp"
#include "io_png.hpp"
#include "png_codec.hpp"

namespace bumpkit::detail {

std::optional<PngPeek> peek_png(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return std::nullopt;
    unsigned char b[33];
    std::size_t got = 0;
    while (got < sizeof b) {
        const ssize_t k = ::read(fd, b + got, sizeof b - got);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) break;
        got += static_cast<std::size_t>(k);
    }
    ::close(fd);
    if (got < sizeof b || !is_png_signature(b, got) || std::memcmp(b + 12, "IHDR", 4) != 0)
        return std::nullopt;
    auto be32 = [&](int at) {
        return static_cast<std::uint32_t>(b[at]) << 24 |
               static_cast<std::uint32_t>(b[at + 1]) << 16 |
               static_cast<std::uint32_t>(b[at + 2]) << 8 | static_cast<std::uint32_t>(b[at + 3]);
    };
    const std::uint32_t w = be32(16), h = be32(20);
    if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu) return std::nullopt;
    PngPeek p;
    p.width = static_cast<int>(w);
    p.height = static_cast<int>(h);
    p.bit_depth = b[24];
    const int colour = b[25];
    p.channels = colour == 0 ? 1 : colour == 2 ? 3 : colour == 3 ? 1 : colour == 4 ? 2 : 4;
    p.paletted = colour == 3;
    p.interlaced = b[28] != 0;
    return p;
}

Status write_png_streamed(RowSource& rows, const HeightToNormalOptions& normal, PixelType type,
                          const std::string& path, const WriteOptions& options,
                          StreamStats* stats) {
    AtomicFileWriter file;  // removed unless committed
    if (Status s = file.open(path, options.protected_paths); !s) return s;
    auto sink = png_row_sink(file, path, rows.width(), rows.height(),
                             normal_output_channels(normal), type, options, normal.exec);
    if (!sink) return sink.status();
    if (Status s = height_to_normal_stream(rows, normal, type, *sink.value(), stats); !s) return s;
    if (Status s = sink.value()->finish(); !s) return s;
    return file.commit();
}

namespace {

Status input_error(const std::string& path, const std::string& cause) {
    return Status::error(ErrorCode::input, "read", path, cause);
}

// The file's bytes, read once (the checks, the hash and the decoder all see
// these). TODO(lead): for inputs over ~400 MB, see the report: a pull API
// on PngDecoder would let the bytes stream through a small buffer instead.
Result<std::vector<unsigned char>> read_all(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return input_error(path, std::strerror(errno));
    std::vector<unsigned char> bytes;
    struct stat st {};
    if (::fstat(fd, &st) == 0 && st.st_size > 0)
        bytes.reserve(static_cast<std::size_t>(st.st_size));
    unsigned char buf[1 << 16];
    for (;;) {
        const ssize_t k = ::read(fd, buf, sizeof buf);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) {
            const int err = errno;
            ::close(fd);
            return input_error(path, std::strerror(err));
        }
        if (k == 0) break;
        bytes.insert(bytes.end(), buf, buf + k);
    }
    ::close(fd);
    return bytes;
}

class PngRows final : public RowSource {
public:
    PngRows(std::vector<unsigned char> bytes, std::string path)
        : bytes_(std::move(bytes)), path_(std::move(path)) {}
    Status open() {
        decoder_ = std::make_unique<PngDecoder>();
        return tag(decoder_->open(bytes_.data(), bytes_.size()));
    }
    const PngHeader& header() const { return decoder_->header(); }
    bool supported_fast() const { return decoder_->supported_fast(); }
    int width() const override { return header().width; }
    int height() const override { return header().height; }
    int channels() const override { return header().channels; }
    Status read_rows(int count, float* dst) override {
        Status s = decoder_->read_rows(count, dst);
        // Worded as a whole-image read words it (io.cpp's read_current).
        if (!s && s.code() == ErrorCode::input && s.cause().rfind("out of memory", 0) != 0)
            s = Status::error(ErrorCode::input, "", "", "corrupt or truncated image: " + s.cause());
        return tag(std::move(s));
    }
    Status restart() override { return open(); }  // a second pass over the same bytes

private:
    // Decoder errors have no file name: the input's.
    Status tag(Status s) const {
        if (s.ok() || !s.file().empty()) return s;
        return Status::error(
            s.code() == ErrorCode::internal ? ErrorCode::internal : ErrorCode::input, "read", path_,
            s.cause());
    }
    std::vector<unsigned char> bytes_;
    std::string path_;
    std::unique_ptr<PngDecoder> decoder_;
};

class PngRowSink final : public EncodedRowSink {
public:
    Status begin(AtomicFileWriter& file, const std::string& path, int w, int h, int c,
                 PixelType type, const WriteOptions& o, const Execution& exec) {
        path_ = path;
        // The mapping write_image() uses, so both paths write the same bytes.
        const PngWriteOptions p = png_write_options(write_metadata(o), o.compression, exec);
        return tag(encoder_.begin(
            w, h, c, type == PixelType::u8 ? 8 : 16, p,
            [&file](const unsigned char* bytes, std::size_t n) { return file.append(bytes, n); }));
    }
    Status write_rows(int count, const void* rows) override {
        return tag(encoder_.write_rows(count, rows));
    }
    Status finish() override { return tag(encoder_.finish()); }

private:
    // Encoder errors have no file name: the output's (the writer's own
    // errors name it already).
    Status tag(Status s) const {
        if (s.ok() || !s.file().empty()) return s;
        return Status::error(s.code() == ErrorCode::ok ? ErrorCode::internal : s.code(), "write",
                             path_, s.cause());
    }
    std::string path_;
    PngEncoder encoder_;
};

}  // namespace

Result<std::optional<StreamedInput>> open_streamed_png(const std::string& path,
                                                       const ReadOptions& read) {
    auto bytes = read_all(path);
    if (!bytes) return bytes.status();
    std::vector<unsigned char>& b = bytes.value();
    if (!is_png_signature(b.data(), b.size())) return std::optional<StreamedInput>{};
    const ReadAt at = [&b](std::uint64_t offset, unsigned char* dst, std::size_t n) {
        if (offset >= b.size()) return std::size_t{0};
        const std::size_t k = std::min<std::size_t>(n, b.size() - offset);
        std::memcpy(dst, b.data() + offset, k);
        return k;
    };
    if (const std::string problem = png_layout_problem(at, b.size()); !problem.empty())
        return input_error(path, problem);
    StreamedInput in;
    in.info.content_hash = content_hash(b.data(), b.size());  // before any chunk is dropped
    drop_png_compressed_text(b);
    in.file_bytes = b.size();
    auto rows = std::make_unique<PngRows>(std::move(b), path);
    if (Status s = rows->open(); !s) return s;
    if (!rows->supported_fast()) return std::optional<StreamedInput>{};
    const auto pixels =
        static_cast<std::uint64_t>(rows->width()) * static_cast<std::uint64_t>(rows->height());
    if (pixels > read.max_pixels)
        return input_error(
            path, std::to_string(rows->width()) + "x" + std::to_string(rows->height()) +
                      " exceeds ReadOptions::max_pixels " + std::to_string(read.max_pixels));
    in.info.width = rows->width();
    in.info.height = rows->height();
    in.info.channels = rows->channels();
    in.info.alpha_channel = rows->channels() == 2 ? 1 : rows->channels() == 4 ? 3 : -1;
    in.info.type = rows->header().bit_depth == 16 ? PixelType::u16 : PixelType::u8;
    in.info.format = "png";
    for (const PngText& t : rows->header().text)
        in.info.attributes.emplace_back(t.key, t.value);
    // TODO(lead): channel_names as read_image gives them (not used by from-height).
    in.rows = std::move(rows);
    return std::optional<StreamedInput>{std::move(in)};
}

Result<std::unique_ptr<EncodedRowSink>> png_row_sink(AtomicFileWriter& file,
                                                     const std::string& path, int width, int height,
                                                     int channels, PixelType type,
                                                     const WriteOptions& options,
                                                     const Execution& exec) {
    auto sink = std::make_unique<PngRowSink>();
    if (Status s = sink->begin(file, path, width, height, channels, type, options, exec); !s)
        return s;
    return std::unique_ptr<EncodedRowSink>(std::move(sink));
}

}  // namespace bumpkit::detail
