// Tier 1: DDS and KTX2 texture files (bumpkit/texture.hpp): OpenImageIO's
// DDS reader against bumpkit's BCn decoders, KTX2 round trips (none and
// zstd), the io.cpp codec rows (write_images of MIP levels, read back),
// and corrupt KTX2 files refused.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "bumpkit/bumpkit.hpp"
#include "run.hpp"

using namespace bumpkit;

namespace {

// A smooth 3-channel test pattern in [0, 1].
Image pattern(int w, int h, double phase = 0) {
    Image im(w, h, 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c)
                im.at(x, y, c) = static_cast<float>(
                    0.5 + 0.45 * std::sin(0.11 * x * (c + 1) + 0.07 * y + phase));
    return im;
}

// A full chain of patterns (sizes floor-halved to 1x1).
std::vector<Image> chain(int w, int h) {
    std::vector<Image> out;
    for (int k = 0;; ++k) {
        out.push_back(pattern(w, h, k));
        if (w == 1 && h == 1) break;
        w = std::max(1, w / 2);
        h = std::max(1, h / 2);
    }
    return out;
}

std::vector<ConstImageView> views(const std::vector<Image>& images) {
    std::vector<ConstImageView> v;
    for (const Image& im : images)
        v.push_back(im.view());
    return v;
}

void write_bytes(const std::string& path, const std::vector<std::uint8_t>& b) {
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace

TEST(Texture, OpenImageIOReadsOurDdsAsOurDecoderDecodesIt) {
    const std::string dir = test::temp_dir("texture_dds");
    const std::vector<Image> levels = chain(64, 32);
    for (const TextureFormat f :
         {TextureFormat::bc1, TextureFormat::bc3n, TextureFormat::bc4, TextureFormat::bc5})
        for (const bool legacy : {false, true}) {
            TextureOptions o;
            o.format = f;
            o.legacy_dds = legacy;
            Texture t;
            ASSERT_TRUE(make_texture(views(levels), o, t).ok());
            ASSERT_EQ(t.levels.size(), 7u);
            std::vector<std::uint8_t> bytes;
            ASSERT_TRUE(encode_texture(t, TextureContainer::dds, o, bytes).ok());
            const std::string path =
                dir + "/" + std::string(to_string(f)) + (legacy ? "_legacy" : "") + ".dds";
            write_bytes(path, bytes);
            if (!legacy) {
                // OIIO 2.4 reads no DX10 header: check it, and that the same
                // levels follow it as the legacy file OIIO reads below.
                ASSERT_GT(bytes.size(), 148u);
                const std::uint32_t dxgi = bytes[128] | (bytes[129] << 8);
                const std::uint32_t expect = f == TextureFormat::bc1    ? 71
                                             : f == TextureFormat::bc3n ? 77
                                             : f == TextureFormat::bc4  ? 80
                                                                        : 83;
                EXPECT_EQ(dxgi, expect);
                EXPECT_EQ(std::memcmp(bytes.data() + 84, "DX10", 4), 0);
                std::vector<std::uint8_t> legacy_bytes;
                TextureOptions lo = o;
                lo.legacy_dds = true;
                ASSERT_TRUE(encode_texture(t, TextureContainer::dds, lo, legacy_bytes).ok());
                EXPECT_TRUE(std::equal(bytes.begin() + 148, bytes.end(), legacy_bytes.begin() + 128,
                                       legacy_bytes.end()));
                continue;
            }
            auto in = OIIO::ImageInput::open(path);
            ASSERT_TRUE(in) << OIIO::geterror() << " " << path;
            for (int level = 0; level < 3; ++level) {
                ASSERT_TRUE(in->seek_subimage(0, level)) << level;
                const OIIO::ImageSpec& spec = in->spec();
                ASSERT_EQ(spec.width, t.levels[static_cast<std::size_t>(level)].width);
                ASSERT_EQ(spec.height, t.levels[static_cast<std::size_t>(level)].height);
                std::vector<std::uint8_t> oiio(
                    static_cast<std::size_t>(spec.width * spec.height * spec.nchannels));
                ASSERT_TRUE(in->read_image(0, level, 0, spec.nchannels, OIIO::TypeDesc::UINT8,
                                           oiio.data()));
                std::vector<std::uint8_t> ours;
                const TextureLevel& l = t.levels[static_cast<std::size_t>(level)];
                ASSERT_TRUE(
                    bc_decode(bc_format(f), l.data.data(), l.data.size(), l.width, l.height, ours)
                        .ok());
                // Where OIIO puts each of our channels: bc3n X is alpha, Y green.
                const int n = bc_channels(bc_format(f));
                std::vector<int> where = {0, 1, 2};
                if (f == TextureFormat::bc3n) where = {3, 1};
                int mismatches = 0;
                for (int i = 0; i < spec.width * spec.height; ++i)
                    for (int c = 0; c < n; ++c) {
                        ASSERT_LT(where[static_cast<std::size_t>(c)], spec.nchannels);
                        const int a = oiio[static_cast<std::size_t>(
                            i * spec.nchannels + where[static_cast<std::size_t>(c)])];
                        const int b = ours[static_cast<std::size_t>(i * n + c)];
                        if (a != b && ++mismatches < 4)
                            ADD_FAILURE() << path << " level " << level << " texel " << i
                                          << " channel " << c << ": OIIO " << a << ", ours " << b;
                    }
                EXPECT_EQ(mismatches, 0) << path;
            }
        }
}

TEST(Texture, Ktx2RoundTripsEveryFormatWithAndWithoutZstd) {
    const std::vector<Image> levels = chain(37, 20);
    for (const auto& [f, name] : EnumNames<TextureFormat>::table)
        for (const Supercompression sc : {Supercompression::none, Supercompression::zstd}) {
            TextureOptions o;
            o.format = f;
            o.supercompression = sc;
            Texture t;
            ASSERT_TRUE(make_texture(views(levels), o, t).ok()) << name;
            t.metadata = {{"bumpkit:hash", "0123456789abcdef"}, {"Software", "test"}};
            std::vector<std::uint8_t> bytes;
            ASSERT_TRUE(encode_texture(t, TextureContainer::ktx2, o, bytes).ok());
            Texture back;
            const Status s = decode_ktx2(bytes.data(), bytes.size(), back);
            ASSERT_TRUE(s.ok()) << name << ": " << s.message();
            EXPECT_EQ(back.format, f);
            ASSERT_EQ(back.levels.size(), t.levels.size());
            for (std::size_t k = 0; k < t.levels.size(); ++k)
                EXPECT_EQ(back.levels[k].data, t.levels[k].data) << name << " level " << k;
            bool hash = false, writer = false;
            for (const auto& [key, value] : back.metadata) {
                hash |= key == "bumpkit:hash" && value == "0123456789abcdef";
                writer |= key == "KTXwriter" && value.rfind("bumpkit ", 0) == 0;
            }
            EXPECT_TRUE(hash && writer) << name;
            // Uncompressed levels decode to the input within quantization.
            Image im;
            ASSERT_TRUE(texture_level_image(back, 0, im).ok());
            const double tol = is_block_compressed(f)        ? 0.12
                               : f == TextureFormat::rgba16f ? 1e-3
                                                             : 0.5 / 255 + 1e-6;
            for (int y = 0; y < im.height(); ++y)
                for (int x = 0; x < im.width(); ++x)
                    for (int c = 0; c < std::min(3, im.channels()); ++c)
                        ASSERT_NEAR(im.at(x, y, c), levels[0].at(x, y, c), tol)
                            << name << " " << x << "," << y << "," << c;
        }
}

TEST(Texture, WriteImagesStoresMipLevelsReadBackAsSubimages) {
    const std::string dir = test::temp_dir("texture_io");
    std::vector<PixelBuffer> buffers;
    for (const Image& im : chain(16, 16))
        buffers.push_back(quantize(im.view(), PixelType::u8));
    for (const std::string ext : {".ktx2", ".dds"}) {
        ImageFile file;
        file.path = dir + "/n" + ext;
        file.subimages = buffers;
        file.options.texture_format_set = true;
        file.options.texture.format = TextureFormat::bc5;
        file.options.metadata = {{"bumpkit:hash", "fedcba9876543210"}};
        ASSERT_TRUE(write_images({file}).ok()) << ext;
        auto info = read_image_info(file.path);
        ASSERT_TRUE(info.ok()) << info.status().message();
        EXPECT_EQ(info.value().width, 16);
        EXPECT_EQ(info.value().attribute("bumpkit:hash"), "fedcba9876543210") << ext;
        EXPECT_EQ(info.value().mip_levels, 5) << ext;  // 16x16 .. 1x1, both readers
        auto levels = read_image_subimages(file.path);
        ASSERT_TRUE(levels.ok()) << ext;
        EXPECT_EQ(levels.value().size(), 5u) << ext;
        if (ext == ".ktx2") {
            EXPECT_EQ(info.value().channels, 2);
            auto all = read_image_subimages(file.path);
            ASSERT_TRUE(all.ok());
            EXPECT_EQ(all.value().size(), 5u);
            EXPECT_EQ(all.value().back().pixels.width(), 1);
        }
    }
    // Without a format the buffer's own: 3-channel 8-bit gives rgba8.
    ASSERT_TRUE(write_image(dir + "/plain.ktx2", buffers[0], {}).ok());
    auto plain = read_image(dir + "/plain.ktx2");
    ASSERT_TRUE(plain.ok());
    EXPECT_EQ(plain.value().pixels.channels(), 4);
    EXPECT_EQ(plain.value().info.attribute("bumpkit:texture_format"), "rgba8");
}

TEST(Texture, CorruptKtx2FilesAreRefused) {
    TextureOptions o;
    o.format = TextureFormat::bc5;
    o.supercompression = Supercompression::zstd;
    Texture t;
    const std::vector<Image> levels = chain(8, 8);
    ASSERT_TRUE(make_texture(views(levels), o, t).ok());
    std::vector<std::uint8_t> good;
    ASSERT_TRUE(encode_texture(t, TextureContainer::ktx2, o, good).ok());
    Texture back;
    ASSERT_TRUE(decode_ktx2(good.data(), good.size(), back).ok());
    auto refused = [&](std::vector<std::uint8_t> b, const char* what) {
        const Status s = decode_ktx2(b.data(), b.size(), back);
        EXPECT_EQ(s.code(), ErrorCode::input) << what;
    };
    refused(std::vector<std::uint8_t>(good.begin(), good.begin() + 40), "truncated header");
    refused(std::vector<std::uint8_t>(good.begin(), good.end() - 3), "truncated level");
    auto vk = good;
    vk[12] = 200;  // an unknown VkFormat
    refused(vk, "vkformat");
    auto offset = good;
    offset[80 + 7] = 0x7f;  // level 0 offset far outside
    refused(offset, "offset");
    auto zdata = good;
    zdata.back() ^= 0xff;  // the smallest level's zstd frame is last... corrupt level 0's end
    const Status s = decode_ktx2(zdata.data(), zdata.size(), back);
    EXPECT_FALSE(s.ok());
    auto levels_count = good;
    levels_count[40] = 9;  // 9 levels for 8x8 (4 at most)
    refused(levels_count, "levels");
    // DDS: zstd and a legacy header for rg8 are usage errors.
    std::vector<std::uint8_t> out;
    EXPECT_EQ(encode_texture(t, TextureContainer::dds, o, out).code(), ErrorCode::usage);
    TextureOptions legacy;
    legacy.format = TextureFormat::rg8;
    legacy.legacy_dds = true;
    Texture rg;
    ASSERT_TRUE(make_texture(views(levels), legacy, rg).ok());
    EXPECT_EQ(encode_texture(rg, TextureContainer::dds, legacy, out).code(), ErrorCode::usage);
    // A level chain with a wrong size.
    std::vector<ConstImageView> wrong = views(levels);
    wrong[1] = levels[2].view();
    EXPECT_EQ(make_texture(wrong, o, back).code(), ErrorCode::usage);
}
