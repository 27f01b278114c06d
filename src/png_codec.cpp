// bumpkit's own PNG codec: see png_codec.hpp.
#include "png_codec.hpp"

#include <emmintrin.h>
#include <isa-l/igzip_lib.h>
#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <future>
#include <limits>
#include <new>
#include <system_error>

#include "parallel.hpp"

namespace bumpkit::detail {
namespace {

/// Bytes readable after the end of every row buffer the unfilter reads (it
/// loads 8 bytes per pixel of up to 8).
constexpr std::size_t kRowSlack = 16;

constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
constexpr std::uint32_t kMaxChunk = 0x7FFFFFFFu;

std::uint32_t be32(const unsigned char* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           std::uint32_t{p[3]};
}
void put_be32(unsigned char* p, std::uint32_t v) {
    p[0] = static_cast<unsigned char>(v >> 24);
    p[1] = static_cast<unsigned char>(v >> 16);
    p[2] = static_cast<unsigned char>(v >> 8);
    p[3] = static_cast<unsigned char>(v);
}

Status input_error(std::string cause) {
    return Status::error(ErrorCode::input, "", "", std::move(cause));
}
Status internal_error(std::string cause) {
    return Status::error(ErrorCode::internal, "", "", std::move(cause));
}

bool is_letter(unsigned char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
}

std::string type_name(const unsigned char* t) {
    std::string s;
    for (int i = 0; i < 4; ++i) {
        if (is_letter(t[i])) {
            s += static_cast<char>(t[i]);
        } else {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02X", t[i]);
            s += buf;
        }
    }
    return s;
}

bool type_is(const unsigned char* t, const char* name) {
    return std::memcmp(t, name, 4) == 0;
}

/// One chunk located in the file.
struct Chunk {
    std::size_t pos = 0;  // offset of the length field
    std::uint32_t length = 0;
    const unsigned char* type = nullptr;
    const unsigned char* data = nullptr;
    bool crc_ok = false;
    std::size_t next() const { return pos + 12 + length; }
    bool critical() const { return (type[0] & 0x20) == 0; }
};

/// Reads the chunk at pos; "" or the cause.
std::string read_chunk(const unsigned char* b, std::size_t size, std::size_t pos, Chunk& c) {
    if (pos + 8 > size)
        return pos == size
                   ? "truncated PNG: the file ends before IEND"
                   : "truncated PNG: chunk header at byte " + std::to_string(pos) + " is cut off";
    c.pos = pos;
    c.length = be32(b + pos);
    c.type = b + pos + 4;
    for (int i = 0; i < 4; ++i)
        if (!is_letter(c.type[i]))
            return "bad chunk type '" + type_name(c.type) + "' at byte " + std::to_string(pos);
    if (c.length > kMaxChunk)
        return "chunk '" + type_name(c.type) + "' at byte " + std::to_string(pos) + " claims " +
               std::to_string(c.length) + " bytes (the PNG limit is 2^31-1)";
    if (c.length + std::uint64_t{12} > size - pos)
        return "truncated PNG: chunk '" + type_name(c.type) + "' at byte " + std::to_string(pos) +
               " claims " + std::to_string(c.length) + " bytes, the file ends " +
               std::to_string(size - pos - 8) + " bytes later";
    c.data = b + pos + 8;
    const std::uint32_t crc =
        static_cast<std::uint32_t>(libdeflate_crc32(0, c.type, std::size_t{c.length} + 4));
    c.crc_ok = crc == be32(c.data + c.length);
    return {};
}

std::string crc_problem(const Chunk& c) {
    return "CRC mismatch in chunk '" + type_name(c.type) + "' at byte " + std::to_string(c.pos);
}

bool iequals(const std::string& a, const char* b) {
    const std::size_t n = std::strlen(b);
    if (a.size() != n) return false;
    for (std::size_t i = 0; i < n; ++i)
        if (std::tolower(static_cast<unsigned char>(a[i])) !=
            std::tolower(static_cast<unsigned char>(b[i])))
            return false;
    return true;
}

/// OpenImageIO's names for the PNG text keys it renames (both ways).
std::string oiio_name_of_key(const std::string& key) {
    if (iequals(key, "Description")) return "ImageDescription";
    if (iequals(key, "Author")) return "Artist";
    if (iequals(key, "Title")) return "DocumentName";
    return key;
}
std::string key_of_oiio_name(const std::string& name) {
    if (iequals(name, "ImageDescription") || iequals(name, "description")) return "Description";
    if (iequals(name, "Artist")) return "Author";
    if (iequals(name, "DocumentName") || iequals(name, "name")) return "Title";
    return name;
}

void set_text(std::vector<PngText>& text, std::string key, std::string value) {
    for (auto& t : text)
        if (iequals(t.key, key.c_str())) {
            t.value = std::move(value);
            return;
        }
    text.push_back({std::move(key), std::move(value)});
}

/// tEXt: key NUL value. iTXt: key NUL flag method lang NUL tkey NUL text.
void parse_text(const Chunk& c, bool itxt, std::vector<PngText>& text) {
    const auto* p = reinterpret_cast<const char*>(c.data);
    const std::size_t n = c.length;
    const void* nul = std::memchr(p, 0, n);
    if (nul == nullptr) return;
    const std::size_t klen = static_cast<std::size_t>(static_cast<const char*>(nul) - p);
    if (klen == 0 || klen > 79) return;
    std::string key(p, klen);
    std::size_t at = klen + 1;
    if (itxt) {
        if (at + 2 > n || p[at] != 0) return;  // compressed iTXt: skipped
        at += 2;
        for (int field = 0; field < 2; ++field) {  // language tag, translated keyword
            const void* z = std::memchr(p + at, 0, n - at);
            if (z == nullptr) return;
            at = static_cast<std::size_t>(static_cast<const char*>(z) - p) + 1;
        }
    }
    // libpng's text ends at the first NUL of the value.
    std::string value(p + at, n - at);
    value.resize(std::strlen(value.c_str()));
    set_text(text, oiio_name_of_key(key), std::move(value));
}

/// SSE2 (the x86-64 baseline) unfiltering of Sub, Average and Paeth, one
/// pixel of BPP bytes per step in 16-bit lanes (the serial dependency runs
/// from pixel to pixel, not byte to byte).
/// Loads 8 bytes (the row buffers have 8 bytes of slack after the end: see
/// kRowSlack); lanes past BPP are computed but never stored.
inline __m128i load_px(const unsigned char* p) {
    std::uint64_t v = 0;
    std::memcpy(&v, p, 8);
    return _mm_unpacklo_epi8(_mm_cvtsi64_si128(static_cast<long long>(v)), _mm_setzero_si128());
}
template <int BPP>
void store_px(unsigned char* p, __m128i x) {
    const auto v = static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_packus_epi16(x, x)));
    if constexpr (BPP == 8) {
        std::memcpy(p, &v, 8);
    } else if constexpr (BPP == 6) {
        const auto lo = static_cast<std::uint32_t>(v);
        const auto hi = static_cast<std::uint16_t>(v >> 32);
        std::memcpy(p, &lo, 4);
        std::memcpy(p + 4, &hi, 2);
    } else if constexpr (BPP == 4) {
        const auto lo = static_cast<std::uint32_t>(v);
        std::memcpy(p, &lo, 4);
    } else if constexpr (BPP == 3) {
        const auto lo = static_cast<std::uint16_t>(v);
        p[2] = static_cast<unsigned char>(v >> 16);
        std::memcpy(p, &lo, 2);
    } else if constexpr (BPP == 2) {
        const auto lo = static_cast<std::uint16_t>(v);
        std::memcpy(p, &lo, 2);
    } else {
        p[0] = static_cast<unsigned char>(v);
    }
}

