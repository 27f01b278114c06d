// Tier 1: the structural checks run before a decoder sees a file.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "bumpkit/status.hpp"
#include "format_guard.hpp"

namespace {

using bumpkit::detail::png_layout_problem;
using bumpkit::detail::tga_colormap_problem;

bumpkit::detail::ReadAt reader(const std::string& bytes) {
    return [&bytes](std::uint64_t off, unsigned char* dst, std::size_t n) -> std::size_t {
        if (off >= bytes.size()) return 0;
        n = std::min<std::size_t>(n, bytes.size() - static_cast<std::size_t>(off));
        std::memcpy(dst, bytes.data() + off, n);
        return n;
    };
}

std::string be32(std::uint32_t v) {
    return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
            static_cast<char>(v)};
}

// A chunk with a dummy CRC: the walk checks lengths and types, not CRCs.
std::string chunk(const std::string& type, const std::string& data) {
    return be32(static_cast<std::uint32_t>(data.size())) + type + data + "CRC!";
}

const std::string kSig("\x89PNG\r\n\x1a\n", 8);

std::string problem(const std::string& png) {
    return png_layout_problem(reader(png), png.size());
}

}  // namespace

TEST(FormatGuard, SoundPngLayoutPasses) {
    const std::string png =
        kSig + chunk("IHDR", std::string(13, '\0')) + chunk("IDAT", "abc") + chunk("IEND", "");
    EXPECT_EQ(problem(png), "");
    // Bytes after IEND are not looked at; a missing IEND is the decoder's call.
    EXPECT_EQ(problem(png + "trailing junk"), "");
    EXPECT_EQ(problem(kSig + chunk("IHDR", std::string(13, '\0'))), "");
}

TEST(FormatGuard, ChunkPastTheEndIsTruncation) {
    std::string png = kSig + chunk("IHDR", std::string(13, '\0')) + chunk("IDAT", "abcdef");
    png.resize(png.size() - 5);
    const std::string p = problem(png);
    EXPECT_NE(p.find("truncated PNG"), std::string::npos) << p;
    EXPECT_NE(p.find("'IDAT' at byte 33 claims 6 bytes"), std::string::npos) << p;
}

TEST(FormatGuard, HugeLengthIsRefusedWithoutReadingIt) {
    const std::string png = kSig + chunk("IHDR", std::string(13, '\0')) + be32(0x7fffffffu) +
                            "tEXt" + std::string(20, 'x');
    EXPECT_NE(problem(png).find("claims 2147483647 bytes"), std::string::npos);
    const std::string over = kSig + be32(0x80000000u) + "tEXt" + std::string(8, 'x');
    EXPECT_NE(problem(over).find("limit is 2^31 - 1"), std::string::npos);
}

TEST(FormatGuard, BadChunkTypeAndCutHeaderAreRefused) {
    EXPECT_NE(problem(kSig + be32(0) + std::string("\x01\x02zz", 4) + "CRC!").find("no valid type"),
              std::string::npos);
    EXPECT_NE(problem(kSig + be32(0) + "IE").find("inside the chunk header"), std::string::npos);
}

namespace {

// An 8-bit colour-mapped TGA header: 4-entry 24-bit map starting at `first`.
std::string tga(int type, int w, int h, int first, const std::string& body) {
    std::string t(18, '\0');
    t[1] = 1;
    t[2] = static_cast<char>(type);
    t[3] = static_cast<char>(first);
    t[5] = 4;
    t[7] = 24;
    t[12] = static_cast<char>(w);
    t[14] = static_cast<char>(h);
    t[16] = 8;
    return t + std::string(12, '\x40') + body;
}

std::string tga_problem(const std::string& t) {
    return tga_colormap_problem(reader(t), t.size());
}

}  // namespace

TEST(FormatGuard, ColourIndicesInsideTheMapPass) {
    EXPECT_EQ(tga_problem(tga(1, 2, 2, 0, std::string("\x00\x01\x02\x03", 4))), "");
    // RLE: a run of 3 of index 2, then one raw index 1.
    EXPECT_EQ(tga_problem(tga(9, 2, 2, 0, std::string("\x82\x02\x00\x01", 4))), "");
    // With a first entry of 10, indices 10..13 are the map.
    EXPECT_EQ(tga_problem(tga(1, 2, 1, 10, "\x0a\x0d")), "");
    // Not colour-mapped: nothing to check.
    std::string grey = tga(3, 2, 2, 0, "abcd");
    grey[1] = 0;
    EXPECT_EQ(tga_problem(grey), "");
}

TEST(FormatGuard, ColourIndexOutsideTheMapIsRefused) {
    const std::string p = tga_problem(tga(1, 2, 2, 0, std::string("\x00\x01\x04\x03", 4)));
    EXPECT_NE(p.find("colour index 4 at texel 2"), std::string::npos) << p;
    EXPECT_NE(tga_problem(tga(9, 2, 2, 0, "\x83\x07")).find("colour index 7 at texel 0"),
              std::string::npos);
    EXPECT_NE(tga_problem(tga(1, 2, 1, 10, "\x0a\x09")).find("colour index 9"), std::string::npos);
    // A truncated index stream is left to the decoder.
    EXPECT_EQ(tga_problem(tga(1, 4, 4, 0, "\x00\x01")), "");
}

