// Tier 1: the OpenImageIO adapter: bit depth kept, alpha never
// (un)premultiplied, atomic writes, limits checked from the header.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "bumpkit/bumpkit.hpp"
#include "gradient.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using test::gradient;

namespace {

Status write(const std::string& path, const PixelBuffer& px, PixelType t) {
    WriteOptions o;
    o.type = t;
    return write_image(path, px, o);
}

std::vector<std::string> listing(const std::string& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir))
        names.push_back(e.path().filename().string());
    return names;
}

}  // namespace

TEST(Io, SixteenBitSurvivesPngAndTiff) {
    const std::string dir = test::temp_dir("io16");
    // Every 16-bit code step matters: values that 8 bits cannot hold.
    Image img(256, 4, 1);
    for (int x = 0; x < 256; ++x)
        for (int y = 0; y < 4; ++y)
            img.at(x, y, 0) = static_cast<float>(x * 251 + y) / 65535.0f;
    const PixelBuffer px = quantize(img.view(), PixelType::u16);
    for (const char* ext : {".png", ".tif"}) {
        const std::string path = dir + "/h16" + ext;
        ASSERT_TRUE(write(path, px, PixelType::u16).ok());
        auto back = read_image(path);
        ASSERT_TRUE(back.ok()) << back.status().message();
        EXPECT_EQ(back.value().info.type, PixelType::u16) << ext;
        for (int x = 0; x < 256; ++x)
            ASSERT_EQ(std::lround(back.value().pixels.at(x, 3, 0) * 65535.0f), x * 251 + 3) << ext;
    }
}

TEST(Io, FloatAndHalfExr) {
    const std::string dir = test::temp_dir("ioexr");
    Image img(8, 8, 3);
    for (int i = 0; i < 8 * 8 * 3; ++i)
        img.data()[i] = -1.0f + static_cast<float>(i) / 96.0f;  // signed
    const PixelBuffer px = quantize(img.view(), PixelType::f32);
    for (PixelType t : {PixelType::f32, PixelType::f16}) {
        const std::string path = dir + "/n_" + std::string(to_string(t)) + ".exr";
        ASSERT_TRUE(write(path, px, t).ok());
        auto back = read_image(path);
        ASSERT_TRUE(back.ok());
        EXPECT_EQ(back.value().info.type, t);
        for (int i = 0; i < 8 * 8 * 3; ++i)
            ASSERT_NEAR(back.value().pixels.data()[i], img.data()[i],
                        t == PixelType::f32 ? 0.0 : 1e-3);
    }
}

TEST(Io, AlphaIsDataOnReadAndWrite) {
    // Colour under alpha 0 and 0.5 must come back unchanged from PNG, TGA, TIFF.
    const std::string dir = test::temp_dir("ioalpha");
    Image img(4, 1, 4);
    const float alpha[4] = {0.0f, 128 / 255.0f, 1.0f, 1 / 255.0f};
    for (int x = 0; x < 4; ++x) {
        img.at(x, 0, 0) = 200 / 255.0f;
        img.at(x, 0, 1) = 100 / 255.0f;
        img.at(x, 0, 2) = 50 / 255.0f;
        img.at(x, 0, 3) = alpha[x];
    }
    const PixelBuffer px = quantize(img.view(), PixelType::u8);
    for (const char* ext : {".png", ".tga", ".tif"}) {
        const std::string path = dir + "/a" + ext;
        ASSERT_TRUE(write(path, px, PixelType::u8).ok()) << ext;
        auto back = read_image(path);
        ASSERT_TRUE(back.ok()) << back.status().message();
        ASSERT_EQ(back.value().info.channels, 4);
        for (int x = 0; x < 4; ++x) {
            EXPECT_EQ(std::lround(back.value().pixels.at(x, 0, 0) * 255), 200) << ext << " x=" << x;
            EXPECT_EQ(std::lround(back.value().pixels.at(x, 0, 1) * 255), 100) << ext << " x=" << x;
            EXPECT_EQ(std::lround(back.value().pixels.at(x, 0, 3) * 255),
                      std::lround(alpha[x] * 255));
        }
    }
}

TEST(Io, MetadataIsWrittenAndReadBack) {
    const std::string dir = test::temp_dir("iometa");
    WriteOptions o;
    o.type = PixelType::u8;
    o.metadata = {{"Software", "bumpkit test"},
                  {"ImageDescription", "bumpkit from-height x"},
                  {"bumpkit:parameters", "kernel=sobel"}};
    for (const char* ext : {".png", ".exr", ".tif"}) {
        const std::string path = dir + "/m" + ext;
        o.type = std::string(ext) == ".exr" ? PixelType::f16 : PixelType::u8;
        const PixelBuffer px =
            gradient(o.type == PixelType::f16 ? PixelType::f32 : PixelType::u8, 4, 4, 3);
        ASSERT_TRUE(write_image(path, px, o).ok()) << ext;
        auto info = read_image_info(path);
        ASSERT_TRUE(info.ok());
        EXPECT_EQ(info.value().attribute("Software"), "bumpkit test") << ext;
        EXPECT_EQ(info.value().attribute("ImageDescription"), "bumpkit from-height x") << ext;
        // TIFF keeps only its own tags; PNG and EXR keep any named string.
        if (std::string(ext) != ".tif") {
            EXPECT_EQ(info.value().attribute("bumpkit:parameters"), "kernel=sobel") << ext;
        }
    }
}