template <int BPP>
void unfilter_simd(unsigned type, unsigned char* row, const unsigned char* prior, std::size_t n) {
    const __m128i mask = _mm_set1_epi16(0xFF);
    const __m128i zero = _mm_setzero_si128();
    __m128i a = zero, c = zero;
    const std::size_t pixels = n / BPP;
    if (type == 1) {
        for (std::size_t x = 0; x < pixels; ++x) {
            a = _mm_and_si128(_mm_add_epi16(load_px(row + x * BPP), a), mask);
            store_px<BPP>(row + x * BPP, a);
        }
    } else if (type == 3) {
        for (std::size_t x = 0; x < pixels; ++x) {
            const __m128i b = load_px(prior + x * BPP);
            const __m128i avg = _mm_srli_epi16(_mm_add_epi16(a, b), 1);
            a = _mm_and_si128(_mm_add_epi16(load_px(row + x * BPP), avg), mask);
            store_px<BPP>(row + x * BPP, a);
        }
    } else {
        for (std::size_t x = 0; x < pixels; ++x) {
            const __m128i b = load_px(prior + x * BPP);
            // pa = |b - c|, pb = |a - c|, pc = |a + b - 2c|; a wins ties,
            // then b (the PNG specification's order).
            const __m128i bc = _mm_sub_epi16(b, c), ac = _mm_sub_epi16(a, c);
            const __m128i abc = _mm_add_epi16(bc, ac);
            const __m128i pa = _mm_max_epi16(bc, _mm_sub_epi16(zero, bc));
            const __m128i pb = _mm_max_epi16(ac, _mm_sub_epi16(zero, ac));
            const __m128i pc = _mm_max_epi16(abc, _mm_sub_epi16(zero, abc));
            const __m128i smallest = _mm_min_epi16(pc, _mm_min_epi16(pa, pb));
            const __m128i use_a = _mm_cmpeq_epi16(pa, smallest);
            const __m128i use_b = _mm_cmpeq_epi16(pb, smallest);
            const __m128i bc_pick =
                _mm_or_si128(_mm_and_si128(use_b, b), _mm_andnot_si128(use_b, c));
            const __m128i pred =
                _mm_or_si128(_mm_and_si128(use_a, a), _mm_andnot_si128(use_a, bc_pick));
            a = _mm_and_si128(_mm_add_epi16(load_px(row + x * BPP), pred), mask);
            c = b;
            store_px<BPP>(row + x * BPP, a);
        }
    }
}

/// Undoes filter `type` on row (n bytes, a whole number of bpp-byte pixels)
/// given the unfiltered prior row. False for a filter type over 4.
bool unfilter_row(unsigned type, unsigned char* row, const unsigned char* prior, std::size_t n,
                  int bpp) {
    if (type > 4) return false;
    if (type == 0) return true;
    if (type == 2) {
        for (std::size_t i = 0; i < n; ++i)
            row[i] = static_cast<unsigned char>(row[i] + prior[i]);
        return true;
    }
    switch (bpp) {
    case 1: unfilter_simd<1>(type, row, prior, n); break;
    case 2: unfilter_simd<2>(type, row, prior, n); break;
    case 3: unfilter_simd<3>(type, row, prior, n); break;
    case 4: unfilter_simd<4>(type, row, prior, n); break;
    case 6: unfilter_simd<6>(type, row, prior, n); break;
    case 8: unfilter_simd<8>(type, row, prior, n); break;
    default: return false;
    }
    return true;
}

std::string filter_problem(unsigned type, int row) {
    return "bad row filter type " + std::to_string(type) + " in row " + std::to_string(row) +
           " (the types are 0-4)";
}

/// Unfiltered big-endian row to host-order samples.
void row_to_native(const unsigned char* row, std::size_t n, int bit_depth, void* dst) {
    if (bit_depth == 8) {
        std::memcpy(dst, row, n);
        return;
    }
    auto* d = static_cast<std::uint16_t*>(dst);
    for (std::size_t i = 0; i < n / 2; ++i)
        d[i] = static_cast<std::uint16_t>((row[2 * i] << 8) | row[2 * i + 1]);
}

/// Float conversion as OpenImageIO does it: code * (1 / max).
void row_to_float(const unsigned char* row, std::size_t n, int bit_depth, float* dst) {
    if (bit_depth == 8) {
        constexpr float scale = 1.0f / 255.0f;
        for (std::size_t i = 0; i < n; ++i)
            dst[i] = static_cast<float>(row[i]) * scale;
        return;
    }
    constexpr float scale = 1.0f / 65535.0f;
    for (std::size_t i = 0; i < n / 2; ++i)
        dst[i] = static_cast<float>((row[2 * i] << 8) | row[2 * i + 1]) * scale;
}

}  // namespace

bool supported_fast(const PngHeader& h) noexcept {
    const bool type_ok =
        h.color_type == 0 || h.color_type == 2 || h.color_type == 4 || h.color_type == 6;
    return h.width > 0 && h.height > 0 && !h.interlaced &&
           (h.bit_depth == 8 || h.bit_depth == 16) && type_ok && !h.has_plte && !h.has_trns;
}

// --- decoder ---------------------------------------------------------------

struct PngDecoder::Stream {
    z_stream z{};
    bool inited = false;
    bool ended = false;          // Z_STREAM_END seen
    std::size_t chunk_pos = 0;   // current IDAT chunk
    std::size_t chunk_left = 0;  // its payload bytes not yet given to zlib
    const unsigned char* chunk_data = nullptr;
    ~Stream() {
        if (inited) inflateEnd(&z);
    }
};

PngDecoder::PngDecoder() = default;
PngDecoder::~PngDecoder() = default;

