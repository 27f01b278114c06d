// Tier 1: bumpkit's own PNG codec (src/png_codec.hpp, issue 14) against
// OpenImageIO and zlib: every PNG under testdata/ decodes to OIIO's floats
// (or both refuse), every encoded output reads back through OIIO and through
// zlib's inflate to the same samples, the bytes do not depend on the thread
// count, text round-trips as OIIO names it, and malformed files are errors.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "bumpkit/io.hpp"
#include "contract.hpp"
#include "format_guard.hpp"
#include "png_codec.hpp"
#include "run.hpp"
#include "scoped_env.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using namespace bumpkit::detail;

namespace {

using Bytes = std::vector<unsigned char>;

Bytes file_bytes(const std::string& path) {
    const std::string s = test::read_bytes(path);
    return Bytes(s.begin(), s.end());
}

/// What OIIO gives for a PNG in memory: floats and its string attributes,
/// or ok = false. Files the format guard
/// refuses count as refused, as bumpkit's reader refuses them before OIIO.
struct OiioResult {
    bool ok = false;
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;
    std::vector<PngText> text;
};

OiioResult oiio_read(Bytes bytes, bool pixels = true) {
    OiioResult r;
    const ReadAt read = [&](std::uint64_t off, unsigned char* dst, std::size_t n) -> std::size_t {
        if (off >= bytes.size()) return 0;
        const std::size_t k = std::min<std::size_t>(n, bytes.size() - off);
        std::memcpy(dst, bytes.data() + off, k);
        return k;
    };
    if (!png_layout_problem(read, bytes.size()).empty()) return r;
    drop_png_compressed_text(bytes);
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    OIIO::Filesystem::IOMemReader proxy(bytes.data(), bytes.size());
    auto in = OIIO::ImageInput::create("png", false, &config, &proxy);
    if (!in) return r;
    OIIO::ImageSpec spec;
    if (!(in->set_ioproxy(&proxy) && in->open("mem.png", spec, config))) return r;
    r.width = spec.width;
    r.height = spec.height;
    r.channels = spec.nchannels;
    for (const auto& p : spec.extra_attribs)
        if (p.type() == OIIO::TypeDesc::STRING)
            r.text.push_back({p.name().string(), p.get_string()});
    if (pixels) {
        r.pixels.resize(static_cast<std::size_t>(spec.width) *
                        static_cast<std::size_t>(spec.height) *
                        static_cast<std::size_t>(spec.nchannels));
        if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, r.pixels.data()))
            return r;
    }
    r.ok = true;
    return r;
}

/// Our decode of a whole file by both paths; "" or the error cause.
struct OurResult {
    std::string open_error, all_error, rows_error;
    PngHeader header;
    bool fast = false;
    std::vector<float> all, rows;
};

OurResult our_read(const Bytes& bytes, bool pixels = true) {
    OurResult r;
    PngDecoder d;
    if (Status s = d.open(bytes.data(), bytes.size()); !s) {
        r.open_error = s.cause();
        return r;
    }
    r.header = d.header();
    r.fast = d.supported_fast();
    if (!r.fast || !pixels) return r;
    const std::size_t n = static_cast<std::size_t>(r.header.width) *
                          static_cast<std::size_t>(r.header.height) *
                          static_cast<std::size_t>(r.header.channels);
    r.all.resize(n);
    if (Status s = d.read_all(r.all.data(), Execution{2}); !s) r.all_error = s.cause();
    PngDecoder d2;
    EXPECT_TRUE(d2.open(bytes.data(), bytes.size()).ok());
    r.rows.resize(n);
    // In uneven groups of rows, to cross every boundary.
    const std::size_t row = n / static_cast<std::size_t>(r.header.height);
    for (int y = 0, step = 1; y < r.header.height; y += step, step = step % 3 + 1) {
        const int count = std::min(step, r.header.height - y);
        if (Status s = d2.read_rows(count, r.rows.data() + row * static_cast<std::size_t>(y)); !s) {
            r.rows_error = s.cause();
            break;
        }
    }
    return r;
}

/// Our text equals OIIO's string attributes, in order, but for the
/// oiio:ColorSpace OIIO makes up itself (from sRGB, gAMA or its default).
void expect_same_text(const std::vector<PngText>& ours, std::vector<PngText> theirs) {
    const bool ours_has = std::any_of(ours.begin(), ours.end(),
                                      [](const PngText& t) { return t.key == "oiio:ColorSpace"; });
    if (!ours_has)
        std::erase_if(theirs, [](const PngText& t) { return t.key == "oiio:ColorSpace"; });
    ASSERT_EQ(ours.size(), theirs.size());
    for (std::size_t i = 0; i < theirs.size(); ++i) {
        EXPECT_EQ(ours[i].key, theirs[i].key);
        EXPECT_EQ(ours[i].value, theirs[i].value);
    }
}

