// Tier 1: ASTC normal maps through libastcenc (bumpkit/astc.hpp) and in KTX2
// (texture.hpp): the same blocks on 1 and 2 threads, decoded angular error,
// the rebuilt Z, the KTX2 VkFormat and data format descriptor, and corrupt
// data refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "bumpkit/astc.hpp"
#include "bumpkit/texture.hpp"
#include "maps.hpp"

using namespace bumpkit;

namespace {

// Stored X, Y of a smooth bumpy unit normal field ((n + 1) / 2).
Image normals(int w, int h) {
    Image im(w, h, 2);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double nx = 0.4 * std::sin(0.21 * x + 0.05 * y),
                         ny = 0.4 * std::cos(0.17 * y - 0.03 * x);
            im.at(x, y, 0) = static_cast<float>((nx + 1) / 2);
            im.at(x, y, 1) = static_cast<float>((ny + 1) / 2);
        }
    return im;
}

// Mean and max angle (degrees) between the rebuilt normals of two X, Y images.
std::pair<double, double> angles(const Image& a, const Image& b) {
    double sum = 0, max = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            double p[3], q[3];
            test::rebuilt_normal(a.at(x, y, 0), a.at(x, y, 1), p);
            test::rebuilt_normal(b.at(x, y, 0), b.at(x, y, 1), q);
            const double deg = test::angle_deg(p, q);
            sum += deg;
            max = std::max(max, deg);
        }
    return {sum / (static_cast<double>(a.width()) * a.height()), max};
}

std::uint32_t get32(const std::vector<std::uint8_t>& b, std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, b.data() + at, 4);
    return v;
}

}  // namespace

TEST(Astc, SameBlocksOnOneAndTwoThreads) {
    // 128x128: 484 to 1024 blocks, so 2 threads (one a 128 blocks) share them.
    const Image im = normals(128, 128);
    for (const AstcBlock b : {AstcBlock::b4x4, AstcBlock::b5x5, AstcBlock::b6x6})
        for (const BcQuality q : {BcQuality::fast, BcQuality::normal}) {
            AstcOptions o;
            o.block = b;
            o.quality = q;
            o.exec.threads = 1;
            std::vector<std::uint8_t> one, two;
            ASSERT_TRUE(astc_encode_normals(im.view(), o, one).ok());
            o.exec.threads = 2;
            ASSERT_TRUE(astc_encode_normals(im.view(), o, two).ok());
            EXPECT_EQ(one.size(), astc_encoded_size(b, 128, 128));
            EXPECT_TRUE(one == two) << to_string(b) << " " << to_string(q);
        }
}

TEST(Astc, DecodesCloseToTheInputAndRebuildsZ) {
    // 70x45: partial blocks on the right and bottom for every footprint.
    const Image im = normals(70, 45);
    double previous = 0;
    for (const AstcBlock b : {AstcBlock::b4x4, AstcBlock::b5x5, AstcBlock::b6x6}) {
        AstcOptions o;
        o.block = b;
        std::vector<std::uint8_t> blocks;
        ASSERT_TRUE(astc_encode_normals(im.view(), o, blocks).ok());
        const int d = astc_block_dim(b);
        EXPECT_EQ(blocks.size(),
                  static_cast<std::size_t>(16 * ((70 + d - 1) / d) * ((45 + d - 1) / d)));
        Image xy, xyz;
        ASSERT_TRUE(astc_decode_normals(b, blocks.data(), blocks.size(), 70, 45, xy).ok());
        ASSERT_TRUE(astc_decode_normals(b, blocks.data(), blocks.size(), 70, 45, xyz, true).ok());
        ASSERT_EQ(xy.channels(), 2);
        ASSERT_EQ(xyz.channels(), 3);
        const auto [mean, max] = angles(im, xy);
        // Under a degree on average (measured 0.23, 0.36, 0.54 for 4x4, 5x5,
        // 6x6), a few at most (0.9, 1.7, 3.5); larger blocks lose more.
        const double bound = 0.35 + 0.15 * (astc_block_dim(b) - 4);
        EXPECT_LT(mean, bound) << to_string(b);
        EXPECT_LT(max, 6 * bound) << to_string(b);
        EXPECT_GT(mean, previous * 0.99) << to_string(b);
        previous = mean;
        for (int y = 0; y < 45; ++y)
            for (int x = 0; x < 70; ++x) {
                EXPECT_EQ(xyz.at(x, y, 0), xy.at(x, y, 0));
                const double nx = 2.0 * double{xy.at(x, y, 0)} - 1,
                             ny = 2.0 * double{xy.at(x, y, 1)} - 1;
                const double nz = std::sqrt(std::max(0.0, 1 - nx * nx - ny * ny));
                EXPECT_NEAR(xyz.at(x, y, 2), (nz + 1) / 2, 1e-6);
            }
    }
}