Status PngDecoder::fail(std::string cause) {
    failed_ = true;
    return input_error(std::move(cause));
}

Status PngDecoder::open(const unsigned char* bytes, std::size_t size) {
    bytes_ = bytes;
    size_ = size;
    header_ = PngHeader{};
    rows_done_ = 0;
    failed_ = false;
    stream_.reset();
    if (size < 8 || std::memcmp(bytes, kSignature, 8) != 0)
        return fail(size < 8 && size > 0 && std::memcmp(bytes, kSignature, size) == 0
                        ? "truncated PNG: the file ends inside the signature"
                        : "not a PNG file (bad signature)");
    Chunk c;
    std::string problem = read_chunk(bytes, size, 8, c);
    if (!problem.empty()) return fail(problem);
    if (!type_is(c.type, "IHDR"))
        return fail("the first chunk is '" + type_name(c.type) + "', not IHDR");
    if (c.length != 13) return fail("bad IHDR: length " + std::to_string(c.length) + ", not 13");
    if (!c.crc_ok) return fail(crc_problem(c));
    const std::uint32_t w = be32(c.data), h = be32(c.data + 4);
    const int depth = c.data[8], ctype = c.data[9];
    if (w == 0 || h == 0)
        return fail("bad IHDR: image size " + std::to_string(w) + "x" + std::to_string(h));
    if (w > kMaxChunk || h > kMaxChunk)
        return fail("bad IHDR: image size " + std::to_string(w) + "x" + std::to_string(h) +
                    " is over the PNG limit of 2^31-1");
    int channels = 0;
    bool depth_ok = false;
    switch (ctype) {
    case 0:
        channels = 1;
        depth_ok = depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16;
        break;
    case 3:
        channels = 1;
        depth_ok = depth == 1 || depth == 2 || depth == 4 || depth == 8;
        break;
    case 2: channels = 3; break;
    case 4: channels = 2; break;
    case 6: channels = 4; break;
    default: return fail("bad IHDR: colour type " + std::to_string(ctype));
    }
    if (channels > 1 && ctype != 3) depth_ok = depth == 8 || depth == 16;
    if (!depth_ok)
        return fail("bad IHDR: bit depth " + std::to_string(depth) + " with colour type " +
                    std::to_string(ctype));
    if (c.data[10] != 0) return fail("bad IHDR: compression method " + std::to_string(c.data[10]));
    if (c.data[11] != 0) return fail("bad IHDR: filter method " + std::to_string(c.data[11]));
    if (c.data[12] > 1) return fail("bad IHDR: interlace method " + std::to_string(c.data[12]));
    header_.width = static_cast<int>(w);
    header_.height = static_cast<int>(h);
    header_.channels = ctype == 3 ? 3 : channels;  // palette images read as RGB
    header_.bit_depth = depth;
    header_.color_type = ctype;
    header_.interlaced = c.data[12] == 1;
    const int samples = ctype == 3 ? 1 : channels;
    row_bytes_ = static_cast<std::size_t>((std::uint64_t{w} * static_cast<std::uint64_t>(samples) *
                                               static_cast<std::uint64_t>(depth) +
                                           7) /
                                          8);
    bpp_ = std::max(1, samples * depth / 8);

    std::string datetime, resolution_unit;
    bool have_time = false;
    for (std::size_t pos = c.next();;) {
        problem = read_chunk(bytes, size, pos, c);
        if (!problem.empty()) return fail(problem);
        if (c.critical() && !c.crc_ok) return fail(crc_problem(c));
        if (type_is(c.type, "IDAT")) {
            if (ctype == 3 && !header_.has_plte) return fail("palette image without a PLTE chunk");
            idat_pos_ = pos;
            break;
        }
        if (type_is(c.type, "IEND")) return fail("no image data: IEND before any IDAT");
        if (type_is(c.type, "IHDR")) return fail("a second IHDR chunk");
        if (type_is(c.type, "PLTE")) {
            header_.has_plte = true;
        } else if (c.critical()) {
            return fail("unknown critical chunk '" + type_name(c.type) + "'");
        } else if (!c.crc_ok) {
            // libpng's default for an ancillary chunk: warn and discard.
        } else if (type_is(c.type, "tRNS")) {
            header_.has_trns = true;
        } else if (type_is(c.type, "tEXt")) {
            parse_text(c, false, header_.text);
        } else if (type_is(c.type, "iTXt")) {
            parse_text(c, true, header_.text);
        } else if (type_is(c.type, "pHYs") && c.length == 9) {
            resolution_unit = c.data[8] == 1 ? "inch" : "none";
        } else if (type_is(c.type, "iCCP") || type_is(c.type, "eXIf") || type_is(c.type, "cICP")) {
            header_.text_complete = false;
        } else if (type_is(c.type, "tIME") && c.length == 7) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%4d:%02d:%02d %02d:%02d:%02d",
                          (c.data[0] << 8) | c.data[1], c.data[2], c.data[3], c.data[4], c.data[5],
                          c.data[6]);
            datetime = buf;
            have_time = true;
        }
        pos = c.next();
    }
    for (const auto& t : header_.text)
        if (iequals(t.key, "XML:com.adobe.xmp") || iequals(t.key, "Raw profile type exif"))
            header_.text_complete = false;
    if (have_time) header_.text.insert(header_.text.begin(), PngText{"DateTime", datetime});
    if (!resolution_unit.empty()) set_text(header_.text, "ResolutionUnit", resolution_unit);
    // OpenImageIO sets oiio:ColorSpace before anything else (from sRGB, gAMA
    // or by default), so a text chunk of that name takes the first place.
    for (std::size_t i = 0; i < header_.text.size(); ++i)
        if (iequals(header_.text[i].key, "oiio:ColorSpace")) {
            std::rotate(header_.text.begin(), header_.text.begin() + static_cast<std::ptrdiff_t>(i),
                        header_.text.begin() + static_cast<std::ptrdiff_t>(i) + 1);
            break;
        }
    prev_.assign(row_bytes_ + 1 + kRowSlack, 0);
    cur_.assign(row_bytes_ + 1 + kRowSlack, 0);
    return {};
}

Status PngDecoder::check_tail(std::size_t pos) {
    // libpng (png_read_end, as OIIO calls it) reads every chunk up to IEND.
    Chunk c;
    for (;;) {
        const std::string problem = read_chunk(bytes_, size_, pos, c);
        if (!problem.empty()) return fail(problem);
        if (c.critical() && !c.crc_ok) return fail(crc_problem(c));
        if (type_is(c.type, "IEND")) return {};
        if (type_is(c.type, "IDAT"))
            return fail("IDAT chunks are not consecutive (IDAT at byte " + std::to_string(pos) +
                        " after another chunk)");
        if (c.critical() && !type_is(c.type, "PLTE"))
            return fail("unknown critical chunk '" + type_name(c.type) + "'");
        pos = c.next();
    }
}