std::vector<std::string> testdata_pngs() {
    std::vector<std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(test::testdata("")))
        if (e.is_regular_file() && e.path().extension() == ".png")
            files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    return files;
}

TEST(PngCodec, EveryTestdataPngDecodesLikeOiio) {
    int compared = 0, refused = 0, declined = 0, incomplete_text = 0;
    for (const std::string& path : testdata_pngs()) {
        SCOPED_TRACE(path);
        const Bytes bytes = file_bytes(path);
        OurResult ours = our_read(bytes, false);
        if (ours.open_error.empty() && !ours.fast) {
            ++declined;  // OIIO's job (palette, interlaced, tRNS, low bit depths)
            continue;
        }
        const bool big = ours.open_error.empty() &&
                         std::uint64_t(ours.header.width) * std::uint64_t(ours.header.height) >
                             (std::uint64_t{1} << 22);
        if (big) continue;  // the caller's max_pixels check refuses these first
        ours = our_read(bytes, true);
        const OiioResult theirs = oiio_read(bytes);
        const bool our_ok = ours.open_error.empty() && ours.all_error.empty();
        EXPECT_EQ(ours.all_error, ours.rows_error) << "whole-image and row paths disagree";
        EXPECT_EQ(our_ok, theirs.ok) << "ours: " << ours.open_error << ours.all_error;
        if (!our_ok) {
            ++refused;
            EXPECT_EQ(std::count(ours.open_error.begin(), ours.open_error.end(), '\n') +
                          std::count(ours.all_error.begin(), ours.all_error.end(), '\n'),
                      0);
            continue;
        }
        if (!theirs.ok) continue;
        ++compared;
        EXPECT_EQ(ours.header.width, theirs.width);
        EXPECT_EQ(ours.header.height, theirs.height);
        EXPECT_EQ(ours.header.channels, theirs.channels);
        EXPECT_TRUE(ours.all == theirs.pixels) << "pixels differ from OIIO's";
        EXPECT_TRUE(ours.rows == theirs.pixels) << "row-path pixels differ from OIIO's";
        if (ours.header.text_complete)
            expect_same_text(ours.header.text, theirs.text);
        else
            ++incomplete_text;
    }
    // The suite has good files, hostile files and layouts left to OIIO.
    EXPECT_GE(compared, 8);
    EXPECT_GE(refused, 8);
    EXPECT_GE(declined, 2);
    // The two textures with ICC profiles (OIIO decodes them into attributes).
    EXPECT_EQ(incomplete_text, 2);
}

// --- encoder ---------------------------------------------------------------

/// A test image: gradients, flat runs and noise, so every filter type wins
/// somewhere.
PixelBuffer test_image(int depth, int w, int h, int c, unsigned seed = 1) {
    PixelBuffer px(depth == 16 ? PixelType::u16 : PixelType::u8, w, h, c);
    std::mt19937 rng(seed);
    const int max = depth == 16 ? 65535 : 255;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k) {
                int v = 0;
                switch ((y / 3 + k) % 4) {
                case 0: v = (x * 37 + y * 11 + k * 1000) % (max + 1); break;
                case 1: v = (x / 5) * 97 % (max + 1); break;
                case 2: v = static_cast<int>(rng() % static_cast<unsigned>(max + 1)); break;
                default: v = ((x + y) * 257 + static_cast<int>(rng() % 5)) % (max + 1); break;
                }
                const std::size_t i = static_cast<std::size_t>(x * c + k);
                if (depth == 16)
                    px.row<std::uint16_t>(y)[i] = static_cast<std::uint16_t>(v);
                else
                    px.row<std::uint8_t>(y)[i] = static_cast<std::uint8_t>(v);
            }
    return px;
}

Bytes encode(const PixelBuffer& px, int level, int threads, std::vector<PngText> text = {},
             std::size_t band_bytes = 0) {
    PngWriteOptions o;
    o.band_bytes = band_bytes;
    o.level = level;
    o.exec.threads = threads;
    o.text = std::move(text);
    Bytes out;
    const Status s = png_encode(px, o, out);
    EXPECT_TRUE(s.ok()) << s.message();
    return out;
}