TEST(Io, RewritingGivesIdenticalBytes) {
    // No timestamps: the same pixels and metadata written a second later are
    // the same file, in every writable format.
    const std::string dir = test::temp_dir("iorepro");
    auto bytes = [](const std::string& path) {
        std::ifstream f(path, std::ios::binary);
        std::string data(fs::file_size(path), '\0');
        f.read(data.data(), static_cast<std::streamsize>(data.size()));
        return data;
    };
    const struct {
        const char* ext;
        PixelType type;
    } cases[] = {{".png", PixelType::u16}, {".tif", PixelType::f32}, {".exr", PixelType::f16},
                 {".tga", PixelType::u8},  {".jpg", PixelType::u8},  {".bmp", PixelType::u8}};
    std::vector<std::string> first;
    for (int round = 0; round < 2; ++round) {
        if (round == 1) std::this_thread::sleep_for(std::chrono::milliseconds(1100));
        for (std::size_t i = 0; i < std::size(cases); ++i) {
            const std::string path = dir + "/r" + std::to_string(round) + cases[i].ext;
            const PixelType buffer = is_float(cases[i].type) ? PixelType::f32 : cases[i].type;
            ASSERT_TRUE(write(path, gradient(buffer, 16, 16, 3), cases[i].type).ok())
                << cases[i].ext;
            if (round == 0)
                first.push_back(bytes(path));
            else
                EXPECT_EQ(bytes(path), first[i]) << cases[i].ext;
        }
    }
}

TEST(Io, WritesAreAtomic) {
    const std::string dir = test::temp_dir("ioatomic");
    const std::string target = dir + "/out.png";
    ASSERT_TRUE(write(target, gradient(PixelType::u8, 8, 8, 3), PixelType::u8).ok());
    const auto before = fs::file_size(target);
    // A write that fails (type the format cannot store) leaves it untouched.
    const Status s = write(target, gradient(PixelType::f32, 8, 8, 3), PixelType::f16);
    EXPECT_EQ(s.code(), ErrorCode::usage);
    EXPECT_EQ(fs::file_size(target), before);
    // No temporary files remain after success or failure.
    EXPECT_EQ(listing(dir), std::vector<std::string>{"out.png"});
    // A missing folder is an output error naming the file.
    const Status m =
        write(dir + "/no/such/dir/x.png", gradient(PixelType::u8, 2, 2, 3), PixelType::u8);
    EXPECT_EQ(m.code(), ErrorCode::output);
    EXPECT_NE(m.message().find("x.png"), std::string::npos);
}

TEST(Io, RefusesToOverwriteAProtectedPath) {
    const std::string dir = test::temp_dir("ioprotect");
    const std::string input = dir + "/in.png";
    ASSERT_TRUE(write(input, gradient(PixelType::u8, 8, 8, 3), PixelType::u8).ok());
    const auto before = fs::last_write_time(input);
    WriteOptions o;
    o.type = PixelType::u8;
    o.protected_paths = {input};
    // The same file under another spelling is still refused.
    const Status s = write_image(dir + "/./in.png", gradient(PixelType::u8, 8, 8, 3), o);
    EXPECT_EQ(s.code(), ErrorCode::output);
    EXPECT_EQ(fs::last_write_time(input), before);
    EXPECT_TRUE(same_file(input, dir + "/../" + fs::path(dir).filename().string() + "/in.png"));
    EXPECT_FALSE(same_file(input, dir + "/other.png"));
}

TEST(Io, MaxPixelsIsCheckedFromTheHeader) {
    const std::string dir = test::temp_dir("iomax");
    const std::string path = dir + "/big.png";
    ASSERT_TRUE(write(path, gradient(PixelType::u8, 100, 50, 1), PixelType::u8).ok());
    ReadOptions o;
    o.max_pixels = 4999;
    auto r = read_image(path, o);
    EXPECT_EQ(r.status().code(), ErrorCode::input);
    EXPECT_NE(r.status().message().find("ReadOptions::max_pixels"), std::string::npos);
    o.max_pixels = 5000;
    EXPECT_TRUE(read_image(path, o).ok());
}