Status PngDecoder::next_row(unsigned char* out) {
    Stream& s = *stream_;
    s.z.next_out = out;
    s.z.avail_out = static_cast<uInt>(row_bytes_ + 1);
    while (s.z.avail_out > 0) {
        if (s.ended)
            return fail("not enough image data: the zlib stream ends in row " +
                        std::to_string(rows_done_));
        if (s.z.avail_in == 0) {
            if (s.chunk_left == 0) {
                // Next chunk: must be IDAT.
                Chunk c;
                const std::size_t pos = s.chunk_data == nullptr
                                            ? idat_pos_
                                            : s.chunk_pos + 12 + be32(bytes_ + s.chunk_pos);
                const std::string problem = read_chunk(bytes_, size_, pos, c);
                if (!problem.empty()) return fail(problem);
                if (!type_is(c.type, "IDAT"))
                    return fail("not enough image data: the IDAT chunks end in row " +
                                std::to_string(rows_done_));
                if (!c.crc_ok) return fail(crc_problem(c));
                s.chunk_pos = pos;
                s.chunk_data = c.data;
                s.chunk_left = c.length;
                continue;
            }
            const std::size_t give = std::min<std::size_t>(s.chunk_left, 1u << 30);
            s.z.next_in =
                const_cast<Bytef*>(s.chunk_data + (be32(bytes_ + s.chunk_pos) - s.chunk_left));
            s.z.avail_in = static_cast<uInt>(give);
            s.chunk_left -= give;
        }
        const int r = inflate(&s.z, Z_NO_FLUSH);
        if (r == Z_STREAM_END) {
            s.ended = true;
        } else if (r == Z_DATA_ERROR) {
            return fail(std::string("corrupt image data (zlib: ") +
                        (s.z.msg != nullptr ? s.z.msg : "data error") + ")");
        } else if (r == Z_MEM_ERROR) {
            return input_error("out of memory");
        } else if (r != Z_OK && r != Z_BUF_ERROR) {
            return fail("corrupt image data (zlib error " + std::to_string(r) + ")");
        }
    }
    return {};
}

Status PngDecoder::finish_stream() {
    Stream& s = *stream_;
    unsigned char extra = 0;
    while (!s.ended) {
        if (s.z.avail_in == 0 && s.chunk_left == 0) {
            Chunk c;
            const std::size_t pos = s.chunk_pos + 12 + be32(bytes_ + s.chunk_pos);
            const std::string problem = read_chunk(bytes_, size_, pos, c);
            if (!problem.empty()) return fail(problem);
            if (!type_is(c.type, "IDAT"))
                return fail(
                    "truncated image data: the zlib stream does not end in the IDAT chunks");
            if (!c.crc_ok) return fail(crc_problem(c));
            s.chunk_pos = pos;
            s.chunk_data = c.data;
            s.chunk_left = c.length;
        }
        if (s.z.avail_in == 0) {
            s.z.next_in =
                const_cast<Bytef*>(s.chunk_data + (be32(bytes_ + s.chunk_pos) - s.chunk_left));
            s.z.avail_in = static_cast<uInt>(s.chunk_left);
            s.chunk_left = 0;
        }
        s.z.next_out = &extra;
        s.z.avail_out = 1;
        const int r = inflate(&s.z, Z_NO_FLUSH);
        if (s.z.avail_out == 0)
            return fail("too much image data: the zlib stream holds more than the rows");
        if (r == Z_STREAM_END) break;
        if (r == Z_DATA_ERROR)
            return fail(std::string("corrupt image data (zlib: ") +
                        (s.z.msg != nullptr ? s.z.msg : "data error") + ")");
        if (r != Z_OK && r != Z_BUF_ERROR)
            return fail("corrupt image data (zlib error " + std::to_string(r) + ")");
    }
    s.ended = true;
    if (s.z.avail_in != 0 || s.chunk_left != 0)
        return fail("extra data after the end of the zlib stream");
    // Any further IDAT chunk holds data after the stream's end.
    Chunk c;
    std::size_t pos = s.chunk_pos + 12 + be32(bytes_ + s.chunk_pos);
    for (;;) {
        const std::string problem = read_chunk(bytes_, size_, pos, c);
        if (!problem.empty()) return fail(problem);
        if (!type_is(c.type, "IDAT")) break;
        if (c.length != 0) return fail("extra data after the end of the zlib stream");
        pos = c.next();
    }
    return check_tail(pos);
}

Status PngDecoder::read_rows_raw(int count, void* dst) {
    if (failed_) return internal_error("PNG decoder used after an error");
    if (!supported_fast()) return internal_error("PNG layout not supported by the fast decoder");
    if (count < 0 || count > header_.height - rows_done_)
        return internal_error("read past the last PNG row");
    if (!stream_) {
        stream_ = std::make_unique<Stream>();
        if (inflateInit(&stream_->z) != Z_OK) return input_error("out of memory (zlib)");
        stream_->inited = true;
    }
    auto* out = static_cast<unsigned char*>(dst);
    const std::size_t out_row = row_bytes_;
    for (int i = 0; i < count; ++i) {
        if (Status st = next_row(cur_.data()); !st) return st;
        if (!unfilter_row(cur_[0], cur_.data() + 1, prev_.data() + 1, row_bytes_, bpp_))
            return fail(filter_problem(cur_[0], rows_done_));
        row_to_native(cur_.data() + 1, row_bytes_, header_.bit_depth,
                      out + out_row * static_cast<std::size_t>(i));
        std::swap(cur_, prev_);
        ++rows_done_;
    }
    if (rows_done_ == header_.height) return finish_stream();
    return {};
}

Status PngDecoder::read_rows(int count, float* dst) {
    if (failed_) return internal_error("PNG decoder used after an error");
    if (!supported_fast()) return internal_error("PNG layout not supported by the fast decoder");
    if (count < 0 || count > header_.height - rows_done_)
        return internal_error("read past the last PNG row");
    const std::size_t samples = row_bytes_ / static_cast<std::size_t>(header_.bit_depth / 8);
    for (int i = 0; i < count; ++i) {
        if (!stream_) {
            stream_ = std::make_unique<Stream>();
            if (inflateInit(&stream_->z) != Z_OK) return input_error("out of memory (zlib)");
            stream_->inited = true;
        }
        if (Status st = next_row(cur_.data()); !st) return st;
        if (!unfilter_row(cur_[0], cur_.data() + 1, prev_.data() + 1, row_bytes_, bpp_))
            return fail(filter_problem(cur_[0], rows_done_));
        row_to_float(cur_.data() + 1, row_bytes_, header_.bit_depth,
                     dst + samples * static_cast<std::size_t>(i));
        std::swap(cur_, prev_);
        ++rows_done_;
    }
    if (count > 0 && rows_done_ == header_.height) return finish_stream();
    return {};
}