/// Samples of `px` as the floats a reader gives (code * (1 / max)).
std::vector<float> floats_of(const PixelBuffer& px) {
    std::vector<float> f;
    const std::size_t n =
        static_cast<std::size_t>(px.width()) * static_cast<std::size_t>(px.channels());
    for (int y = 0; y < px.height(); ++y)
        for (std::size_t i = 0; i < n; ++i)
            f.push_back(px.type() == PixelType::u16
                            ? static_cast<float>(px.row<std::uint16_t>(y)[i]) * (1.0f / 65535.0f)
                            : static_cast<float>(px.row<std::uint8_t>(y)[i]) * (1.0f / 255.0f));
    return f;
}

/// An independent reader: chunk walk, zlib inflate (checks the Adler-32) of
/// the joined IDATs, a scalar unfilter; the samples in host order as bytes
/// of px's layout, or "" when zlib or the layout refuses the file.
std::string zlib_samples(const Bytes& png, int w, int h, int c, int depth) {
    Bytes idat;
    for (std::size_t p = 8; p + 12 <= png.size();) {
        const std::uint32_t n = (std::uint32_t{png[p]} << 24) | (std::uint32_t{png[p + 1]} << 16) |
                                (std::uint32_t{png[p + 2]} << 8) | png[p + 3];
        if (std::memcmp(&png[p + 4], "IDAT", 4) == 0)
            idat.insert(idat.end(), png.begin() + static_cast<std::ptrdiff_t>(p + 8),
                        png.begin() + static_cast<std::ptrdiff_t>(p + 8 + n));
        p += 12 + n;
    }
    const std::size_t bpp = static_cast<std::size_t>(c * depth / 8);
    const std::size_t rb = static_cast<std::size_t>(w) * bpp;
    Bytes raw((rb + 1) * static_cast<std::size_t>(h) + 1);
    uLongf len = static_cast<uLongf>(raw.size());
    if (uncompress(raw.data(), &len, idat.data(), static_cast<uLong>(idat.size())) != Z_OK)
        return {};
    if (len != raw.size() - 1) return {};
    std::string out;
    Bytes prior(rb, 0), cur(rb);
    for (int y = 0; y < h; ++y) {
        const unsigned char* f = raw.data() + (rb + 1) * static_cast<std::size_t>(y);
        for (std::size_t i = 0; i < rb; ++i) {
            const int a = i >= bpp ? cur[i - bpp] : 0, b = prior[i],
                      cc = i >= bpp ? prior[i - bpp] : 0;
            int pred = 0;
            switch (f[0]) {
            case 0: pred = 0; break;
            case 1: pred = a; break;
            case 2: pred = b; break;
            case 3: pred = (a + b) / 2; break;
            case 4: {
                const int p = a + b - cc, pa = std::abs(p - a), pb = std::abs(p - b),
                          pc = std::abs(p - cc);
                pred = (pa <= pb && pa <= pc) ? a : pb <= pc ? b : cc;
                break;
            }
            default: return {};
            }
            cur[i] = static_cast<unsigned char>(f[1 + i] + pred);
        }
        for (std::size_t i = 0; i < rb; i += static_cast<std::size_t>(depth / 8)) {
            if (depth == 16) {
                const auto v = static_cast<std::uint16_t>((cur[i] << 8) | cur[i + 1]);
                out.append(reinterpret_cast<const char*>(&v), 2);
            } else {
                out.push_back(static_cast<char>(cur[i]));
            }
        }
        prior = cur;
    }
    return out;
}

void expect_reads_back(const PixelBuffer& px, const Bytes& png) {
    const std::vector<float> want = floats_of(px);
    const OiioResult theirs = oiio_read(png);
    ASSERT_TRUE(theirs.ok) << "OIIO cannot read the output";
    EXPECT_EQ(theirs.width, px.width());
    EXPECT_EQ(theirs.height, px.height());
    EXPECT_EQ(theirs.channels, px.channels());
    EXPECT_TRUE(theirs.pixels == want) << "OIIO reads other samples";
    const std::string z = zlib_samples(png, px.width(), px.height(), px.channels(),
                                       px.type() == PixelType::u16 ? 16 : 8);
    EXPECT_EQ(z, std::string(reinterpret_cast<const char*>(px.bytes()), px.size_bytes()))
        << "zlib reads other samples";
    const OurResult ours = our_read(png);
    EXPECT_EQ(ours.open_error + ours.all_error + ours.rows_error, "");
    EXPECT_TRUE(ours.all == want);
    EXPECT_TRUE(ours.rows == want);
    PngDecoder d;
    ASSERT_TRUE(d.open(png.data(), png.size()).ok());
    PixelBuffer raw(px.type(), px.width(), px.height(), px.channels());
    ASSERT_TRUE(d.read_rows_raw(px.height(), raw.bytes()).ok());
    EXPECT_EQ(std::memcmp(raw.bytes(), px.bytes(), px.size_bytes()), 0);
}

