// GPU texture files: DDS and KTX2 writers, the KTX2 reader, and textures
// from float levels (see include/bumpkit/texture.hpp).
#include <Imath/half.h>
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numeric>

#include "bumpkit/io.hpp"
#include "bumpkit/texture.hpp"
#include "bumpkit/version.hpp"
#include "io_texture.hpp"

namespace bumpkit {
namespace {

std::size_t z(int v) noexcept {
    return static_cast<std::size_t>(std::max(v, 0));
}

Status usage(std::string cause) {
    return Status::error(ErrorCode::usage, "texture", "", std::move(cause));
}
Status bad_input(std::string cause) {
    return Status::error(ErrorCode::input, "read", "", std::move(cause));
}

int texel_bytes(TextureFormat f) noexcept {
    switch (f) {
    case TextureFormat::r8: return 1;
    case TextureFormat::rg8:
    case TextureFormat::r16: return 2;
    case TextureFormat::rgba8:
    case TextureFormat::rg16: return 4;
    case TextureFormat::rgba16:
    case TextureFormat::rgba16f: return 8;
    default: return 0;
    }
}

// Bytes of one block of a block-compressed format.
int block_bytes(TextureFormat f) noexcept {
    return is_astc(f) ? 16 : bc_block_bytes(bc_format(f));
}

int component_bytes(TextureFormat f) noexcept {
    switch (f) {
    case TextureFormat::r16:
    case TextureFormat::rg16:
    case TextureFormat::rgba16:
    case TextureFormat::rgba16f: return 2;
    default: return 1;
    }
}

// --- little-endian writer ---
struct Out {
    std::vector<std::uint8_t>& b;
    void u8(unsigned v) { b.push_back(static_cast<std::uint8_t>(v)); }
    void u16(unsigned v) {
        u8(v & 0xff);
        u8((v >> 8) & 0xff);
    }
    void u32(std::uint32_t v) {
        for (int i = 0; i < 4; ++i)
            u8((v >> (8 * i)) & 0xff);
    }
    void u64(std::uint64_t v) {
        for (int i = 0; i < 8; ++i)
            u8(static_cast<unsigned>((v >> (8 * i)) & 0xff));
    }
    void fourcc(const char* s) {
        for (int i = 0; i < 4; ++i)
            u8(static_cast<unsigned char>(s[i]));
    }
    void pad_to(std::size_t align) {
        while (b.size() % align != 0)
            u8(0);
    }
    void put32(std::size_t at, std::uint32_t v) {
        for (int i = 0; i < 4; ++i)
            b[at + z(i)] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xff);
    }
    void put64(std::size_t at, std::uint64_t v) {
        for (int i = 0; i < 8; ++i)
            b[at + z(i)] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xff);
    }
};