Status PngDecoder::read_all(float* dst, const Execution& exec) {
    if (failed_) return internal_error("PNG decoder used after an error");
    if (!supported_fast()) return internal_error("PNG layout not supported by the fast decoder");
    if (rows_done_ != 0 || stream_) return internal_error("read_all after read_rows");
    const Status st = whole_image(dst, exec);
    if (st.ok() || !failed_) return st;  // done, or out of memory / no thread
    // A malformed file: name the problem the row path meets first (in
    // stream order: a bad filter type before a bad CRC or a corrupt stream
    // further on), so both paths give the same cause.
    failed_ = false;
    stream_.reset();
    rows_done_ = 0;
    std::fill(prev_.begin(), prev_.end(), 0);
    try {
        std::vector<unsigned char> row(row_bytes_ + kRowSlack);
        for (int y = 0; y < header_.height; ++y)
            if (Status r = read_rows_raw(1, row.data()); !r) return r;
    } catch (const std::bad_alloc&) {
        return input_error("out of memory decoding the PNG");
    }
    failed_ = true;
    return st;
}

Status PngDecoder::whole_image(float* dst, const Execution& exec) {
    try {
        // The IDAT run: one chunk is used in place, several are joined.
        std::vector<unsigned char> joined;
        const unsigned char* in = nullptr;
        std::size_t in_size = 0;
        std::size_t pos = idat_pos_;
        int idats = 0;
        Chunk c, first;
        for (;; ++idats) {
            const std::string problem = read_chunk(bytes_, size_, pos, c);
            if (!problem.empty()) return fail(problem);
            if (!type_is(c.type, "IDAT")) break;
            if (!c.crc_ok) return fail(crc_problem(c));
            if (idats == 0) {
                first = c;
            } else {
                if (idats == 1) joined.assign(first.data, first.data + first.length);
                joined.insert(joined.end(), c.data, c.data + c.length);
            }
            pos = c.next();
        }
        if (idats == 1) {
            in = first.data;
            in_size = first.length;
        } else {
            in = joined.data();
            in_size = joined.size();
        }
        const std::size_t stride = row_bytes_ + 1;
        const std::size_t total = stride * static_cast<std::size_t>(header_.height);
        // Uninitialized: every byte is written by the inflate.
        const auto filtered_buf =
            std::make_unique_for_overwrite<unsigned char[]>(total + kRowSlack);
        unsigned char* const filtered = filtered_buf.get();
        libdeflate_decompressor* d = libdeflate_alloc_decompressor();
        if (d == nullptr) return input_error("out of memory (libdeflate)");
        std::size_t used_in = 0;
        const libdeflate_result r =
            libdeflate_zlib_decompress_ex(d, in, in_size, filtered, total, &used_in, nullptr);
        libdeflate_free_decompressor(d);
        // libdeflate says only that the stream is short, long or bad; the
        // caller asks the row path for the precise cause.
        if (r != LIBDEFLATE_SUCCESS) return fail("corrupt image data (zlib stream)");
        // Unfilter (serial: each row needs the one above), then convert in
        // parallel, band by band so the converted rows are still in cache.
        const std::vector<unsigned char> zero(row_bytes_ + kRowSlack, 0);
        const std::size_t samples = row_bytes_ / static_cast<std::size_t>(header_.bit_depth / 8);
        const int threads = resolve_threads(exec.threads);
        for (int y = 0; y < header_.height; ++y) {
            unsigned char* row = filtered + stride * static_cast<std::size_t>(y);
            const unsigned char* prior =
                y == 0 ? zero.data() : filtered + stride * static_cast<std::size_t>(y - 1) + 1;
            if (!unfilter_row(row[0], row + 1, prior, row_bytes_, bpp_))
                return fail(filter_problem(row[0], y));
        }
        if (used_in != in_size) return fail("extra data after the end of the zlib stream");
        if (Status st = check_tail(pos); !st) return st;
        parallel_rows(header_.height, header_.width, threads, [&](int begin, int end) {
            for (int y = begin; y < end; ++y)
                row_to_float(filtered + stride * static_cast<std::size_t>(y) + 1, row_bytes_,
                             header_.bit_depth, dst + samples * static_cast<std::size_t>(y));
        });
        rows_done_ = header_.height;
        return {};
    } catch (const std::bad_alloc&) {
        return input_error("out of memory decoding the PNG");
    } catch (const std::system_error&) {
        return internal_error("cannot start a thread");
    }
}

// --- deflate joining -------------------------------------------------------

bool deflate_make_joinable(std::vector<unsigned char>& data, std::size_t size) {
    z_stream z{};
    if (inflateInit2(&z, -15) != Z_OK) return false;
    std::array<unsigned char, 1 << 16> sink{};
    z.next_in = data.data();
    z.avail_in = static_cast<uInt>(size);
    std::uint64_t last_start = 0;  // the first block starts at bit 0
    std::uint64_t end_bit = 0;
    bool ok = false;
    // With Z_BLOCK, inflate stops before each block header (data_type has
    // 128; the low 3 bits are the unused bits of the last byte read), also
    // right after the final block's end code (128 + 64: the last flag).
    for (;;) {
        z.next_out = sink.data();
        z.avail_out = sink.size();
        const int r = inflate(&z, Z_BLOCK);
        if (r != Z_OK && !(r == Z_BUF_ERROR && z.avail_out == 0)) break;
        if ((z.data_type & 128) != 0) {
            const std::uint64_t bit =
                std::uint64_t{z.total_in} * 8 - static_cast<unsigned>(z.data_type & 7);
            if ((z.data_type & 64) != 0) {
                end_bit = bit;
                ok = true;
                break;
            }
            last_start = bit;
        }
        if (z.avail_in == 0 && z.avail_out != 0) break;  // cut off
    }
    inflateEnd(&z);
    if (!ok) return false;
    // The final block's header begins at last_start: BFINAL is its first bit.
    data[last_start / 8] =
        static_cast<unsigned char>(data[last_start / 8] & ~(1u << (last_start % 8)));
    // An empty stored block (BFINAL 0, BTYPE 00, pad, LEN 0, NLEN 0xFFFF)
    // at end_bit; the bits after the end are zero in every encoder's output
    // but are cleared here to be sure.
    const std::size_t end_byte = static_cast<std::size_t>(end_bit / 8);
    const unsigned bit = static_cast<unsigned>(end_bit % 8);
    if (bit != 0) data[end_byte] = static_cast<unsigned char>(data[end_byte] & ((1u << bit) - 1));
    std::size_t n = static_cast<std::size_t>((end_bit + 3 + 7) / 8);
    data.resize(std::max(data.size(), n + 4));
    for (std::size_t i = end_byte + (bit != 0 ? 1 : 0); i < n; ++i)
        data[i] = 0;
    data[n++] = 0x00;
    data[n++] = 0x00;
    data[n++] = 0xFF;
    data[n++] = 0xFF;
    data.resize(n);
    return true;
}

