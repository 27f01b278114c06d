// The texture containers in io.cpp's codec table (see io_texture.hpp).
#include "io_texture.hpp"

#include <algorithm>
#include <cstring>

#include "bumpkit/texture.hpp"

namespace bumpkit::detail {
namespace {

// Levels are inflated and decoded in read_pixels, after io.cpp has checked
// the header against --max-pixels and --max-memory.
class Ktx2Reader final : public codec::Reader {
public:
    Ktx2Reader(const unsigned char* bytes, Ktx2Layout layout)
        : bytes_(bytes), layout_(std::move(layout)) {
        set_level(0);
    }
    const codec::Header& header() const override { return h_; }
    bool read_pixels(float* data, std::string& error) override {
        Texture one;
        one.format = layout_.shape.format;
        one.levels.resize(1);
        Image im;
        if (Status s = ktx2_level(bytes_, layout_, level_, one.levels[0]); !s) {
            error = s.cause();
            return false;
        }
        if (Status s = texture_level_image(one, 0, im); !s) {
            error = s.cause();
            return false;
        }
        std::copy(im.data(), im.data() + im.sample_count(), data);
        return true;
    }
    bool seek_subimage(int index, std::string& /*error*/) override {
        if (index < 0 || static_cast<std::size_t>(index) >= layout_.shape.levels.size())
            return false;
        set_level(index);
        return true;
    }

private:
    void set_level(int k) {
        level_ = k;
        const Texture& t = layout_.shape;
        const TextureLevel& l = t.levels[static_cast<std::size_t>(k)];
        h_ = {};
        h_.format = "ktx2";
        h_.width = l.width;
        h_.height = l.height;
        h_.channels = texture_channels(t.format);
        h_.mip_levels = static_cast<int>(t.levels.size());
        switch (t.format) {
        case TextureFormat::r16:
        case TextureFormat::rg16:
        case TextureFormat::rgba16: h_.sample = codec::Sample::u16; break;
        case TextureFormat::rgba16f: h_.sample = codec::Sample::f16; break;
        default: h_.sample = codec::Sample::u8; break;
        }
        if (h_.channels == 4) h_.alpha_channel = 3;
        const char* names[] = {"R", "G", "B", "A"};
        for (int c = 0; c < h_.channels; ++c)
            h_.channel_names.emplace_back(names[c]);
        h_.attributes = t.metadata;
        h_.attributes.emplace_back("bumpkit:texture_format", std::string(to_string(t.format)));
    }
    const unsigned char* bytes_;
    Ktx2Layout layout_;
    int level_ = 0;
    codec::Header h_;
};

TextureFormat buffer_format(const PixelBuffer& px) {
    const int c = px.channels();
    switch (px.type()) {
    case PixelType::u8:
        return c == 1 ? TextureFormat::r8 : c == 2 ? TextureFormat::rg8 : TextureFormat::rgba8;
    case PixelType::u16:
        return c == 1 ? TextureFormat::r16 : c == 2 ? TextureFormat::rg16 : TextureFormat::rgba16;
    default: return TextureFormat::rgba16f;
    }
}

}  // namespace

bool is_ktx2_signature(const unsigned char* b, std::size_t n) noexcept {
    static constexpr unsigned char id[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32,
                                             0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
    return n >= 12 && std::memcmp(b, id, 12) == 0;
}

std::unique_ptr<codec::Reader> open_ktx2(const std::string& /*name*/, const unsigned char* bytes,
                                         std::size_t size, std::string& error) {
    Ktx2Layout layout;
    if (Status s = parse_ktx2(bytes, size, layout); !s) {
        error = s.cause();
        return nullptr;
    }
    return std::make_unique<Ktx2Reader>(bytes, std::move(layout));
}

Status encode_texture_file(const std::string& target, std::span<const PixelBuffer> images,
                           const WriteOptions& o, std::vector<unsigned char>& bytes) {
    if (images.empty()) return Status::error(ErrorCode::internal, "write", target, "no image");
    TextureOptions topt = o.texture;
    if (!o.texture_format_set) topt.format = buffer_format(images.front());
    if (topt.exec.threads == 0) topt.exec.threads = o.threads;
    std::vector<Image> samples;
    samples.reserve(images.size());
    std::vector<ConstImageView> views;
    for (const PixelBuffer& px : images) {
        samples.push_back(stored_samples(px));
        views.push_back(samples.back().view());
    }
    Texture t;
    if (Status s = make_texture(views, topt, t); !s)
        return Status::error(s.code(), "write", target, s.cause());
    t.metadata = o.metadata;
    std::vector<std::uint8_t> out;
    if (Status s = encode_texture(t, texture_container(target), topt, out); !s)
        return Status::error(s.code(), "write", target, s.cause());
    bytes.assign(out.begin(), out.end());
    return {};
}

std::string dds_stored_hash(const unsigned char* b, std::size_t n) {
    // magic (4) + size, flags, height, width, pitch, depth, mips (28): reserved1 at 32.
    if (n < 128 || std::memcmp(b, "DDS ", 4) != 0 || std::memcmp(b + 32, "BKH1", 4) != 0) return {};
    std::string h(reinterpret_cast<const char*>(b + 36), 16);
    for (const char c : h)
        if (!std::isxdigit(static_cast<unsigned char>(c))) return {};
    return h;
}

}  // namespace bumpkit::detail