namespace {

std::string le32(std::int32_t v) {
    const auto u = static_cast<std::uint32_t>(v);
    return {static_cast<char>(u), static_cast<char>(u >> 8), static_cast<char>(u >> 16),
            static_cast<char>(u >> 24)};
}

std::string exr_attr(const std::string& name, const std::string& type, std::int32_t size,
                     const std::string& value) {
    return name + '\0' + type + '\0' + le32(size) + value;
}

const std::string kExrMagic("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);

std::string exr_problem(const std::string& f) {
    return bumpkit::detail::exr_header_problem(reader(f), f.size());
}

}  // namespace

TEST(FormatGuard, ExrAttributesThatFitPass) {
    const std::string f = kExrMagic + exr_attr("comment", "string", 5, "hello") +
                          exr_attr("pixelAspectRatio", "float", 4, "abcd") + '\0' + "offsets...";
    EXPECT_EQ(exr_problem(f), "");
    // Truncated inside a name: left to the decoder.
    EXPECT_EQ(exr_problem(kExrMagic + "comm"), "");
}

TEST(FormatGuard, ExrAttributeClaimingMoreThanTheFileIsRefused) {
    // The fuzz finding: a string attribute whose size field claims 1.9 GB.
    const std::string f =
        kExrMagic + exr_attr("bumpkit:polar:bits", "string", 1868759040, "mpression...") + '\0';
    const std::string p = exr_problem(f);
    EXPECT_NE(p.find("attribute 'bumpkit:polar:bits' (string) claims 1868759040 bytes"),
              std::string::npos)
        << p;
    EXPECT_NE(exr_problem(kExrMagic + exr_attr("x", "int", -4, "") + '\0').find("claims -4"),
              std::string::npos);
}

// A cause quoting a corrupt file's bytes (found by fuzz_image_read: an EXR
// attribute name holding a newline) still makes a one-line message.
TEST(FormatGuard, MessagesStayOneLine) {
    const auto s = bumpkit::Status::error(bumpkit::ErrorCode::input, "read", "a\nb.exr",
                                          "attribute 'x\ry' claims 5 bytes");
    EXPECT_EQ(s.message(), "read: a\\x0ab.exr: attribute 'x\\x0dy' claims 5 bytes");
}

// Fuzz finding: a 37-byte name in a file without the long-names flag still
// reached OpenEXR, which then allocated a later attribute's claimed 1.7 GB.
TEST(FormatGuard, ExrLongNamesAreWalkedToo) {
    const std::string name(37, 'n');
    const std::string f = kExrMagic + exr_attr(name, "string", 1769234796, "x") + '\0';
    EXPECT_NE(exr_problem(f).find("claims 1769234796 bytes"), std::string::npos) << exr_problem(f);
    EXPECT_NE(exr_problem(kExrMagic + std::string(300, 'n') + '\0').find("longer than 255"),
              std::string::npos);
}

TEST(FormatGuard, CompressedTextChunksAreDroppedAndNothingElse) {
    using bumpkit::detail::drop_png_compressed_text;
    const std::string ihdr = chunk("IHDR", std::string(13, '\1'));
    const std::string text = chunk("tEXt", std::string("Software\0bumpkit", 16));
    const std::string plain_itxt = chunk("iTXt", std::string("Key\0\0\0\0\0plain", 13));
    const std::string ztxt = chunk("zTXt", std::string("Key\0\0zlibdata", 13));
    const std::string zipped_itxt = chunk("iTXt", std::string("Key\0\1\0\0\0zlib", 12));
    const std::string cut_itxt = chunk("iTXt", "KeyWithoutNul");  // malformed: dropped too
    const std::string idat = chunk("IDAT", "pixels"), iend = chunk("IEND", "");
    const std::string in = kSig + ihdr + ztxt + text + zipped_itxt + idat + plain_itxt + cut_itxt +
                           ztxt + iend + "trailing";
    std::vector<unsigned char> png(in.begin(), in.end());
    EXPECT_EQ(drop_png_compressed_text(png), 4u);
    EXPECT_EQ(std::string(png.begin(), png.end()),
              kSig + ihdr + text + idat + plain_itxt + iend + "trailing");
    EXPECT_EQ(problem(std::string(png.begin(), png.end())), "");
    // Nothing to drop: unchanged; not a PNG: unchanged.
    EXPECT_EQ(drop_png_compressed_text(png), 0u);
    std::vector<unsigned char> other(ztxt.begin(), ztxt.end());
    EXPECT_EQ(drop_png_compressed_text(other), 0u);
    EXPECT_EQ(std::string(other.begin(), other.end()), ztxt);
}
