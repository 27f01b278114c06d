#include "format_guard.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <vector>

namespace bumpkit::detail {
namespace {

constexpr std::array<unsigned char, 8> kPngSignature{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
constexpr std::uint64_t kPngMaxChunk = 0x7fffffffu;  // PNG spec: lengths are below 2^31

std::uint32_t be32(const unsigned char* p) noexcept {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           std::uint32_t{p[3]};
}

std::uint32_t le16(const unsigned char* p) noexcept {
    return std::uint32_t{p[0]} | (std::uint32_t{p[1]} << 8);
}

/// Sequential reads through a ReadAt in 64 KiB blocks.
class Stream {
public:
    Stream(const ReadAt& read, std::uint64_t pos, std::uint64_t size)
        : read_(read), pos_(pos), size_(size) {}
    /// The next byte, or -1 at the end of the data.
    int next() {
        if (at_ == have_) {
            if (pos_ >= size_) return -1;
            buf_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(65536, size_ - pos_)));
            have_ = read_(pos_, buf_.data(), buf_.size());
            at_ = 0;
            pos_ += have_;
            if (have_ == 0) {
                pos_ = size_;
                return -1;
            }
        }
        return buf_[at_++];
    }

private:
    const ReadAt& read_;
    std::uint64_t pos_, size_;
    std::vector<unsigned char> buf_;
    std::size_t at_ = 0, have_ = 0;
};

}  // namespace

bool is_png_signature(const unsigned char* bytes, std::size_t n) noexcept {
    if (n < kPngSignature.size()) return false;
    for (std::size_t i = 0; i < kPngSignature.size(); ++i)
        if (bytes[i] != kPngSignature[i]) return false;
    return true;
}

std::string png_layout_problem(const ReadAt& read, std::uint64_t size) {
    std::uint64_t pos = kPngSignature.size();
    // Each step advances at least 12 bytes, so the walk ends within size/12 steps.
    while (pos < size) {
        unsigned char head[8];
        if (size - pos < 12 || read(pos, head, 8) != 8)
            return "truncated PNG: the file ends inside the chunk header at byte " +
                   std::to_string(pos);
        const std::uint64_t length = be32(head);
        std::string type(reinterpret_cast<const char*>(head + 4), 4);
        for (const char c : type)
            if (!std::isalpha(static_cast<unsigned char>(c)))
                return "corrupt PNG: the chunk at byte " + std::to_string(pos) +
                       " has no valid type (4 ASCII letters)";
        if (length > kPngMaxChunk)
            return "corrupt PNG: chunk '" + type + "' at byte " + std::to_string(pos) + " claims " +
                   std::to_string(length) + " bytes (the limit is 2^31 - 1)";
        if (length + 12 > size - pos)
            return "truncated PNG: chunk '" + type + "' at byte " + std::to_string(pos) +
                   " claims " + std::to_string(length) + " bytes, the file ends " +
                   std::to_string(size - pos - 8) + " bytes later";
        if (type == "IEND") break;
        pos += length + 12;
    }
    return {};
}

std::size_t drop_png_compressed_text(std::vector<unsigned char>& png) {
    if (!is_png_signature(png.data(), png.size())) return 0;
    std::size_t in = kPngSignature.size(), out = in, dropped = 0;
    while (in + 12 <= png.size()) {
        const std::uint64_t length = be32(png.data() + in);
        if (length + 12 > png.size() - in) break;  // not sound: left to the decoder
        const std::size_t chunk = static_cast<std::size_t>(length) + 12;
        const unsigned char* type = png.data() + in + 4;
        const unsigned char* data = type + 4;
        const bool end = std::equal(type, type + 4, "IEND");
        bool drop = std::equal(type, type + 4, "zTXt");
        if (std::equal(type, type + 4, "iTXt")) {
            // keyword, NUL, compression flag: the flag is 1 for compressed text
            const auto key = static_cast<std::size_t>(std::find(data, data + length, 0) - data);
            drop = key + 1 >= length || data[key + 1] != 0;
        }
        if (drop) {
            ++dropped;
        } else {
            std::memmove(png.data() + out, png.data() + in, chunk);
            out += chunk;
        }
        in += chunk;
        if (end) break;
    }
    if (dropped == 0) return 0;
    std::memmove(png.data() + out, png.data() + in, png.size() - in);  // anything after IEND
    png.resize(out + png.size() - in);
    return dropped;
}