TEST(PngCodec, EveryLevelDepthAndChannelCountReadsBack) {
    for (int level = 0; level <= 9; ++level)
        for (int depth : {8, 16})
            for (int c = 1; c <= 4; ++c)
                for (const auto& [w, h] : {std::pair{1, 1}, std::pair{7, 5}, std::pair{33, 17}}) {
                    SCOPED_TRACE("level " + std::to_string(level) + " depth " +
                                 std::to_string(depth) + " channels " + std::to_string(c) + " " +
                                 std::to_string(w) + "x" + std::to_string(h));
                    const PixelBuffer px = test_image(depth, w, h, c);
                    expect_reads_back(px, encode(px, level, 2));
                }
}

// Small bands (4 KiB of filtered bytes) so that small images cross many
// band boundaries; the default 1 MiB bands are checked at the fast levels.
constexpr std::size_t kSmallBand = 4096;

TEST(PngCodec, ManyBandsAndWideRowsReadBackAtEveryLevel) {
    // 150 x 3 x 16-bit rows: 901 filtered bytes, 4 rows per band, so 46 rows
    // are 12 bands (the last one short).
    const PixelBuffer px = test_image(16, 150, 46, 3);
    ASSERT_EQ(PngEncoder::band_rows(150 * 6, kSmallBand), 4);
    for (int level = 0; level <= 9; ++level) {
        SCOPED_TRACE("level " + std::to_string(level));
        expect_reads_back(px, encode(px, level, 3, {}, kSmallBand));
        // 8-bit grey, 1 channel: the one-byte filter distance.
        const PixelBuffer grey = test_image(8, 300, 50, 1);
        expect_reads_back(grey, encode(grey, level, 2, {}, kSmallBand));
    }
    // Rows wider than a band: a band per row.
    const PixelBuffer wide = test_image(8, 3000, 5, 4);
    ASSERT_EQ(PngEncoder::band_rows(3000 * 4, kSmallBand), 1);
    expect_reads_back(wide, encode(wide, 6, 2, {}, kSmallBand));
    // The default bands: 9000 x 3 x 16-bit rows (54001 filtered bytes) are
    // 19 rows per band, so 40 rows are three bands.
    const PixelBuffer big = test_image(16, 9000, 40, 3);
    ASSERT_EQ(PngEncoder::band_rows(9000 * 6), 19);
    for (int level : {0, 1, 6}) {
        SCOPED_TRACE("default bands, level " + std::to_string(level));
        expect_reads_back(big, encode(big, level, 2));
    }
}

TEST(PngCodec, BytesDoNotDependOnTheThreadCount) {
    const PixelBuffer px = test_image(16, 150, 46, 3);
    for (int level = 0; level <= 9; ++level) {
        SCOPED_TRACE("level " + std::to_string(level));
        const Bytes one = encode(px, level, 1, {}, kSmallBand);
        for (int threads : {2, 3, 8})
            EXPECT_TRUE(encode(px, level, threads, {}, kSmallBand) == one) << threads << " threads";
    }
    const PixelBuffer big = test_image(16, 9000, 40, 3);
    EXPECT_TRUE(encode(big, 6, 1) == encode(big, 6, 3));
}

TEST(PngCodec, StreamingWritesMatchTheWholeBuffer) {
    // Rows given one, two and five at a time make the same bytes, and the sink
    // sees them as they are made (bands before the last row).
    const PixelBuffer px = test_image(16, 150, 46, 3);
    const Bytes whole = encode(px, 6, 2, {}, kSmallBand);
    Bytes streamed;
    std::size_t before_last = 0;
    PngEncoder enc;
    PngWriteOptions o;
    o.exec.threads = 1;  // each band is written as soon as it is made
    o.band_bytes = kSmallBand;
    ASSERT_TRUE(enc.begin(px.width(), px.height(), px.channels(), 16, o,
                          [&](const unsigned char* p, std::size_t n) {
                              streamed.insert(streamed.end(), p, p + n);
                              return Status{};
                          })
                    .ok());
    for (int y = 0, step = 1; y < px.height(); y += step, step = step == 1   ? 2
                                                                 : step == 2 ? 5
                                                                             : 1) {
        if (y + step >= px.height()) before_last = streamed.size();
        ASSERT_TRUE(enc.write_rows(std::min(step, px.height() - y), px.row<std::uint16_t>(y)).ok());
    }
    ASSERT_TRUE(enc.finish().ok());
    EXPECT_TRUE(streamed == whole);
    EXPECT_GT(before_last, whole.size() / 2) << "bands were held back instead of written";
}