std::uint32_t get32(const std::uint8_t* p) {
    return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
           (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint64_t get64(const std::uint8_t* p) {
    return static_cast<std::uint64_t>(get32(p)) | (static_cast<std::uint64_t>(get32(p + 4)) << 32);
}

std::string metadata_value(const Texture& t, const std::string& key) {
    for (const auto& [k, v] : t.metadata)
        if (k == key) return v;
    return {};
}

// --- DDS ---
std::uint32_t dxgi_format(TextureFormat f) noexcept {
    switch (f) {
    case TextureFormat::bc1: return 71;
    case TextureFormat::bc3n: return 77;
    case TextureFormat::bc4: return 80;
    case TextureFormat::bc5: return 83;
    case TextureFormat::r8: return 61;
    case TextureFormat::rg8: return 49;
    case TextureFormat::rgba8: return 28;
    case TextureFormat::r16: return 56;
    case TextureFormat::rg16: return 35;
    case TextureFormat::rgba16: return 11;
    case TextureFormat::rgba16f: return 10;
    case TextureFormat::astc4x4:
    case TextureFormat::astc5x5:
    case TextureFormat::astc6x6: break;  // (no DXGI format: KTX2 only)
    }
    return 0;
}

Status encode_dds(const Texture& t, bool legacy, std::vector<std::uint8_t>& bytes) {
    const TextureLevel& top = t.levels.front();
    if (is_astc(t.format))
        return usage(std::string(to_string(t.format)) +
                     " goes in .ktx2 files (DDS has no ASTC format)");
    const char* fourcc = nullptr;
    if (legacy) {
        switch (t.format) {
        case TextureFormat::bc1: fourcc = "DXT1"; break;
        case TextureFormat::bc3n: fourcc = "DXT5"; break;
        case TextureFormat::bc4: fourcc = "ATI1"; break;
        case TextureFormat::bc5: fourcc = "ATI2"; break;
        case TextureFormat::rgba8: break;
        default:
            return usage(std::string(to_string(t.format)) +
                         " has no legacy DDS header (write the DX10 header)");
        }
    }
    const bool compressed = is_block_compressed(t.format);
    const auto mips = static_cast<std::uint32_t>(t.levels.size());
    Out o{bytes};
    bytes.clear();
    o.fourcc("DDS ");
    o.u32(124);
    // CAPS | HEIGHT | WIDTH | PIXELFORMAT | MIPMAPCOUNT, and LINEARSIZE or PITCH.
    o.u32(0x1 | 0x2 | 0x4 | 0x1000 | 0x20000 | (compressed ? 0x80000u : 0x8u));
    o.u32(static_cast<std::uint32_t>(top.height));
    o.u32(static_cast<std::uint32_t>(top.width));
    o.u32(static_cast<std::uint32_t>(compressed ? top.data.size()
                                                : z(top.width) * z(texel_bytes(t.format))));
    o.u32(0);     // depth
    o.u32(mips);  // mip map count
    // reserved1[11]: "BKH1" and the output key, then zeros.
    std::uint8_t reserved[44] = {};
    if (const std::string h = metadata_value(t, "bumpkit:hash"); h.size() == 16) {
        std::memcpy(reserved, "BKH1", 4);
        std::memcpy(reserved + 4, h.data(), 16);
    }
    for (const std::uint8_t r : reserved)
        o.u8(r);
    // DDS_PIXELFORMAT
    o.u32(32);
    if (!legacy) {
        o.u32(0x4);  // FOURCC
        o.fourcc("DX10");
        for (int i = 0; i < 5; ++i)
            o.u32(0);
    } else if (fourcc != nullptr) {
        o.u32(0x4);
        o.fourcc(fourcc);
        for (int i = 0; i < 5; ++i)
            o.u32(0);
    } else {  // rgba8: RGB | ALPHAPIXELS with masks
        o.u32(0x40 | 0x1);
        o.u32(0);
        o.u32(32);
        o.u32(0x000000ff);
        o.u32(0x0000ff00);
        o.u32(0x00ff0000);
        o.u32(0xff000000);
    }
    // caps: TEXTURE, plus COMPLEX | MIPMAP with several levels.
    o.u32(0x1000 | (mips > 1 ? 0x8u | 0x400000u : 0u));
    for (int i = 0; i < 4; ++i)
        o.u32(0);  // caps2, caps3, caps4, reserved2
    if (!legacy) {
        o.u32(dxgi_format(t.format));
        o.u32(3);  // D3D10_RESOURCE_DIMENSION_TEXTURE2D
        o.u32(0);  // misc flags
        o.u32(1);  // array size
        o.u32(t.format == TextureFormat::bc3n || t.format == TextureFormat::rgba8 ||
                      t.format == TextureFormat::rgba16 || t.format == TextureFormat::rgba16f
                  ? 0
                  : 3);  // alpha mode: unknown, or opaque (no alpha)
    }
    for (const TextureLevel& l : t.levels)
        bytes.insert(bytes.end(), l.data.begin(), l.data.end());
    return {};
}

// --- KTX2 ---
constexpr std::uint8_t kKtx2Id[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32,
                                      0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};

std::uint32_t vk_format(TextureFormat f) noexcept {
    switch (f) {
    case TextureFormat::bc1: return 131;  // BC1_RGB_UNORM_BLOCK
    case TextureFormat::bc3n: return 137;
    case TextureFormat::bc4: return 139;
    case TextureFormat::bc5: return 141;
    case TextureFormat::r8: return 9;
    case TextureFormat::rg8: return 16;
    case TextureFormat::rgba8: return 37;
    case TextureFormat::r16: return 70;
    case TextureFormat::rg16: return 77;
    case TextureFormat::rgba16: return 91;
    case TextureFormat::rgba16f: return 97;
    case TextureFormat::astc4x4: return 157;  // ASTC_4x4_UNORM_BLOCK
    case TextureFormat::astc5x5: return 161;  // ASTC_5x5_UNORM_BLOCK
    case TextureFormat::astc6x6: return 165;  // ASTC_6x6_UNORM_BLOCK
    }
    return 0;
}

bool format_of_vk(std::uint32_t vk, TextureFormat& out) {
    for (const auto& [f, name] : EnumNames<TextureFormat>::table) {
        (void)name;
        if (vk_format(f) == vk) {
            out = f;
            return true;
        }
    }
    return false;
}

// The basic data format descriptor (Khronos Data Format 1.3, version 2).
void write_dfd(Out& o, TextureFormat f, bool supercompressed) {
    struct Sample {
        unsigned offset, bits, channel;
        std::uint32_t lower, upper;
    };
    std::vector<Sample> samples;
    unsigned model = 1;  // RGBSDA
    const bool bc = is_block_compressed(f);
    switch (f) {
    case TextureFormat::bc1:
        model = 128;
        samples = {{0, 64, 0, 0, 0xffffffffu}};
        break;
    case TextureFormat::bc3n:
        model = 130;
        samples = {{0, 64, 15, 0, 0xffffffffu}, {64, 64, 0, 0, 0xffffffffu}};
        break;
    case TextureFormat::bc4:
        model = 131;
        samples = {{0, 64, 0, 0, 0xffffffffu}};
        break;
    case TextureFormat::bc5:
        model = 132;
        samples = {{0, 64, 0, 0, 0xffffffffu}, {64, 64, 1, 0, 0xffffffffu}};
        break;
    case TextureFormat::astc4x4:
    case TextureFormat::astc5x5:
    case TextureFormat::astc6x6:
        model = 162;                              // KHR_DF_MODEL_ASTC
        samples = {{0, 128, 0, 0, 0xffffffffu}};  // KHR_DF_CHANNEL_ASTC_DATA
        break;
    default: {
        const int n = texture_channels(f), bits = 8 * component_bytes(f);
        const unsigned channel_ids[4] = {0, 1, 2, 15};
        for (int c = 0; c < n; ++c) {
            Sample s{static_cast<unsigned>(c * bits), static_cast<unsigned>(bits), channel_ids[c],
                     0, bits == 8 ? 255u : 65535u};
            if (f == TextureFormat::rgba16f) {
                s.channel |= 0x80 | 0x40;  // float, signed
                s.lower = 0xbf800000u;     // -1.0f
                s.upper = 0x3f800000u;     // 1.0f
            }
            samples.push_back(s);
        }
    }
    }
    const auto block = static_cast<std::uint32_t>(24 + 16 * samples.size());
    o.u32(4 + block);  // dfdTotalSize
    o.u32(0);          // vendor 0 (Khronos), descriptor type 0 (basic)
    o.u16(2);          // version 1.3
    o.u16(block);
    o.u8(model);
    o.u8(1);  // primaries BT.709
    o.u8(1);  // transfer linear
    o.u8(0);  // straight alpha
    // texelBlockDimension: the block's width and height minus one.
    const unsigned dim = is_astc(f) ? static_cast<unsigned>(astc_block_dim(astc_block(f))) - 1
                         : bc       ? 3u
                                    : 0u;
    o.u8(dim);
    o.u8(dim);
    o.u8(0);
    o.u8(0);
    const int plane = bc ? block_bytes(f) : texel_bytes(f);
    o.u8(supercompressed ? 0u : static_cast<unsigned>(plane));
    for (int i = 0; i < 7; ++i)
        o.u8(0);
    for (const Sample& s : samples) {
        o.u16(s.offset);
        o.u8(s.bits - 1);
        o.u8(s.channel);
        o.u32(0);  // sample position 0, 0, 0, 0
        o.u32(s.lower);
        o.u32(s.upper);
    }
}

Status encode_ktx2(const Texture& t, const TextureOptions& opt, std::vector<std::uint8_t>& bytes) {
    const bool zstd = opt.supercompression == Supercompression::zstd;
    const std::size_t levels = t.levels.size();
    Out o{bytes};
    bytes.clear();
    for (const std::uint8_t c : kKtx2Id)
        o.u8(c);
    o.u32(vk_format(t.format));
    o.u32(is_block_compressed(t.format) ? 1u
                                        : static_cast<std::uint32_t>(component_bytes(t.format)));
    o.u32(static_cast<std::uint32_t>(t.levels.front().width));
    o.u32(static_cast<std::uint32_t>(t.levels.front().height));
    o.u32(0);  // depth
    o.u32(0);  // layers
    o.u32(1);  // faces
    o.u32(static_cast<std::uint32_t>(levels));
    o.u32(zstd ? 2u : 0u);
    const std::size_t index_at = bytes.size();
    for (int i = 0; i < 4; ++i)
        o.u32(0);  // dfd offset/length, kvd offset/length (filled below)
    o.u64(0);      // sgd offset
    o.u64(0);      // sgd length
    const std::size_t level_index_at = bytes.size();
    for (std::size_t i = 0; i < 3 * levels; ++i)
        o.u64(0);
    const std::size_t dfd_at = bytes.size();
    write_dfd(o, t.format, zstd);
    const std::size_t kvd_at = bytes.size();
    // Key/value data, sorted by key, each entry padded to 4 bytes.
    std::vector<std::pair<std::string, std::string>> kv = t.metadata;
    kv.emplace_back("KTXwriter", std::string("bumpkit ") + BUMPKIT_VERSION_STRING);
    std::stable_sort(kv.begin(), kv.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    kv.erase(std::unique(kv.begin(), kv.end(),
                         [](const auto& a, const auto& b) { return a.first == b.first; }),
             kv.end());
    for (const auto& [k, v] : kv) {
        if (k.empty() || k.find('\0') != std::string::npos) continue;
        o.u32(static_cast<std::uint32_t>(k.size() + 1 + v.size() + 1));
        bytes.insert(bytes.end(), k.begin(), k.end());
        o.u8(0);
        bytes.insert(bytes.end(), v.begin(), v.end());
        o.u8(0);
        o.pad_to(4);
    }
    const std::size_t kvd_end = bytes.size();
    o.put32(index_at, static_cast<std::uint32_t>(dfd_at));
    o.put32(index_at + 4, static_cast<std::uint32_t>(kvd_at - dfd_at));
    o.put32(index_at + 8, static_cast<std::uint32_t>(kvd_end == kvd_at ? 0 : kvd_at));
    o.put32(index_at + 12, static_cast<std::uint32_t>(kvd_end - kvd_at));
    // Level data, smallest first; aligned to lcm(block or texel size, 4)
    // unless supercompressed.
    const int unit = is_block_compressed(t.format) ? block_bytes(t.format) : texel_bytes(t.format);
    const std::size_t align = zstd ? 1 : z(std::lcm(unit, 4));
    for (std::size_t k = levels; k-- > 0;) {
        const TextureLevel& l = t.levels[k];
        o.pad_to(align);
        const std::size_t at = bytes.size();
        if (zstd) {
            std::vector<std::uint8_t> packed(ZSTD_compressBound(l.data.size()));
            const std::size_t n = ZSTD_compress(packed.data(), packed.size(), l.data.data(),
                                                l.data.size(), std::clamp(opt.zstd_level, 1, 22));
            if (ZSTD_isError(n))
                return Status::error(ErrorCode::internal, "texture", "",
                                     std::string("zstd: ") + ZSTD_getErrorName(n));
            bytes.insert(bytes.end(), packed.begin(),
                         packed.begin() + static_cast<std::ptrdiff_t>(n));
        } else {
            bytes.insert(bytes.end(), l.data.begin(), l.data.end());
        }
        o.put64(level_index_at + 24 * k, at);
        o.put64(level_index_at + 24 * k + 8, bytes.size() - at);
        o.put64(level_index_at + 24 * k + 16, l.data.size());
    }
    return {};
}

// Quantizes one texel component for uncompressed formats.
void store_component(TextureFormat f, float v, std::uint8_t* out) {
    if (f == TextureFormat::rgba16f) {
        const Imath::half h(std::isfinite(v) ? v : 0.0f);
        const unsigned short bits = h.bits();
        out[0] = static_cast<std::uint8_t>(bits & 0xff);
        out[1] = static_cast<std::uint8_t>(bits >> 8);
        return;
    }
    const float c = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
    if (component_bytes(f) == 1) {
        out[0] = static_cast<std::uint8_t>(std::lround(c * 255.0f));
    } else {
        const auto q = static_cast<unsigned>(std::lround(c * 65535.0f));
        out[0] = static_cast<std::uint8_t>(q & 0xff);
        out[1] = static_cast<std::uint8_t>(q >> 8);
    }
}

float input_component(ConstImageView v, int x, int y, int c) {
    if (c < v.channels) return v.row(y)[static_cast<std::ptrdiff_t>(x) * v.channels + c];
    return c == 3 ? 1.0f : 0.0f;
}

}  // namespace

TextureContainer texture_container(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    if (ext == ".dds") return TextureContainer::dds;
    if (ext == ".ktx2") return TextureContainer::ktx2;
    return TextureContainer::none;
}

bool is_block_compressed(TextureFormat f) noexcept {
    return f == TextureFormat::bc1 || f == TextureFormat::bc3n || f == TextureFormat::bc4 ||
           f == TextureFormat::bc5 || is_astc(f);
}

bool is_astc(TextureFormat f) noexcept {
    return f == TextureFormat::astc4x4 || f == TextureFormat::astc5x5 ||
           f == TextureFormat::astc6x6;
}

AstcBlock astc_block(TextureFormat f) noexcept {
    switch (f) {
    case TextureFormat::astc5x5: return AstcBlock::b5x5;
    case TextureFormat::astc6x6: return AstcBlock::b6x6;
    default: return AstcBlock::b4x4;
    }
}

int texture_channels(TextureFormat f) noexcept {
    switch (f) {
    case TextureFormat::bc4:
    case TextureFormat::r8:
    case TextureFormat::r16: return 1;
    case TextureFormat::bc5:
    case TextureFormat::bc3n:
    case TextureFormat::astc4x4:
    case TextureFormat::astc5x5:
    case TextureFormat::astc6x6:
    case TextureFormat::rg8:
    case TextureFormat::rg16: return 2;
    case TextureFormat::bc1: return 3;
    default: return 4;
    }
}

BcFormat bc_format(TextureFormat f) noexcept {
    switch (f) {
    case TextureFormat::bc1: return BcFormat::bc1;
    case TextureFormat::bc3n: return BcFormat::bc3n;
    case TextureFormat::bc4: return BcFormat::bc4;
    default: return BcFormat::bc5;
    }
}

std::size_t texture_level_bytes(TextureFormat f, int width, int height) noexcept {
    if (is_astc(f)) return astc_encoded_size(astc_block(f), width, height);
    if (is_block_compressed(f)) return bc_encoded_size(bc_format(f), width, height);
    return z(width) * z(height) * z(texel_bytes(f));
}

Status make_texture(const std::vector<ConstImageView>& levels, const TextureOptions& opt,
                    Texture& out) {
    if (levels.empty() || levels.front().empty()) return usage("no image to store");
    for (std::size_t k = 1; k < levels.size(); ++k) {
        const int w = std::max(1, levels[k - 1].width / 2),
                  h = std::max(1, levels[k - 1].height / 2);
        if (levels[k].width != w || levels[k].height != h)
            return usage("level " + std::to_string(k) + " is " + std::to_string(levels[k].width) +
                         "x" + std::to_string(levels[k].height) + ", not " + std::to_string(w) +
                         "x" + std::to_string(h));
    }
    out = Texture{};
    out.format = opt.format;
    const int n = texture_channels(opt.format);
    for (const ConstImageView& v : levels) {
        TextureLevel l;
        l.width = v.width;
        l.height = v.height;
        if (is_astc(opt.format)) {
            if (v.channels < 2) return usage("ASTC stores a normal map's X and Y: two channels");
            AstcOptions ao;
            ao.block = astc_block(opt.format);
            ao.quality = opt.quality;
            ao.exec = opt.exec;
            if (Status s = astc_encode_normals(v, ao, l.data); !s) return s;
        } else if (is_block_compressed(opt.format)) {
            const int bn = bc_channels(bc_format(opt.format));
            std::vector<std::uint8_t> codes(z(v.width) * z(v.height) * z(bn));
            for (int y = 0; y < v.height; ++y)
                for (int x = 0; x < v.width; ++x)
                    for (int c = 0; c < bn; ++c) {
                        const float s = input_component(v, x, y, c);
                        codes[(z(y) * z(v.width) + z(x)) * z(bn) + z(c)] =
                            static_cast<std::uint8_t>(std::lround(
                                (std::isfinite(s) ? std::clamp(s, 0.0f, 1.0f) : 0.0f) * 255.0f));
                    }
            BcOptions bo;
            bo.format = bc_format(opt.format);
            bo.quality = opt.quality;
            bo.normal_aware = opt.normal_aware;
            bo.exec = opt.exec;
            if (Status s = bc_encode({codes.data(), v.width, v.height, bn,
                                      static_cast<std::ptrdiff_t>(v.width) * bn},
                                     bo, l.data);
                !s)
                return s;
        } else {
            const int tb = texel_bytes(opt.format), cb = component_bytes(opt.format);
            l.data.assign(texture_level_bytes(opt.format, v.width, v.height), 0);
            for (int y = 0; y < v.height; ++y)
                for (int x = 0; x < v.width; ++x)
                    for (int c = 0; c < n; ++c)
                        store_component(
                            opt.format, input_component(v, x, y, c),
                            l.data.data() + (z(y) * z(v.width) + z(x)) * z(tb) + z(c) * z(cb));
        }
        out.levels.push_back(std::move(l));
    }
    return {};
}

Status encode_texture(const Texture& t, TextureContainer container, const TextureOptions& opt,
                      std::vector<std::uint8_t>& out) {
    if (t.levels.empty()) return usage("no image to store");
    for (const TextureLevel& l : t.levels)
        if (l.data.size() != texture_level_bytes(t.format, l.width, l.height))
            return Status::error(ErrorCode::internal, "texture", "", "level of the wrong size");
    switch (container) {
    case TextureContainer::dds:
        if (opt.supercompression != Supercompression::none)
            return usage("DDS has no supercompression (zstd is for .ktx2)");
        return encode_dds(t, opt.legacy_dds, out);
    case TextureContainer::ktx2:
        if (opt.legacy_dds) return usage("--legacy-dds is for .dds outputs");
        return encode_ktx2(t, opt, out);
    default: return usage("not a texture container (use .dds or .ktx2)");
    }
}

Status detail::parse_ktx2(const std::uint8_t* b, std::size_t size, Ktx2Layout& out) {
    constexpr std::size_t kHeader = 12 + 9 * 4 + 4 * 4 + 2 * 8;  // 80
    if (size < kHeader || std::memcmp(b, kKtx2Id, 12) != 0) return bad_input("not a KTX2 file");
    const std::uint32_t vk = get32(b + 12);
    TextureFormat f{};
    if (!format_of_vk(vk, f))
        return bad_input("KTX2 VkFormat " + std::to_string(vk) + " is not one bumpkit reads");
    const std::uint32_t width = get32(b + 20), height = get32(b + 24), depth = get32(b + 28),
                        layers = get32(b + 32), faces = get32(b + 36);
    std::uint32_t levels = get32(b + 40);
    const std::uint32_t scheme = get32(b + 44);
    if (width == 0 || height == 0 || width > 65536 || height > 65536 ||
        static_cast<std::uint64_t>(width) * height > (std::uint64_t{1} << 28))
        return bad_input("KTX2 size " + std::to_string(width) + "x" + std::to_string(height) +
                         " out of range");
    if (depth > 1 || layers > 1 || faces != 1)
        return bad_input("KTX2 volume, array or cube textures are not read");
    if (scheme != 0 && scheme != 2)
        return bad_input("KTX2 supercompression scheme " + std::to_string(scheme) +
                         " is not read (none or zstd)");
    if (levels == 0) levels = 1;
    int full = 1;
    for (std::uint32_t s = std::max(width, height); s > 1; s /= 2)
        ++full;
    if (levels > static_cast<std::uint32_t>(full))
        return bad_input("KTX2 has " + std::to_string(levels) +
                         " levels, more than its size allows");
    if (kHeader + 24 * static_cast<std::size_t>(levels) > size) return bad_input("KTX2 truncated");
    Texture t;
    t.format = f;
    // Key/value data.
    const std::uint32_t kvd_at = get32(b + 56), kvd_len = get32(b + 60);
    if (kvd_len > 0) {
        if (kvd_at > size || kvd_len > size - kvd_at)
            return bad_input("KTX2 key/value data outside the file");
        std::size_t p = kvd_at;
        const std::size_t end = std::size_t{kvd_at} + kvd_len;
        while (p + 4 <= end) {
            const std::uint32_t len = get32(b + p);
            p += 4;
            if (len > end - p) return bad_input("KTX2 key/value entry outside its data");
            const char* kv = reinterpret_cast<const char*>(b + p);
            const std::size_t key_len = strnlen(kv, len);
            if (key_len < len) {
                std::string value(kv + key_len + 1, len - key_len - 1);
                if (!value.empty() && value.back() == '\0') value.pop_back();
                t.metadata.emplace_back(std::string(kv, key_len), value);
            }
            p += (len + 3) / 4 * 4;
        }
    }
    for (std::uint32_t k = 0; k < levels; ++k) {
        const std::uint8_t* e = b + kHeader + 24 * static_cast<std::size_t>(k);
        const std::uint64_t at = get64(e), len = get64(e + 8), raw = get64(e + 16);
        TextureLevel l;
        l.width = static_cast<int>(std::max<std::uint32_t>(1, width >> k));
        l.height = static_cast<int>(std::max<std::uint32_t>(1, height >> k));
        const std::size_t expected = texture_level_bytes(f, l.width, l.height);
        if (at > size || len > size - at)
            return bad_input("KTX2 level " + std::to_string(k) + " lies outside the file");
        if (raw != expected)
            return bad_input("KTX2 level " + std::to_string(k) + " holds " + std::to_string(raw) +
                             " bytes, not " + std::to_string(expected));
        if (scheme == 0 && len != expected)
            return bad_input("KTX2 level " + std::to_string(k) + " holds " + std::to_string(len) +
                             " bytes, not " + std::to_string(expected));
        t.levels.push_back(std::move(l));
        out.offset.push_back(at);
        out.length.push_back(len);
    }
    out.zstd = scheme == 2;
    out.shape = std::move(t);
    return {};
}

Status detail::ktx2_level(const std::uint8_t* b, const Ktx2Layout& layout, int k,
                          TextureLevel& out) {
    const TextureLevel& shape = layout.shape.levels[z(k)];
    const std::size_t expected =
        texture_level_bytes(layout.shape.format, shape.width, shape.height);
    const std::uint8_t* src = b + layout.offset[z(k)];
    const std::size_t len = static_cast<std::size_t>(layout.length[z(k)]);
    out.width = shape.width;
    out.height = shape.height;
    if (layout.zstd) {
        // The frame must say the level's size before anything is allocated.
        if (ZSTD_getFrameContentSize(src, len) != expected)
            return bad_input("KTX2 level " + std::to_string(k) + ": bad zstd data");
        out.data.assign(expected, 0);
        const std::size_t n = ZSTD_decompress(out.data.data(), expected, src, len);
        if (ZSTD_isError(n) || n != expected)
            return bad_input("KTX2 level " + std::to_string(k) + ": bad zstd data");
    } else {
        out.data.assign(src, src + expected);
    }
    return {};
}

Status decode_ktx2(const std::uint8_t* b, std::size_t size, Texture& out) {
    detail::Ktx2Layout layout;
    if (Status s = detail::parse_ktx2(b, size, layout); !s) return s;
    Texture t = layout.shape;
    for (std::size_t k = 0; k < t.levels.size(); ++k)
        if (Status s = detail::ktx2_level(b, layout, static_cast<int>(k), t.levels[k]); !s)
            return s;
    out = std::move(t);
    return {};
}

Status texture_level_image(const Texture& t, int level, Image& out) {
    if (level < 0 || static_cast<std::size_t>(level) >= t.levels.size())
        return bad_input("no level " + std::to_string(level));
    const TextureLevel& l = t.levels[z(level)];
    const int n = texture_channels(t.format);
    if (is_astc(t.format))
        return astc_decode_normals(astc_block(t.format), l.data.data(), l.data.size(), l.width,
                                   l.height, out);
    out = Image(l.width, l.height, n);
    if (is_block_compressed(t.format)) {
        std::vector<std::uint8_t> codes;
        if (Status s = bc_decode(bc_format(t.format), l.data.data(), l.data.size(), l.width,
                                 l.height, codes);
            !s)
            return s;
        for (std::size_t i = 0; i < codes.size(); ++i)
            out.data()[i] = codes[i] / 255.0f;
        return {};
    }
    const int cb = component_bytes(t.format);
    const std::size_t count = z(l.width) * z(l.height) * z(n);
    for (std::size_t i = 0; i < count; ++i) {
        const std::uint8_t* p = l.data.data() + i * z(cb);
        if (t.format == TextureFormat::rgba16f) {
            Imath::half h;
            h.setBits(static_cast<unsigned short>(p[0] | (p[1] << 8)));
            out.data()[i] = static_cast<float>(h);
        } else if (cb == 1) {
            out.data()[i] = p[0] / 255.0f;
        } else {
            out.data()[i] = static_cast<float>(p[0] | (p[1] << 8)) / 65535.0f;
        }
    }
    return {};
}

Status write_texture(const std::string& path, const Texture& t, const TextureOptions& opt,
                     const std::vector<std::string>& protected_paths) {
    std::vector<std::uint8_t> bytes;
    if (Status s = encode_texture(t, texture_container(path), opt, bytes); !s)
        return Status::error(s.code(), "write", path, s.cause());
    return write_file(path, std::string(bytes.begin(), bytes.end()), protected_paths);
}

}  // namespace bumpkit