// --- encoder ---------------------------------------------------------------

namespace {

constexpr std::size_t kBandBytes = std::size_t{1} << 20;

inline int paeth_predict(int a, int b, int c) {
    const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
    return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}

inline unsigned cost_of(unsigned char f) {
    const int v = static_cast<signed char>(f);
    return static_cast<unsigned>(v < 0 ? -v : v);
}

/// Filters one row (n bytes, prior unfiltered row or zeros) into out[0..n]:
/// out[0] is the filter type, chosen by the minimum sum of absolute
/// differences over the five filters (libpng's heuristic; ties go to the
/// lower type). One pass sums all five, a second writes the chosen one.
void filter_row(const unsigned char* row, const unsigned char* prior, std::size_t n, int bpp,
                unsigned char* out) {
    const auto b = std::min(static_cast<std::size_t>(bpp), n);
    std::uint64_t sum[5] = {0, 0, 0, 0, 0};
    for (std::size_t i = 0; i < b; ++i) {
        sum[0] += cost_of(row[i]);
        sum[1] += cost_of(row[i]);
        sum[2] += cost_of(static_cast<unsigned char>(row[i] - prior[i]));
        sum[3] += cost_of(static_cast<unsigned char>(row[i] - (prior[i] >> 1)));
        sum[4] += cost_of(static_cast<unsigned char>(row[i] - prior[i]));
    }
    // Blocks of 4096 bytes in 32-bit sums (at most 128 * 4096 each).
    for (std::size_t start = b; start < n; start += 4096) {
        const std::size_t end = std::min(n, start + 4096);
        unsigned s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0;
        for (std::size_t i = start; i < end; ++i) {
            const unsigned char x = row[i], a = row[i - b], up = prior[i], c = prior[i - b];
            s0 += cost_of(x);
            s1 += cost_of(static_cast<unsigned char>(x - a));
            s2 += cost_of(static_cast<unsigned char>(x - up));
            s3 += cost_of(static_cast<unsigned char>(x - ((a + up) >> 1)));
            s4 += cost_of(static_cast<unsigned char>(x - paeth_predict(a, up, c)));
        }
        sum[0] += s0;
        sum[1] += s1;
        sum[2] += s2;
        sum[3] += s3;
        sum[4] += s4;
    }
    unsigned type = 0;
    for (unsigned t = 1; t < 5; ++t)
        if (sum[t] < sum[type]) type = t;
    out[0] = static_cast<unsigned char>(type);
    unsigned char* f = out + 1;
    switch (type) {
    case 0: std::memcpy(f, row, n); break;
    case 1:
        for (std::size_t i = 0; i < b; ++i)
            f[i] = row[i];
        for (std::size_t i = b; i < n; ++i)
            f[i] = static_cast<unsigned char>(row[i] - row[i - b]);
        break;
    case 2:
        for (std::size_t i = 0; i < n; ++i)
            f[i] = static_cast<unsigned char>(row[i] - prior[i]);
        break;
    case 3:
        for (std::size_t i = 0; i < b; ++i)
            f[i] = static_cast<unsigned char>(row[i] - (prior[i] >> 1));
        for (std::size_t i = b; i < n; ++i)
            f[i] = static_cast<unsigned char>(row[i] - ((row[i - b] + prior[i]) >> 1));
        break;
    default:
        for (std::size_t i = 0; i < b; ++i)
            f[i] = static_cast<unsigned char>(row[i] - prior[i]);
        for (std::size_t i = b; i < n; ++i)
            f[i] = static_cast<unsigned char>(row[i] -
                                              paeth_predict(row[i - b], prior[i], prior[i - b]));
        break;
    }
}

/// One band: its unfiltered big-endian rows (with the row above, or zeros)
/// in; a piece of the deflate stream and the Adler-32 of its filtered bytes
/// out.
struct Band {
    std::vector<unsigned char> raw;  // (rows + 1) * row_bytes: prior row first
    int rows = 0;
    bool last = false;
    std::vector<unsigned char> out;
    std::uint32_t adler = 1;
    std::size_t filtered_size = 0;
};

// 16-bit samples arrive in host order; PNG stores them big-endian. Swapped
// here, on the band's own thread (the prior row is the band's own copy).
void to_big_endian_16(std::vector<unsigned char>& raw) noexcept {
    unsigned char* p = raw.data();
    const std::size_t n = raw.size() / 2;
    for (std::size_t k = 0; k < n; ++k) {
        std::uint16_t v;
        std::memcpy(&v, p + 2 * k, 2);
        v = static_cast<std::uint16_t>((v >> 8) | (v << 8));
        std::memcpy(p + 2 * k, &v, 2);
    }
}

Status compress_band(Band& band, std::size_t row_bytes, int bpp, int level, bool swap16) {
    if (swap16) to_big_endian_16(band.raw);
    const std::size_t stride = row_bytes + 1;
    const std::size_t n = stride * static_cast<std::size_t>(band.rows);
    const auto filtered_buf = std::make_unique_for_overwrite<unsigned char[]>(n);
    unsigned char* const filtered = filtered_buf.get();
    for (int y = 0; y < band.rows; ++y) {
        const unsigned char* prior = band.raw.data() + row_bytes * static_cast<std::size_t>(y);
        filter_row(prior + row_bytes, prior, row_bytes, bpp,
                   filtered + stride * static_cast<std::size_t>(y));
    }
    band.raw = {};
    band.filtered_size = n;
    band.adler = static_cast<std::uint32_t>(libdeflate_adler32(1, filtered, n));
    if (level == 0) {
        // Stored blocks of up to 65535 bytes; the band's last block is final
        // only in the last band.
        const std::size_t blocks = std::max<std::size_t>(1, (n + 65534) / 65535);
        band.out.resize(n + 5 * blocks);
        unsigned char* o = band.out.data();
        for (std::size_t at = 0, k = 0; k < blocks; ++k) {
            const std::size_t len = std::min<std::size_t>(65535, n - at);
            *o++ = (band.last && k + 1 == blocks) ? 1 : 0;
            *o++ = static_cast<unsigned char>(len);
            *o++ = static_cast<unsigned char>(len >> 8);
            *o++ = static_cast<unsigned char>(~len);
            *o++ = static_cast<unsigned char>(~len >> 8);
            std::memcpy(o, filtered + at, len);
            o += len;
            at += len;
        }
        return {};
    }
    if (level == 1) {
        isal_zstream z;
        isal_deflate_stateless_init(&z);
        std::vector<unsigned char> level_buf(ISAL_DEF_LVL1_DEFAULT);
        band.out.resize(n + n / 8 + 1024);
        z.next_in = filtered;
        z.avail_in = static_cast<std::uint32_t>(n);
        z.next_out = band.out.data();
        z.avail_out = static_cast<std::uint32_t>(band.out.size());
        z.level = 1;
        z.level_buf = level_buf.data();
        z.level_buf_size = static_cast<std::uint32_t>(level_buf.size());
        z.gzip_flag = IGZIP_DEFLATE;
        z.end_of_stream = band.last ? 1 : 0;
        z.flush = band.last ? NO_FLUSH : FULL_FLUSH;
        const int r = isal_deflate_stateless(&z);
        if (r != COMP_OK || z.avail_in != 0)
            return internal_error("ISA-L deflate failed (" + std::to_string(r) + ")");
        band.out.resize(z.total_out);
        return {};
    }
    libdeflate_compressor* c = libdeflate_alloc_compressor(level);
    if (c == nullptr) return input_error("out of memory (libdeflate)");
    band.out.resize(libdeflate_deflate_compress_bound(c, n) + 8);
    const std::size_t size =
        libdeflate_deflate_compress(c, filtered, n, band.out.data(), band.out.size());
    libdeflate_free_compressor(c);
    if (size == 0) return internal_error("libdeflate compression failed");
    band.out.resize(size);
    if (!band.last && !deflate_make_joinable(band.out, size))
        return internal_error("libdeflate output is not a complete deflate stream");
    return {};
}

bool valid_key(const std::string& key) {
    if (key.empty() || key.size() > 79) return false;
    for (const char ch : key)
        if (ch == '\0') return false;
    return true;
}

}  // namespace