TEST(PngCodec, EncoderRefusesMisuseAndPassesSinkErrors) {
    PngEncoder enc;
    PngWriteOptions o;
    auto sink = [](const unsigned char*, std::size_t) { return Status{}; };
    EXPECT_EQ(enc.begin(0, 1, 1, 8, o, sink).code(), ErrorCode::internal);
    EXPECT_EQ(enc.begin(1, 1, 5, 8, o, sink).code(), ErrorCode::internal);
    EXPECT_EQ(enc.begin(1, 1, 1, 12, o, sink).code(), ErrorCode::internal);
    o.level = 10;
    EXPECT_EQ(enc.begin(1, 1, 1, 8, o, sink).code(), ErrorCode::internal);
    o.level = 6;
    ASSERT_TRUE(enc.begin(2, 2, 1, 8, o, sink).ok());
    const unsigned char rows[4] = {1, 2, 3, 4};
    EXPECT_FALSE(enc.finish().ok()) << "finish before every row";
    PngEncoder enc2;
    ASSERT_TRUE(enc2.begin(2, 2, 1, 8, o, sink).ok());
    EXPECT_FALSE(enc2.write_rows(3, rows).ok()) << "more rows than the height";
    // A sink error (a full disk) comes back unchanged.
    PngEncoder enc3;
    int calls = 0;
    const auto failing = [&](const unsigned char*, std::size_t) {
        return ++calls > 3 ? Status::error(ErrorCode::output, "write", "x.png", "disk full")
                           : Status{};
    };
    Status s = enc3.begin(2, 2, 1, 8, o, failing);
    if (s) s = enc3.write_rows(2, rows);
    if (s) s = enc3.finish();
    EXPECT_EQ(s.code(), ErrorCode::output);
    EXPECT_EQ(s.cause(), "disk full");
}

TEST(PngCodec, LevelsTradeSizeForSpeed) {
    // Stored is the raw size plus headers; every compressing level is far
    // smaller on a compressible image; 9 is no larger than 6, 6 no larger than 1.
    const PixelBuffer px = test_image(16, 600, 46, 3);
    const std::size_t stored = encode(px, 0, 2).size();
    EXPECT_GT(stored, px.size_bytes());
    const std::size_t l1 = encode(px, 1, 2).size(), l6 = encode(px, 6, 2).size(),
                      l9 = encode(px, 9, 2).size();
    EXPECT_LT(l1, stored * 3 / 4);
    EXPECT_LE(l6, l1);
    EXPECT_LE(l9, l6);
}

TEST(PngCodec, FloatsMatchOiioForEveryCode) {
    // All 65536 16-bit codes and all 256 8-bit codes: code * (1 / max), as
    // OIIO converts, not code / max (they differ by an ulp for some codes).
    PixelBuffer px16(PixelType::u16, 256, 256, 1);
    for (int i = 0; i < 65536; ++i)
        px16.row<std::uint16_t>(0)[i] = static_cast<std::uint16_t>(i);
    PixelBuffer px8(PixelType::u8, 256, 1, 1);
    for (int i = 0; i < 256; ++i)
        px8.row<std::uint8_t>(0)[i] = static_cast<std::uint8_t>(i);
    for (const PixelBuffer* px : {&px16, &px8}) {
        const Bytes png = encode(*px, 1, 1);
        const OiioResult theirs = oiio_read(png);
        const OurResult ours = our_read(png);
        ASSERT_TRUE(theirs.ok);
        EXPECT_TRUE(ours.all == theirs.pixels);
        EXPECT_TRUE(ours.rows == theirs.pixels);
    }
}

// --- text ------------------------------------------------------------------

