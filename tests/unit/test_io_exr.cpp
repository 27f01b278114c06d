// Tier 1, issue 14: bumpkit's own OpenEXR codec (src/io_exr.cpp) against
// OpenImageIO, which read and wrote EXR before: every EXR in testdata gives
// the same pixels, channels and string attributes, or is refused where OIIO
// refuses it; written EXRs read back through OIIO to the same values,
// channel names and attributes as the files OIIO itself writes from the
// same image and metadata.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"
#include "format_guard.hpp"
#include "gradient.hpp"
#include "run.hpp"
#include "scoped_env.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;

namespace {

using Attributes = std::vector<std::pair<std::string, std::string>>;

struct OiioImage {
    int width = 0, height = 0, channels = 0, alpha = -1;
    bool half = false;
    std::vector<std::string> names;
    Attributes attributes;
    std::vector<float> pixels;
};

Attributes sorted(Attributes a) {
    std::sort(a.begin(), a.end());
    return a;
}

// Every subimage as OIIO reads it (bumpkit's old path: unassociated alpha);
// "" or OIIO's error.
std::string oiio_read(const std::string& path, std::vector<OiioImage>& out) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) return "open: " + OIIO::geterror();
    for (int s = 0; s == 0 || in->seek_subimage(s, 0); ++s) {
        const OIIO::ImageSpec& spec = in->spec();
        OiioImage img;
        img.width = spec.width;
        img.height = spec.height;
        img.channels = spec.nchannels;
        img.alpha = spec.alpha_channel;
        img.half = spec.format == OIIO::TypeDesc::HALF;
        img.names = spec.channelnames;
        for (const auto& p : spec.extra_attribs)
            if (p.type() == OIIO::TypeDesc::STRING)
                img.attributes.emplace_back(p.name().string(), p.get_string());
        img.pixels.resize(static_cast<std::size_t>(spec.width) *
                          static_cast<std::size_t>(spec.height) *
                          static_cast<std::size_t>(std::max(spec.nchannels, 0)));
        if (spec.nchannels <= kMaxChannels &&
            (!in->read_image(s, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()) ||
             in->has_error()))
            return "read: " + in->geterror();
        out.push_back(std::move(img));
    }
    return {};
}

// Bitwise equal samples (NaN payloads included); the first difference.
std::string compare_pixels(const float* a, const float* b, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
        if (std::memcmp(a + i, b + i, sizeof(float)) != 0)
            return "sample " + std::to_string(i) + ": " + std::to_string(a[i]) + " vs " +
                   std::to_string(b[i]);
    return {};
}

void expect_same(const std::vector<LoadedImage>& got, const std::vector<OiioImage>& want) {
    ASSERT_EQ(got.size(), want.size()) << "subimages";
    for (std::size_t s = 0; s < got.size(); ++s) {
        SCOPED_TRACE("subimage " + std::to_string(s));
        const ImageInfo& i = got[s].info;
        const OiioImage& o = want[s];
        EXPECT_EQ(i.width, o.width);
        EXPECT_EQ(i.height, o.height);
        ASSERT_EQ(i.channels, o.channels);
        EXPECT_EQ(i.alpha_channel, o.alpha);
        EXPECT_EQ(i.type, o.half ? PixelType::f16 : PixelType::f32);
        EXPECT_EQ(i.channel_names, o.names);
        EXPECT_EQ(sorted(i.attributes), sorted(o.attributes));
        ASSERT_EQ(got[s].pixels.sample_count(), o.pixels.size());
        EXPECT_EQ(compare_pixels(got[s].pixels.data(), o.pixels.data(), o.pixels.size()), "");
    }
}

std::vector<std::string> testdata_exrs() {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(test::testdata("")))
        if (e.is_regular_file() && e.path().extension() == ".exr") out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