struct PngEncoder::State {
    int width = 0, height = 0, channels = 0, depth = 0, level = 6, threads = 1;
    std::size_t row_bytes = 0;
    int bpp = 0, band_rows = 1;
    int rows_in = 0;
    Sink sink;
    Band current;
    std::vector<unsigned char> last_row;  // unfiltered row above the current band
    std::deque<std::future<Status>> in_flight;
    std::deque<std::unique_ptr<Band>> bands;  // same order as in_flight
    std::uint32_t adler = 1;
    bool header_done = false, idat_started = false, failed = false, finished = false;

    Status chunk(const char* type, const unsigned char* data, std::size_t n) {
        unsigned char head[8];
        put_be32(head, static_cast<std::uint32_t>(n));
        std::memcpy(head + 4, type, 4);
        std::uint32_t crc = static_cast<std::uint32_t>(libdeflate_crc32(0, head + 4, 4));
        if (n > 0) crc = static_cast<std::uint32_t>(libdeflate_crc32(crc, data, n));
        unsigned char tail[4];
        put_be32(tail, crc);
        if (Status st = sink(head, 8); !st) return st;
        if (n > 0)
            if (Status st = sink(data, n); !st) return st;
        return sink(tail, 4);
    }

    Status emit(Band& band) {
        adler = static_cast<std::uint32_t>(
            adler32_combine(adler, band.adler, static_cast<z_off_t>(band.filtered_size)));
        std::vector<unsigned char>& d = band.out;
        if (!idat_started) {
            // zlib header: deflate, 32K window, FLEVEL as zlib sets it.
            const unsigned char flg = level <= 1   ? 0x01
                                      : level <= 5 ? 0x5E
                                      : level == 6 ? 0x9C
                                                   : 0xDA;
            d.insert(d.begin(), {0x78, flg});
            idat_started = true;
        }
        if (band.last) {
            unsigned char a[4];
            put_be32(a, adler);
            d.insert(d.end(), a, a + 4);
        }
        // IDAT chunks of at most 1 GiB (a band is one chunk unless a single
        // row is that long).
        constexpr std::size_t kMaxIdat = std::size_t{1} << 30;
        for (std::size_t at = 0; at < d.size(); at += kMaxIdat)
            if (Status st = chunk("IDAT", d.data() + at, std::min(kMaxIdat, d.size() - at)); !st)
                return st;
        return {};
    }

    Status drain(std::size_t keep) {
        while (in_flight.size() > keep) {
            Status st = in_flight.front().get();
            in_flight.pop_front();
            std::unique_ptr<Band> band = std::move(bands.front());
            bands.pop_front();
            if (!st) return st;
            if (Status e = emit(*band); !e) return e;
        }
        return {};
    }

    Status submit() {
        auto band = std::make_unique<Band>(std::move(current));
        current = Band{};
        band->last = rows_in == height;
        const std::size_t rb = row_bytes;
        // The next band's prior row is this band's last row.
        last_row.assign(band->raw.end() - static_cast<std::ptrdiff_t>(rb), band->raw.end());
        if (threads <= 1) {
            if (Status st = compress_band(*band, rb, bpp, level, depth == 16); !st) return st;
            return emit(*band);
        }
        Band* b = band.get();
        const int bp = bpp, lv = level;
        const bool swap16 = depth == 16;
        std::future<Status> f;
        try {
            f = std::async(std::launch::async, [b, rb, bp, lv, swap16] {
                try {
                    return compress_band(*b, rb, bp, lv, swap16);
                } catch (const std::bad_alloc&) {
                    return input_error("out of memory encoding the PNG");
                }
            });
        } catch (const std::system_error&) {
            // No thread: do it here.
            if (Status st = drain(0); !st) return st;
            if (Status st = compress_band(*band, rb, bpp, level, depth == 16); !st) return st;
            return emit(*band);
        }
        in_flight.push_back(std::move(f));
        bands.push_back(std::move(band));
        return drain(static_cast<std::size_t>(threads));
    }
};

PngEncoder::PngEncoder() = default;
PngEncoder::~PngEncoder() {
    if (s_) {
        for (auto& f : s_->in_flight)
            if (f.valid()) f.wait();
    }
}

int PngEncoder::band_rows(std::size_t row_bytes, std::size_t band_bytes) noexcept {
    if (band_bytes == 0) band_bytes = kBandBytes;
    return static_cast<int>(std::clamp<std::size_t>(band_bytes / (row_bytes + 1), 1, 1u << 20));
}

