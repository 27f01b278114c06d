// bumpkit's own PNG codec behind io.cpp's codec table (see io_png.hpp).
#include "io_png.hpp"

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <new>

namespace bumpkit::detail {
namespace {

class PngReader final : public codec::Reader {
public:
    explicit PngReader(std::unique_ptr<PngDecoder> decoder) : decoder_(std::move(decoder)) {
        const PngHeader& h = decoder_->header();
        header_.format = "png";
        header_.width = h.width;
        header_.height = h.height;
        header_.channels = h.channels;
        header_.alpha_channel = h.channels == 2 ? 1 : (h.channels == 4 ? 3 : -1);
        header_.sample = h.bit_depth == 16 ? codec::Sample::u16 : codec::Sample::u8;
        header_.channel_names = png_channel_names(h.channels);
        for (const PngText& t : h.text)
            header_.attributes.emplace_back(t.key, t.value);
    }
    const codec::Header& header() const override { return header_; }
    bool read_pixels(float* data, std::string& error) override {
        if (read_) {
            error = "the image was read already";
            return false;
        }
        read_ = true;
        if (Status s = decoder_->read_all(data, Execution{}); !s) {
            // The reader's caller words out of memory as such (io.cpp).
            if (s.cause().rfind("out of memory", 0) == 0) throw std::bad_alloc();
            error = s.cause();
            return false;
        }
        return true;
    }
    bool seek_subimage(int index, std::string&) override { return index == 0; }

private:
    std::unique_ptr<PngDecoder> decoder_;
    codec::Header header_;
    bool read_ = false;
};

}  // namespace

std::string reproducible_datetime() {
    const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
    if (epoch == nullptr || *epoch == '\0') return {};
    char* end = nullptr;
    const long long seconds = std::strtoll(epoch, &end, 10);
    if (end == epoch || *end != '\0' || seconds < 0) return {};
    const auto t = static_cast<std::time_t>(seconds);
    std::tm utc{};
    gmtime_r(&t, &utc);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &utc);
    return buf;
}

std::vector<std::pair<std::string, std::string>> write_metadata(const WriteOptions& options) {
    std::vector<std::pair<std::string, std::string>> m;
    m.emplace_back("DateTime", reproducible_datetime());
    m.insert(m.end(), options.metadata.begin(), options.metadata.end());
    return m;
}

PngWriteOptions png_write_options(const std::vector<std::pair<std::string, std::string>>& metadata,
                                  int compression, const Execution& exec) {
    PngWriteOptions p;
    p.level = compression < 0 ? 6 : std::min(compression, 9);
    p.exec = exec;
    for (const auto& [key, value] : metadata)
        p.text.push_back({key, value});
    return p;
}

std::vector<std::string> png_channel_names(int channels) {
    switch (channels) {
    case 1: return {"Y"};
    case 2: return {"Y", "A"};
    case 3: return {"R", "G", "B"};
    case 4: return {"R", "G", "B", "A"};
    default: return {};
    }
}

std::unique_ptr<codec::Reader> open_png(const std::string&, const unsigned char* bytes,
                                        std::size_t size, std::string& error) {
    error.clear();
    auto decoder = std::make_unique<PngDecoder>();
    if (Status s = decoder->open(bytes, size); !s) {
        error = s.cause();
        return nullptr;
    }
    // Declined (not an error): OpenImageIO reads it.
    if (!decoder->supported_fast() || !decoder->header().text_complete) return nullptr;
    return std::make_unique<PngReader>(std::move(decoder));
}

bool encode_png(const codec::EncodeRequest& request, std::vector<unsigned char>& out,
                std::string& error) {
    if (request.images.size() != 1 || request.images[0].sample == codec::Sample::f32 ||
        request.stored != request.images[0].sample) {
        error = "PNG stores one 8- or 16-bit image";
        return false;
    }
    const codec::Plane& p = request.images[0];
    PngEncoder enc;
    out.clear();
    const Status s = [&]() -> Status {
        if (Status st =
                enc.begin(p.width, p.height, p.channels, p.sample == codec::Sample::u8 ? 8 : 16,
                          png_write_options(request.metadata, request.compression,
                                            Execution{request.threads, {}}),
                          [&out](const unsigned char* b, std::size_t n) {
                              out.insert(out.end(), b, b + n);
                              return Status{};
                          });
            !st)
            return st;
        const auto* rows = static_cast<const unsigned char*>(p.data);
        const std::size_t packed = static_cast<std::size_t>(p.width) *
                                   static_cast<std::size_t>(p.channels) *
                                   (p.sample == codec::Sample::u8 ? 1u : 2u);
        if (p.row_bytes == packed) {
            if (Status st = enc.write_rows(p.height, rows); !st) return st;
            return enc.finish();
        }
        for (int y = 0; y < p.height; ++y)
            if (Status st = enc.write_rows(1, rows + static_cast<std::size_t>(y) * p.row_bytes);
                !st)
                return st;
        return enc.finish();
    }();
    if (!s) error = s.cause();
    return s.ok();
}

}  // namespace bumpkit::detail