TEST(IoExr, EveryTestdataExrReadsAsThroughOpenImageIO) {
    const auto files = testdata_exrs();
    ASSERT_GE(files.size(), 10u);
    int compared = 0, refused = 0;
    for (const std::string& path : files) {
        SCOPED_TRACE(path);
        auto got = read_image_subimages(path);
        const std::string bytes = test::read_bytes(path);
        const detail::ReadAt read = [&](std::uint64_t off, unsigned char* dst,
                                        std::size_t n) -> std::size_t {
            if (off >= bytes.size()) return 0;
            n = std::min<std::size_t>(n, bytes.size() - static_cast<std::size_t>(off));
            std::memcpy(dst, bytes.data() + off, n);
            return n;
        };
        if (const std::string problem = detail::exr_header_problem(read, bytes.size());
            !problem.empty()) {
            // Refused before any decoder sees it, as before.
            ASSERT_FALSE(got.ok());
            EXPECT_TRUE(test::contains(got.status().message(), problem));
            ++refused;
            continue;
        }
        std::vector<OiioImage> want;
        const std::string oiio_error = oiio_read(path, want);
        if (!got.ok()) {
            EXPECT_EQ(got.status().code(), ErrorCode::input);
            // Refused by bumpkit's limits on a header OIIO reads the same.
            const bool over_limit =
                oiio_error.empty() && !want.empty() && want[0].channels > kMaxChannels;
            EXPECT_TRUE(!oiio_error.empty() || over_limit)
                << "OIIO reads it, bumpkit refuses: " << got.status().message();
            ++refused;
            continue;
        }
        ASSERT_EQ(oiio_error, "") << "bumpkit reads what OIIO refuses";
        expect_same(got.value(), want);
        ++compared;
    }
    EXPECT_GE(compared, 3);
    EXPECT_GE(refused, 5);
}

// Channel layouts bumpkit writes (polar maps, LUTs, R..A and beyond), in
// half and float, through bumpkit and through OIIO as the old code wrote
// them: OIIO reads both back the same.
TEST(IoExr, WrittenExrMatchesWhatOpenImageIOWrote) {
    const std::string dir = test::temp_dir("io_exr_write");
    const test::ScopedEnv epoch("SOURCE_DATE_EPOCH", "1000");
    struct Case {
        int channels;
        std::vector<std::string> names;
    };
    const Case cases[] = {{1, {}},
                          {2, {}},
                          {3, {}},
                          {4, {}},
                          {5, {}},
                          {2, {"latitude", "longitude"}},
                          {2, {"cos", "sin"}},
                          {3, {"X", "Y", "Z"}}};
    const Attributes metadata = {{"Software", "bumpkit test"},
                                 {"ImageDescription", "a description"},
                                 {"bumpkit:empty", ""},
                                 {"bumpkit:polar:version", "1"},
                                 {"oiio:ColorSpace", "sRGB"}};
    int n = 0;
    for (const Case& c : cases)
        for (PixelType t : {PixelType::f16, PixelType::f32}) {
            const std::string stem = dir + "/" + std::to_string(n++);
            SCOPED_TRACE(stem + " channels " + std::to_string(c.channels));
            PixelBuffer px = test::gradient(t, 13, 7, c.channels);
            px.row<float>(1)[0] = -3.25f;  // negative and out of range
            px.row<float>(2)[1 % c.channels] = 70000.0f;
            WriteOptions w;
            w.type = t;
            w.channel_names = c.names;
            w.metadata = metadata;
            ASSERT_TRUE(write_image(stem + "_bumpkit.exr", px, w).ok());

            // What the OIIO adapter wrote before (its make_spec).
            OIIO::ImageSpec spec(
                px.width(), px.height(), px.channels(),
                t == PixelType::f16 ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
            if (!c.names.empty()) spec.channelnames = c.names;
            spec.alpha_channel = px.channels() == 4 ? 3 : (px.channels() == 2 ? 1 : -1);
            spec.attribute("oiio:UnassociatedAlpha", 1);
            spec.attribute("DateTime", "1970:01:01 00:16:40");
            for (const auto& [k, v] : metadata)
                spec.attribute(k, v);
            auto out = OIIO::ImageOutput::create(stem + "_oiio.exr");
            ASSERT_TRUE(out && out->open(stem + "_oiio.exr", spec));
            ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.bytes()));
            ASSERT_TRUE(out->close());
            out.reset();

            std::vector<OiioImage> ours, theirs;
            ASSERT_EQ(oiio_read(stem + "_bumpkit.exr", ours), "");
            ASSERT_EQ(oiio_read(stem + "_oiio.exr", theirs), "");
            ASSERT_EQ(ours.size(), 1u);
            ASSERT_EQ(theirs.size(), 1u);
            EXPECT_EQ(ours[0].names, theirs[0].names);
            EXPECT_EQ(ours[0].alpha, theirs[0].alpha);
            EXPECT_EQ(ours[0].half, theirs[0].half);
            EXPECT_EQ(sorted(ours[0].attributes), sorted(theirs[0].attributes));
            EXPECT_EQ(compare_pixels(ours[0].pixels.data(), theirs[0].pixels.data(),
                                     theirs[0].pixels.size()),
                      "");
            // And the stored samples are what stored_samples() promises.
            const Image stored = stored_samples(px);
            ASSERT_EQ(stored.sample_count(), ours[0].pixels.size());
            // (OIIO orders channels its way; bumpkit reads them back the same.)
            auto back = read_image(stem + "_bumpkit.exr");
            ASSERT_TRUE(back.ok()) << back.status().message();
            EXPECT_EQ(back.value().info.channel_names, ours[0].names);
            EXPECT_EQ(sorted(back.value().info.attributes), sorted(ours[0].attributes));
            EXPECT_EQ(compare_pixels(back.value().pixels.data(), ours[0].pixels.data(),
                                     ours[0].pixels.size()),
                      "");
            if (c.names.empty() || c.names[0] != "X") {
                EXPECT_EQ(compare_pixels(back.value().pixels.data(), stored.data(),
                                         stored.sample_count()),
                          "");
            }
        }
}