TEST(Astc, BestIsNoWorseThanFast) {
    const Image im = normals(64, 64);
    double err[2];
    int i = 0;
    for (const BcQuality q : {BcQuality::fast, BcQuality::best}) {
        AstcOptions o;
        o.block = AstcBlock::b6x6;
        o.quality = q;
        std::vector<std::uint8_t> blocks;
        ASSERT_TRUE(astc_encode_normals(im.view(), o, blocks).ok());
        Image back;
        ASSERT_TRUE(astc_decode_normals(o.block, blocks.data(), blocks.size(), 64, 64, back).ok());
        err[i++] = angles(im, back).first;
    }
    EXPECT_LE(err[1], err[0]);
}

TEST(Astc, RefusesWrongSizesAndInvalidBlocks) {
    const Image im = normals(16, 16);
    std::vector<std::uint8_t> blocks;
    ASSERT_TRUE(astc_encode_normals(im.view(), {}, blocks).ok());
    Image out;
    Status s = astc_decode_normals(AstcBlock::b4x4, blocks.data(), blocks.size() - 1, 16, 16, out);
    EXPECT_EQ(s.code(), ErrorCode::input);
    // All ones: a reserved block mode, astcenc's error block.
    std::vector<std::uint8_t> bad = blocks;
    std::fill(bad.begin() + 16 * 5, bad.begin() + 16 * 6, std::uint8_t{0xff});
    s = astc_decode_normals(AstcBlock::b4x4, bad.data(), bad.size(), 16, 16, out);
    EXPECT_EQ(s.code(), ErrorCode::input);
    EXPECT_NE(s.cause().find("invalid ASTC block"), std::string::npos) << s.cause();
    // Encoder usage errors.
    const Image one(8, 8, 1);
    EXPECT_EQ(astc_encode_normals(one.view(), {}, blocks).code(), ErrorCode::usage);
    EXPECT_EQ(astc_encode_normals(ConstImageView{}, {}, blocks).code(), ErrorCode::usage);
}

TEST(Astc, Ktx2HoldsTheVkFormatAndAnAstcDescriptor) {
    const std::pair<TextureFormat, std::uint32_t> formats[] = {{TextureFormat::astc4x4, 157},
                                                               {TextureFormat::astc5x5, 161},
                                                               {TextureFormat::astc6x6, 165}};
    // A full chain of 40x24: 6 levels.
    std::vector<Image> levels;
    for (int w = 40, h = 24;; w = std::max(1, w / 2), h = std::max(1, h / 2)) {
        levels.push_back(normals(w, h));
        if (w == 1 && h == 1) break;
    }
    std::vector<ConstImageView> views;
    for (const Image& l : levels)
        views.push_back(l.view());
    for (const auto& [f, vk] : formats)
        for (const Supercompression sc : {Supercompression::none, Supercompression::zstd}) {
            TextureOptions o;
            o.format = f;
            o.supercompression = sc;
            Texture t;
            ASSERT_TRUE(make_texture(views, o, t).ok());
            ASSERT_EQ(t.levels.size(), levels.size());
            std::vector<std::uint8_t> bytes;
            ASSERT_TRUE(encode_texture(t, TextureContainer::ktx2, o, bytes).ok());
            EXPECT_EQ(get32(bytes, 12), vk);
            EXPECT_EQ(get32(bytes, 16), 1u);  // typeSize of block formats
            EXPECT_EQ(get32(bytes, 40), levels.size());
            // The DFD: total size, then the basic block's header.
            const std::size_t dfd = get32(bytes, 48);
            EXPECT_EQ(get32(bytes, dfd), 4u + 24u + 16u);
            const std::uint8_t* d = bytes.data() + dfd + 4;
            EXPECT_EQ(d[8], 162);  // KHR_DF_MODEL_ASTC
            EXPECT_EQ(d[10], 1);   // linear: UNORM data, no sRGB
            const int dim = astc_block_dim(astc_block(f));
            EXPECT_EQ(d[12], dim - 1);
            EXPECT_EQ(d[13], dim - 1);
            EXPECT_EQ(d[14], 0);
            EXPECT_EQ(d[16], sc == Supercompression::none ? 16 : 0);  // bytesPlane0
            EXPECT_EQ(d[24 + 2], 127);                                // 128-bit sample
            EXPECT_EQ(d[24 + 3], 0);                                  // ASTC data channel
            Texture back;
            ASSERT_TRUE(decode_ktx2(bytes.data(), bytes.size(), back).ok());
            EXPECT_EQ(back.format, f);
            ASSERT_EQ(back.levels.size(), t.levels.size());
            for (std::size_t k = 0; k < t.levels.size(); ++k)
                EXPECT_TRUE(back.levels[k].data == t.levels[k].data) << k;
            Image top;
            ASSERT_TRUE(texture_level_image(back, 0, top).ok());
            EXPECT_EQ(top.channels(), 2);
            EXPECT_LT(angles(levels[0], top).first, 0.35 + 0.15 * (dim - 4));
            // No ASTC in DDS.
            TextureOptions dds = o;
            dds.supercompression = Supercompression::none;
            EXPECT_EQ(encode_texture(t, TextureContainer::dds, dds, bytes).code(),
                      ErrorCode::usage);
        }
}