TEST(Io, InputFileProblemsHavePreciseCauses) {
    const std::string dir = test::temp_dir("iobad");
    EXPECT_NE(read_image(dir + "/none.png").status().cause().find("no such file"),
              std::string::npos);
    EXPECT_NE(read_image(dir).status().cause().find("directory"), std::string::npos);
    std::ofstream(dir + "/empty.png").close();
    EXPECT_NE(read_image(dir + "/empty.png").status().cause().find("empty"), std::string::npos);
    std::ofstream(dir + "/text.png") << "this is not an image\n";
    EXPECT_EQ(read_image(dir + "/text.png").status().code(), ErrorCode::input);
}

TEST(Io, StorableAndDefaultTypes) {
    EXPECT_EQ(storable_types("a.png"), (std::vector<PixelType>{PixelType::u8, PixelType::u16}));
    EXPECT_EQ(storable_types("a.EXR"), (std::vector<PixelType>{PixelType::f16, PixelType::f32}));
    EXPECT_TRUE(storable_types("a.xyz").empty());
    EXPECT_EQ(default_output_type(PixelType::u16, "n.png"), PixelType::u16);  // 16 stays 16
    EXPECT_EQ(default_output_type(PixelType::u8, "n.png"), PixelType::u8);
    EXPECT_EQ(default_output_type(PixelType::f32, "n.png"), PixelType::u16);
    EXPECT_EQ(default_output_type(PixelType::f32, "n.exr"), PixelType::f16);
    EXPECT_EQ(default_output_type(PixelType::u16, "n.exr"), PixelType::f16);
    EXPECT_EQ(default_output_type(PixelType::f32, "n.tif"), PixelType::f16);
    EXPECT_EQ(default_output_type(PixelType::u16, "n.tga"), PixelType::u8);
    EXPECT_FALSE(default_output_type(PixelType::u8, "n.xyz").has_value());
}

TEST(Io, SeveralFilesAndSubimagesAllOrNone) {
    const std::string dir = test::temp_dir("io_write_images");
    auto file = [](const std::string& path, PixelType t, std::vector<PixelBuffer> images) {
        ImageFile f;
        f.path = path;
        f.subimages = std::move(images);
        f.options.type = t;
        return f;
    };
    // Two files, one with three subimages of different sizes, each read back exactly.
    std::vector<ImageFile> ok;
    ok.push_back(file(dir + "/m.tif", PixelType::u16,
                      {gradient(PixelType::u16, 8, 4, 3), gradient(PixelType::u16, 4, 2, 3),
                       gradient(PixelType::u16, 2, 1, 3)}));
    ok.push_back(file(dir + "/m.exr", PixelType::f32,
                      {gradient(PixelType::f32, 8, 4, 1), gradient(PixelType::f32, 4, 2, 1)}));
    ASSERT_TRUE(write_images(ok).ok());
    auto tif = read_image_subimages(dir + "/m.tif");
    auto exr = read_image_subimages(dir + "/m.exr");
    ASSERT_TRUE(tif.ok() && exr.ok());
    ASSERT_EQ(tif.value().size(), 3u);
    ASSERT_EQ(exr.value().size(), 2u);
    for (std::size_t k = 0; k < 3; ++k) {
        const Image expect = stored_samples(ok[0].subimages[k]);
        const LoadedImage& got = tif.value()[k];
        EXPECT_EQ(got.info.type, PixelType::u16);
        ASSERT_EQ(got.pixels.width(), expect.width());
        for (std::size_t i = 0; i < expect.sample_count(); ++i)
            ASSERT_EQ(std::lround(got.pixels.data()[i] * 65535.0f),
                      std::lround(expect.data()[i] * 65535.0f))
                << k << " " << i;
    }
    EXPECT_EQ(exr.value()[1].pixels.width(), 4);
    EXPECT_EQ(read_image(dir + "/m.tif").value().pixels.width(), 8);  // the first subimage
    // A failing file (missing folder; several images in a PNG) writes nothing at all.
    for (const std::string& bad : {dir + "/nofolder/x.tif", dir + "/x.png"}) {
        std::vector<ImageFile> files;
        files.push_back(
            file(dir + "/first.tif", PixelType::u8, {gradient(PixelType::u8, 4, 4, 3)}));
        files.push_back(file(bad, PixelType::u8,
                             {gradient(PixelType::u8, 4, 4, 3), gradient(PixelType::u8, 2, 2, 3)}));
        const Status s = write_images(files);
        EXPECT_FALSE(s.ok()) << bad;
        EXPECT_NE(s.message().find(bad.substr(dir.size() + 1)), std::string::npos) << s.message();
        EXPECT_FALSE(fs::exists(dir + "/first.tif")) << bad;
    }
    std::size_t entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir))
        ++entries;
    EXPECT_EQ(entries, 2u) << "m.tif and m.exr only, no temporaries";
}