// MIP levels: one part each, named level0, level1, ..., sharing level 0's
// display window, encoded in memory (no scratch folder beside the target).
TEST(IoExr, MipLevelsAreOnePartEachAsOpenImageIOWroteThem) {
    const std::string dir = test::temp_dir("io_exr_parts");
    std::vector<ImageFile> files(1);
    files[0].path = dir + "/m.exr";
    files[0].options.type = PixelType::f16;
    files[0].options.metadata = {{"Software", "bumpkit test"}};
    for (int s = 16; s >= 1; s /= 2)
        files[0].subimages.push_back(test::gradient(PixelType::f32, s, s, 3));
    ASSERT_TRUE(write_images(files).ok());
    std::vector<OiioImage> theirs;
    ASSERT_EQ(oiio_read(files[0].path, theirs), "");
    auto ours = read_image_subimages(files[0].path);
    ASSERT_TRUE(ours.ok()) << ours.status().message();
    expect_same(ours.value(), theirs);
    ASSERT_EQ(theirs.size(), 5u);
    for (std::size_t s = 0; s < theirs.size(); ++s) {
        EXPECT_EQ(theirs[s].width, 16 >> s);
        const auto name =
            std::find_if(theirs[s].attributes.begin(), theirs[s].attributes.end(),
                         [](const auto& kv) { return kv.first == "oiio:subimagename"; });
        ASSERT_NE(name, theirs[s].attributes.end());
        EXPECT_EQ(name->second, "level" + std::to_string(s));
    }
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(dir))
        left.push_back(e.path().filename().string());
    EXPECT_EQ(left, std::vector<std::string>{"m.exr"});
}