std::string exr_header_problem(const ReadAt& read, std::uint64_t size) {
    unsigned char head[8];
    if (size < 8 || read(0, head, 8) != 8) return {};
    const bool multipart = (head[5] & 0x10) != 0;  // version flags, bit 12
    // Names are at most 31 bytes, or 255 with the long-names flag; OpenEXR
    // 3.1 reads up to 255 either way, so that is the limit walked here (a
    // 37-byte name in a short-names file still reached the decoder, found by
    // fuzz_image_read).
    constexpr std::size_t max_name = 255;
    std::uint64_t pos = 8;
    Stream in(read, pos, size);
    // Reads a NUL-terminated name of at most max_name bytes; false at the end.
    auto name = [&](std::string& out) {
        out.clear();
        for (;;) {
            const int c = in.next();
            if (c < 0) return false;
            ++pos;
            if (c == 0) return true;
            if (out.size() >= max_name) return false;
            out += static_cast<char>(c);
        }
    };
    for (int part = 0;; ++part) {
        std::string attr, type;
        int attributes = 0;
        for (;;) {
            if (!name(attr)) {
                if (attr.size() < max_name) return {};  // truncated: the decoder says so
                return "corrupt OpenEXR header: an attribute name longer than 255 bytes";
            }
            if (attr.empty()) break;  // end of this header
            if (!name(type)) {
                if (type.size() < max_name) return {};
                return "corrupt OpenEXR header: attribute '" + attr +
                       "' has a type name longer than 255 bytes";
            }
            unsigned char b[4];
            for (auto& c : b) {
                const int v = in.next();
                if (v < 0) return {};
                c = static_cast<unsigned char>(v);
            }
            pos += 4;
            const std::int64_t length = static_cast<std::int32_t>(
                std::uint32_t{b[0]} | (std::uint32_t{b[1]} << 8) | (std::uint32_t{b[2]} << 16) |
                (std::uint32_t{b[3]} << 24));
            if (length < 0 || static_cast<std::uint64_t>(length) > size - pos)
                return "corrupt OpenEXR header: attribute '" + attr + "' (" + type + ") claims " +
                       std::to_string(length) + " bytes, the file has " +
                       std::to_string(size - pos) + " left";
            for (std::int64_t k = 0; k < length; ++k)
                if (in.next() < 0) return {};
            pos += static_cast<std::uint64_t>(length);
            ++attributes;
        }
        // A multi-part file ends its list of headers with an empty one.
        if (!multipart || attributes == 0) break;
    }
    return {};
}

std::string tga_colormap_problem(const ReadAt& read, std::uint64_t size) {
    unsigned char h[18];
    if (size < 18 || read(0, h, 18) != 18) return {};
    const unsigned type = h[2];
    if (type != 1 && type != 9) return {};
    const std::uint32_t first = le16(h + 3), length = le16(h + 5), entry_bits = h[7];
    const std::uint32_t bits = h[16];
    if (h[1] != 1 || length == 0)
        return "corrupt TGA: colour-mapped image (type " + std::to_string(type) +
               ") without a colour map";
    if (bits != 8 && bits != 16)
        return "corrupt TGA: colour indices of " + std::to_string(bits) +
               " bits (8 or 16 are defined)";
    const std::uint64_t texels = std::uint64_t{le16(h + 12)} * le16(h + 14);
    const std::uint64_t start =
        18 + std::uint64_t{h[0]} + std::uint64_t{length} * ((entry_bits + 7) / 8);
    Stream in(read, start, size);
    auto index = [&]() -> std::int64_t {
        const int lo = in.next();
        if (lo < 0) return -1;
        if (bits == 8) return lo;
        const int hi = in.next();
        return hi < 0 ? -1 : lo | (hi << 8);
    };
    auto check = [&](std::int64_t v, std::uint64_t at) -> std::string {
        if (v >= first && v < std::int64_t{first} + length) return {};
        return "corrupt TGA: colour index " + std::to_string(v) + " at texel " +
               std::to_string(at) + " is outside the colour map (entries " + std::to_string(first) +
               ".." + std::to_string(first + length - 1) + ")";
    };
    for (std::uint64_t t = 0; t < texels;) {
        std::uint64_t count = 1;
        bool run = false;
        if (type == 9) {
            const int packet = in.next();
            if (packet < 0) return {};  // truncated: the decoder says so
            run = (packet & 0x80) != 0;
            count = std::uint64_t(packet & 0x7f) + 1;
        }
        if (run) {
            const std::int64_t v = index();
            if (v < 0) return {};
            if (auto p = check(v, t); !p.empty()) return p;
            t += count;
            continue;
        }
        for (std::uint64_t k = 0; k < count && t < texels; ++k, ++t) {
            const std::int64_t v = index();
            if (v < 0) return {};
            if (auto p = check(v, t); !p.empty()) return p;
        }
    }
    return {};
}

}  // namespace bumpkit::detail