TEST(PngCodec, TextRoundTripsAsOiioNamesIt) {
    // What cli/common.cpp writes, with SOURCE_DATE_EPOCH's DateTime: OIIO
    // reads our file and its own file with the same attributes, and our
    // decoder reports them too.
    const std::vector<PngText> meta = {{"DateTime", "2023:11:14 22:13:20"},
                                       {"Software", "bumpkit 0.1.0"},
                                       {"ImageDescription", "bumpkit from-height --depth 16"},
                                       {"bumpkit:version", "0.1.0"},
                                       {"bumpkit:hash", "d9dca6c45e8c3842"},
                                       {"Artist", "someone"},
                                       {"DocumentName", "a title"},
                                       {"oiio:ColorSpace", "sRGB"}};
    const PixelBuffer px = test_image(16, 8, 8, 3);
    const Bytes ours_png = encode(px, 6, 1, meta);

    const std::string dir = test::temp_dir("png_codec_text");
    WriteOptions wo;
    wo.type = PixelType::u16;
    for (const auto& t : meta)
        if (t.key != "DateTime") wo.metadata.emplace_back(t.key, t.value);
    const test::ScopedEnv epoch("SOURCE_DATE_EPOCH", "1700000000");
    ASSERT_TRUE(write_image(dir + "/oiio.png", px, wo).ok());
    const OiioResult from_oiio_file = oiio_read(file_bytes(dir + "/oiio.png"), false);
    const OiioResult from_ours = oiio_read(ours_png, false);
    ASSERT_TRUE(from_oiio_file.ok);
    ASSERT_TRUE(from_ours.ok);
    expect_same_text(from_ours.text, from_oiio_file.text);
    // Our decoder reports what OIIO reports, for our file and for OIIO's.
    expect_same_text(our_read(ours_png, false).header.text, from_ours.text);
    expect_same_text(our_read(file_bytes(dir + "/oiio.png"), false).header.text,
                     from_oiio_file.text);
    // The DateTime became a tIME chunk, the description a "Description".
    const auto has = [&](const char* s) {
        return std::search(ours_png.begin(), ours_png.end(), s, s + std::strlen(s)) !=
               ours_png.end();
    };
    EXPECT_TRUE(has("tIME"));
    EXPECT_TRUE(has("Description"));
    EXPECT_FALSE(has("ImageDescription"));
}

TEST(PngCodec, RefusesBadTextKeys) {
    const PixelBuffer px = test_image(8, 2, 2, 1);
    PngWriteOptions o;
    Bytes out;
    o.text = {{"", "empty key"}};
    EXPECT_FALSE(png_encode(px, o, out).ok());
    o.text = {{std::string(80, 'k'), "long key"}};
    EXPECT_FALSE(png_encode(px, o, out).ok());
}

// --- malformed files ---------------------------------------------------------

/// A small valid PNG with two IDAT chunks and a tEXt after them.
Bytes small_png() {
    const PixelBuffer px = test_image(8, 16, 16, 3);
    Bytes png = encode(px, 6, 1, {{"k", "v"}});
    return png;
}

std::uint32_t rd32(const Bytes& b, std::size_t p) {
    return (std::uint32_t{b[p]} << 24) | (std::uint32_t{b[p + 1]} << 16) |
           (std::uint32_t{b[p + 2]} << 8) | b[p + 3];
}
void wr32(Bytes& b, std::size_t p, std::uint32_t v) {
    b[p] = static_cast<unsigned char>(v >> 24);
    b[p + 1] = static_cast<unsigned char>(v >> 16);
    b[p + 2] = static_cast<unsigned char>(v >> 8);
    b[p + 3] = static_cast<unsigned char>(v);
}
/// Offset of the first chunk of this type.
std::size_t find_chunk(const Bytes& b, const char* type) {
    for (std::size_t p = 8; p + 12 <= b.size(); p += 12 + rd32(b, p))
        if (std::memcmp(&b[p + 4], type, 4) == 0) return p;
    return 0;
}
void fix_crc(Bytes& b, std::size_t p) {
    const std::uint32_t n = rd32(b, p);
    wr32(b, p + 8 + n, static_cast<std::uint32_t>(crc32(0, &b[p + 4], n + 4)));
}
/// A chunk with a correct CRC.
Bytes chunk(const char* type, const Bytes& data) {
    const auto n = static_cast<std::uint32_t>(data.size());
    Bytes c = {static_cast<unsigned char>(n >> 24), static_cast<unsigned char>(n >> 16),
               static_cast<unsigned char>(n >> 8), static_cast<unsigned char>(n)};
    for (int i = 0; i < 4; ++i)
        c.push_back(static_cast<unsigned char>(type[i]));
    for (const unsigned char v : data)
        c.push_back(v);
    const auto crc = static_cast<std::uint32_t>(crc32(0, c.data() + 4, n + 4));
    for (int shift = 24; shift >= 0; shift -= 8)
        c.push_back(static_cast<unsigned char>(crc >> shift));
    return c;
}

/// The error cause of our decode ("" when it succeeds), both paths agreeing.
std::string our_error(const Bytes& png) {
    const OurResult r = our_read(png);
    if (!r.open_error.empty()) return r.open_error;
    EXPECT_EQ(r.all_error, r.rows_error);
    return r.all_error;
}