// MIP-mapped outputs (WriteOptions::mip_levels): a tiled OpenEXR with
// MIPMAP_LEVELS and TIFF pages marked as a texture, which OpenImageIO reads
// as the MIP levels of one image, with bumpkit's values; bumpkit reads them
// back level by level. An OpenEXR MIP file must hold the full chain.
TEST(ExrCodec, MipMappedFilesHoldEveryLevelForOpenImageIO) {
    const std::string dir = test::temp_dir("exr_mipmap");
    std::vector<Image> images;
    for (int k = 0; k < 7; ++k) {  // 64x32 .. 1x1
        const int w = std::max(1, 64 >> k), h = std::max(1, 32 >> k);
        Image im(w, h, 3);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 3; ++c)
                    im.at(x, y, c) =
                        static_cast<float>((x * 7 + y * 3 + c * 11 + k * 5) % 64) / 63.0F;
        images.push_back(std::move(im));
    }
    std::vector<PixelBuffer> levels;
    for (const char* ext : {".exr", ".tif"}) {
        const PixelType type = std::string(ext) == ".exr" ? PixelType::f32 : PixelType::u16;
        levels.clear();
        for (const Image& im : images)
            levels.push_back(quantize(im.view(), type));
        ImageFile f;
        f.path = dir + "/m" + ext;
        f.subimages = levels;
        f.options.type = type;
        f.options.mip_levels = true;
        ASSERT_TRUE(write_images({f}).ok()) << ext;
        auto in = OIIO::ImageInput::open(f.path);
        ASSERT_TRUE(in) << OIIO::geterror();
        EXPECT_FALSE(in->seek_subimage(1, 0)) << ext << ": one image, not subimages";
        for (int k = 0; k < 7; ++k) {
            ASSERT_TRUE(in->seek_subimage(0, k)) << ext << " level " << k;
            const OIIO::ImageSpec spec = in->spec();
            EXPECT_EQ(spec.width, levels[static_cast<std::size_t>(k)].width()) << ext << k;
            EXPECT_EQ(spec.height, levels[static_cast<std::size_t>(k)].height()) << ext << k;
            std::vector<float> px(static_cast<std::size_t>(spec.width * spec.height * 3));
            ASSERT_TRUE(in->read_image(0, k, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
            const Image want = stored_samples(levels[static_cast<std::size_t>(k)]);
            float worst = 0;
            for (int y = 0; y < spec.height; ++y)
                for (int x = 0; x < spec.width; ++x)
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(
                            worst,
                            std::abs(px[static_cast<std::size_t>((y * spec.width + x) * 3 + c)] -
                                     want.at(x, y, c)));
            EXPECT_LE(worst, 1e-6F) << ext << " level " << k;
        }
        EXPECT_FALSE(in->seek_subimage(0, 7)) << ext;
        auto info = read_image_info(f.path);
        ASSERT_TRUE(info.ok());
        EXPECT_EQ(info.value().mip_levels, 7) << ext;
        auto ours = read_image_subimages(f.path);
        ASSERT_TRUE(ours.ok()) << ours.status().message();
        ASSERT_EQ(ours.value().size(), 7u) << ext;
        for (std::size_t k = 0; k < 7; ++k) {
            EXPECT_EQ(ours.value()[k].info.width, levels[k].width()) << ext << k;
            EXPECT_EQ(ours.value()[k].pixels.at(0, 0, 1), stored_samples(levels[k]).at(0, 0, 1))
                << ext << k;
        }
    }
    // Three levels of a 64x32 image are not an OpenEXR MIP file; TIFF takes them.
    ImageFile partial;
    partial.path = dir + "/p.exr";
    partial.subimages.clear();
    for (int k = 0; k < 3; ++k)
        partial.subimages.push_back(
            quantize(images[static_cast<std::size_t>(k)].view(), PixelType::f32));
    partial.options.type = PixelType::f16;
    partial.options.mip_levels = true;
    const Status s = write_images({partial});
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("full chain"), std::string::npos) << s.message();
    EXPECT_FALSE(fs::exists(partial.path));
    partial.path = dir + "/p.tif";
    partial.subimages.assign(levels.begin(), levels.begin() + 3);  // the TIFF's u16 levels
    partial.options.type = PixelType::u16;
    ASSERT_TRUE(write_images({partial}).ok());
    auto info = read_image_info(partial.path);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info.value().mip_levels, 3);
}