Status PngEncoder::begin(int width, int height, int channels, int bit_depth,
                         const PngWriteOptions& o, Sink sink) {
    try {
        s_ = std::make_unique<State>();
        State& s = *s_;
        if (width < 1 || height < 1)
            return internal_error("PNG size " + std::to_string(width) + "x" +
                                  std::to_string(height));
        if (channels < 1 || channels > 4)
            return internal_error("PNG holds 1-4 channels, not " + std::to_string(channels));
        if (bit_depth != 8 && bit_depth != 16)
            return internal_error("PNG bit depth " + std::to_string(bit_depth));
        if (o.level < 0 || o.level > 9)
            return internal_error("PNG compression level " + std::to_string(o.level));
        s.width = width;
        s.height = height;
        s.channels = channels;
        s.depth = bit_depth;
        s.level = o.level;
        s.threads = resolve_threads(o.exec.threads);
        s.bpp = channels * bit_depth / 8;
        s.row_bytes = static_cast<std::size_t>(width) * static_cast<std::size_t>(s.bpp);
        s.band_rows = band_rows(s.row_bytes, o.band_bytes);
        s.sink = std::move(sink);
        s.last_row.assign(s.row_bytes, 0);
        if (Status st = s.sink(kSignature, 8); !st) return st;
        unsigned char ihdr[13];
        put_be32(ihdr, static_cast<std::uint32_t>(width));
        put_be32(ihdr + 4, static_cast<std::uint32_t>(height));
        static constexpr unsigned char kType[5] = {0, 0, 4, 2, 6};
        ihdr[8] = static_cast<unsigned char>(bit_depth);
        ihdr[9] = kType[channels];
        ihdr[10] = ihdr[11] = ihdr[12] = 0;
        if (Status st = s.chunk("IHDR", ihdr, 13); !st) return st;
        // tIME first, then the text in order, as OpenImageIO writes them.
        std::vector<PngText> text;
        for (const auto& t : o.text) {
            if (iequals(t.key, "DateTime")) {
                if (t.value.empty()) continue;
                int Y = 0, M = 0, D = 0, h = 0, m = 0, sec = 0;
                char tail = 0;
                if (std::sscanf(t.value.c_str(), "%d:%d:%d %d:%d:%d%c", &Y, &M, &D, &h, &m, &sec,
                                &tail) != 6 ||
                    Y < 0 || Y > 65535 || M < 1 || M > 12 || D < 1 || D > 31 || h < 0 || h > 23 ||
                    m < 0 || m > 59 || sec < 0 || sec > 60)
                    continue;  // OIIO writes no tIME for a date it cannot scan
                const unsigned char tm[7] = {
                    static_cast<unsigned char>(Y >> 8), static_cast<unsigned char>(Y),
                    static_cast<unsigned char>(M),      static_cast<unsigned char>(D),
                    static_cast<unsigned char>(h),      static_cast<unsigned char>(m),
                    static_cast<unsigned char>(sec)};
                if (Status st = s.chunk("tIME", tm, 7); !st) return st;
                continue;
            }
            // Not written by OpenImageIO's PNG writer either.
            if (iequals(t.key, "planarconfig") || iequals(t.key, "compression") ||
                iequals(t.key, "ResolutionUnit") || iequals(t.key, "XResolution") ||
                iequals(t.key, "YResolution"))
                continue;
            const std::string key = key_of_oiio_name(t.key);
            if (!valid_key(key))
                return internal_error("PNG text key '" + key + "' is not 1-79 bytes without NUL");
            text.push_back({key, t.value});
        }
        for (const auto& t : text) {
            std::vector<unsigned char> d(t.key.begin(), t.key.end());
            d.push_back(0);
            d.insert(d.end(), t.value.begin(), t.value.end());
            if (Status st = s.chunk("tEXt", d.data(), d.size()); !st) return st;
        }
        s.header_done = true;
        return {};
    } catch (const std::bad_alloc&) {
        return input_error("out of memory encoding the PNG");
    }
}

Status PngEncoder::write_rows(int count, const void* rows) {
    if (!s_ || !s_->header_done || s_->failed || s_->finished)
        return internal_error("PNG encoder not ready");
    State& s = *s_;
    if (count < 0 || count > s.height - s.rows_in) return internal_error("too many PNG rows");
    try {
        const auto* src = static_cast<const unsigned char*>(rows);
        for (int i = 0; i < count; ++i) {
            if (s.current.rows == 0) {
                const std::size_t rows_here =
                    static_cast<std::size_t>(std::min(s.band_rows, s.height - s.rows_in));
                s.current.raw.reserve((rows_here + 1) * s.row_bytes);
                s.current.raw.assign(s.last_row.begin(), s.last_row.end());
            }
            const std::size_t at = s.current.raw.size();
            s.current.raw.resize(at + s.row_bytes);
            unsigned char* d = s.current.raw.data() + at;
            std::memcpy(d, src, s.row_bytes);  // host order: the band's thread swaps
            src += s.row_bytes;
            ++s.current.rows;
            ++s.rows_in;
            if (s.current.rows == s.band_rows || s.rows_in == s.height) {
                if (Status st = s.submit(); !st) {
                    s.failed = true;
                    return st;
                }
            }
        }
        return {};
    } catch (const std::bad_alloc&) {
        s.failed = true;
        return input_error("out of memory encoding the PNG");
    }
}

Status PngEncoder::finish() {
    if (!s_ || !s_->header_done || s_->failed || s_->finished)
        return internal_error("PNG encoder not ready");
    State& s = *s_;
    if (s.rows_in != s.height)
        return internal_error("PNG has " + std::to_string(s.rows_in) + " of " +
                              std::to_string(s.height) + " rows");
    if (Status st = s.drain(0); !st) {
        s.failed = true;
        return st;
    }
    s.finished = true;
    return s.chunk("IEND", nullptr, 0);
}

Status png_encode(const PixelBuffer& px, const PngWriteOptions& o,
                  std::vector<unsigned char>& out) {
    if (px.type() != PixelType::u8 && px.type() != PixelType::u16)
        return internal_error("png_encode takes 8- or 16-bit samples");
    try {
        out.clear();
        PngEncoder enc;
        auto sink = [&out](const unsigned char* p, std::size_t n) {
            out.insert(out.end(), p, p + n);
            return Status{};
        };
        if (Status st = enc.begin(px.width(), px.height(), px.channels(),
                                  px.type() == PixelType::u8 ? 8 : 16, o, sink);
            !st)
            return st;
        if (Status st = enc.write_rows(px.height(), px.bytes()); !st) return st;
        return enc.finish();
    } catch (const std::bad_alloc&) {
        return input_error("out of memory encoding the PNG");
    }
}

}  // namespace bumpkit::detail