TEST(PngCodec, EveryTruncationIsAnError) {
    const Bytes png = small_png();
    ASSERT_EQ(our_error(png), "");
    for (std::size_t n = 0; n < png.size(); ++n) {
        const Bytes cut(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(n));
        const std::string e = our_error(cut);
        EXPECT_NE(e, "") << n << " bytes";
        EXPECT_EQ(e.find('\n'), std::string::npos);
    }
}

TEST(PngCodec, EveryByteFlipIsRefusedOrHarmless) {
    // A flipped byte in a critical chunk or its CRC is always an error (the
    // CRC covers it); in an ancillary chunk the chunk is dropped. Whatever
    // decodes must decode to the original pixels.
    const Bytes png = small_png();
    const OurResult good = our_read(png);
    const std::size_t text = find_chunk(png, "tEXt");
    ASSERT_NE(text, 0u);
    for (std::size_t i = 0; i < png.size(); ++i) {
        Bytes bad = png;
        bad[i] ^= 0x10;
        const OurResult r = our_read(bad);
        const bool ok = r.open_error.empty() && r.all_error.empty() && r.fast;
        const bool in_text = i >= text && i < text + 12 + rd32(png, text);
        if (ok) {
            EXPECT_TRUE(in_text) << "flip at byte " << i << " accepted";
            EXPECT_TRUE(r.all == good.all);
        }
    }
}

TEST(PngCodec, NamesEachCorruption) {
    const Bytes png = small_png();
    const std::size_t idat = find_chunk(png, "IDAT");
    const std::size_t iend = find_chunk(png, "IEND");
    const std::uint32_t idat_len = rd32(png, idat);
    {
        Bytes b = png;
        b[0] = 'x';
        EXPECT_EQ(our_error(b), "not a PNG file (bad signature)");
    }
    {
        Bytes b = png;
        b[idat + 8 + idat_len] ^= 1;  // IDAT CRC
        EXPECT_NE(our_error(b).find("CRC mismatch in chunk 'IDAT'"), std::string::npos);
    }
    {
        Bytes b = png;
        b[8 + 8 + 8] = 7;  // bit depth 7
        fix_crc(b, 8);
        EXPECT_EQ(our_error(b), "bad IHDR: bit depth 7 with colour type 2");
    }
    {
        Bytes b = png;
        wr32(b, 8 + 8, 0);  // width 0
        fix_crc(b, 8);
        EXPECT_EQ(our_error(b), "bad IHDR: image size 0x16");
    }
    {
        // Adler-32 flipped, CRC fixed: the zlib stream is corrupt.
        Bytes b = png;
        b[idat + 8 + idat_len - 1] ^= 1;
        fix_crc(b, idat);
        EXPECT_NE(our_error(b).find("corrupt image data"), std::string::npos) << our_error(b);
    }
    {
        // IEND missing.
        Bytes b(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(iend));
        EXPECT_EQ(our_error(b), "truncated PNG: the file ends before IEND");
    }
    {
        // An IDAT after another chunk.
        Bytes b(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(iend));
        const Bytes text_chunk = chunk("tEXt", {'a', 0, 'b'});
        const Bytes extra = chunk("IDAT", {});
        b.insert(b.end(), text_chunk.begin(), text_chunk.end());
        b.insert(b.end(), extra.begin(), extra.end());
        b.insert(b.end(), png.begin() + static_cast<std::ptrdiff_t>(iend), png.end());
        EXPECT_NE(our_error(b).find("not consecutive"), std::string::npos) << our_error(b);
    }
    // Re-compressed image data: too short, too long, a bad filter type.
    const std::size_t rb = 16 * 3 + 1;
    Bytes filtered(rb * 16, 0);
    auto with_data = [&](const Bytes& raw) {
        Bytes z(compressBound(static_cast<uLong>(raw.size())));
        uLongf zn = static_cast<uLongf>(z.size());
        compress(z.data(), &zn, raw.data(), static_cast<uLong>(raw.size()));
        z.resize(zn);
        Bytes b(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(idat));
        const Bytes c = chunk("IDAT", z);
        b.insert(b.end(), c.begin(), c.end());
        const Bytes e = chunk("IEND", {});
        b.insert(b.end(), e.begin(), e.end());
        return b;
    };
    EXPECT_EQ(our_error(with_data(filtered)), "");
    EXPECT_NE(our_error(with_data(Bytes(filtered.begin(), filtered.end() - 1)))
                  .find("not enough image data"),
              std::string::npos);
    Bytes longer = filtered;
    longer.push_back(0);
    EXPECT_NE(our_error(with_data(longer)).find("too much image data"), std::string::npos);
    Bytes bad_filter = filtered;
    bad_filter[rb * 5] = 5;
    EXPECT_EQ(our_error(with_data(bad_filter)),
              "bad row filter type 5 in row 5 (the types are 0-4)");
    {
        // A bad filter type and a cut-off tail: both paths name the filter
        // (the first problem in stream order; read_all once named the tail).
        Bytes b = with_data(bad_filter);
        b.resize(b.size() - 4);
        EXPECT_EQ(our_error(b), "bad row filter type 5 in row 5 (the types are 0-4)");
    }
    {
        // Extra bytes after the zlib stream inside the IDAT.
        Bytes z(compressBound(static_cast<uLong>(filtered.size())));
        uLongf zn = static_cast<uLongf>(z.size());
        compress(z.data(), &zn, filtered.data(), static_cast<uLong>(filtered.size()));
        z.resize(zn);
        z.push_back(0);
        Bytes b(png.begin(), png.begin() + static_cast<std::ptrdiff_t>(idat));
        const Bytes c = chunk("IDAT", z);
        b.insert(b.end(), c.begin(), c.end());
        const Bytes e = chunk("IEND", {});
        b.insert(b.end(), e.begin(), e.end());
        EXPECT_EQ(our_error(b), "extra data after the end of the zlib stream");
    }
}

TEST(PngCodec, DeclinesWhatItDoesNotDecode) {
    // Palette, tRNS, interlaced and low bit depths are left to OIIO.
    for (const char* name : {"bad/valid_palette.png", "bad/valid_adam7_16.png"}) {
        const Bytes b = file_bytes(test::testdata(name));
        PngDecoder d;
        ASSERT_TRUE(d.open(b.data(), b.size()).ok()) << name;
        EXPECT_FALSE(d.supported_fast()) << name;
        float f = 0;
        EXPECT_EQ(d.read_rows(1, &f).code(), ErrorCode::internal);
    }
    Bytes png = small_png();
    const std::size_t idat = find_chunk(png, "IDAT");
    const Bytes trns = chunk("tRNS", {0, 1, 0, 2, 0, 3});
    png.insert(png.begin() + static_cast<std::ptrdiff_t>(idat), trns.begin(), trns.end());
    PngDecoder d;
    ASSERT_TRUE(d.open(png.data(), png.size()).ok());
    EXPECT_FALSE(d.supported_fast());
}

TEST(PngCodec, JoinedDeflateStreamsInflateAsOne) {
    // Two libdeflate streams, the first made joinable, inflate (zlib, raw)
    // to the concatenation of their inputs.
    std::mt19937 rng(3);
    Bytes a(200000), b(150000);
    for (auto& v : a)
        v = static_cast<unsigned char>(rng() % 7);
    for (auto& v : b)
        v = static_cast<unsigned char>(rng() % 13);
    for (int level : {1, 6, 12}) {
        auto* c = libdeflate_alloc_compressor(level);
        Bytes za(libdeflate_deflate_compress_bound(c, a.size())),
            zb(libdeflate_deflate_compress_bound(c, b.size()));
        za.resize(libdeflate_deflate_compress(c, a.data(), a.size(), za.data(), za.size()));
        zb.resize(libdeflate_deflate_compress(c, b.data(), b.size(), zb.data(), zb.size()));
        libdeflate_free_compressor(c);
        ASSERT_TRUE(deflate_make_joinable(za, za.size()));
        Bytes joined = za;
        joined.insert(joined.end(), zb.begin(), zb.end());
        Bytes out(a.size() + b.size() + 1);
        z_stream z{};
        ASSERT_EQ(inflateInit2(&z, -15), Z_OK);
        z.next_in = joined.data();
        z.avail_in = static_cast<uInt>(joined.size());
        z.next_out = out.data();
        z.avail_out = static_cast<uInt>(out.size());
        EXPECT_EQ(inflate(&z, Z_FINISH), Z_STREAM_END) << "level " << level;
        EXPECT_EQ(z.total_out, a.size() + b.size());
        EXPECT_EQ(z.avail_in, 0u);
        inflateEnd(&z);
        EXPECT_EQ(std::memcmp(out.data(), a.data(), a.size()), 0);
        EXPECT_EQ(std::memcmp(out.data() + a.size(), b.data(), b.size()), 0);
        // A cut-off stream is refused.
        Bytes cut(za.begin(), za.begin() + static_cast<std::ptrdiff_t>(za.size() / 2));
        EXPECT_FALSE(deflate_make_joinable(cut, cut.size()));
    }
}

}  // namespace
