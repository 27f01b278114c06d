// Tier 3: bumpkit from-height end to end on good inputs: formats, depths,
// provenance, determinism across thread counts, options that change output.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using bumpkit::test::run_bumpkit;

namespace {

std::string bytes_of(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::string data(fs::file_size(path), '\0');
    f.read(data.data(), static_cast<std::streamsize>(data.size()));
    return data;
}

LoadedImage load(const std::string& path) {
    auto img = read_image(path);
    EXPECT_TRUE(img.ok()) << img.status().message();
    return img.ok() ? std::move(img).value() : LoadedImage{};
}

// A synthetic height map written by bumpkit synth.
std::string synth_file(const std::string& dir, const std::string& name, const std::string& depth,
                       const std::string& pattern = "noise", int size = 64) {
    const std::string path = dir + "/" + name;
    const auto r = run_bumpkit({"synth", "--pattern", pattern, "--size", std::to_string(size),
                                "--depth", depth, "-q", "-o", path});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return path;
}

// An uncompressed 32-bit BGRA DDS file (OIIO reads DDS, cannot write it).
void write_dds(const std::string& path, int w, int h, const std::vector<std::uint8_t>& grey) {
    std::vector<std::uint32_t> header(32, 0);
    header[0] = 124;                       // dwSize
    header[1] = 0x1 | 0x2 | 0x4 | 0x1000;  // caps, height, width, pixelformat
    header[2] = static_cast<std::uint32_t>(h);
    header[3] = static_cast<std::uint32_t>(w);
    header[18] = 32;          // ddspf.dwSize
    header[19] = 0x40 | 0x1;  // DDPF_RGB | DDPF_ALPHAPIXELS
    header[21] = 32;          // RGB bit count
    header[22] = 0x00ff0000;
    header[23] = 0x0000ff00;
    header[24] = 0x000000ff;
    header[25] = 0xff000000;
    header[26] = 0x1000;  // DDSCAPS_TEXTURE
    std::ofstream f(path, std::ios::binary);
    f.write("DDS ", 4);
    f.write(reinterpret_cast<const char*>(header.data()), 124);
    for (std::uint8_t v : grey) {
        const std::uint8_t px[4] = {v, v, v, 255};
        f.write(reinterpret_cast<const char*>(px), 4);
    }
}

}  // namespace

TEST(CliFromHeight, WritesNormalMapAndReportsWhere) {
    const std::string dir = test::temp_dir("cli_basic");
    const std::string out = dir + "/n.png";
    const auto r = run_bumpkit({"from-height", test::testdata("wooden_planks_hm.png"), "-o", out});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(out), std::string::npos) << r.out;
    EXPECT_TRUE(r.err.empty()) << r.err;
    const LoadedImage img = load(out);
    EXPECT_EQ(img.info.channels, 3);
    EXPECT_EQ(img.info.type, PixelType::u8);
    EXPECT_EQ(img.info.width, 600);
}

TEST(CliFromHeight, DepthFollowsTheInputUnlessAsked) {
    const std::string dir = test::temp_dir("cli_depth");
    const std::string h16 = synth_file(dir, "h16.png", "16"), h8 = synth_file(dir, "h8.png", "8");
    struct Case {
        std::string in, out;
        std::vector<std::string> extra;
        PixelType expect;
    };
    const std::vector<Case> cases{
        {h16, "a.png", {}, PixelType::u16},  // 16-bit stays 16-bit
        {h8, "b.png", {}, PixelType::u8},
        {h8, "c.png", {"--depth", "16"}, PixelType::u16},
        {h16, "d.exr", {}, PixelType::f16},  // EXR: half by default
        {h16, "e.exr", {"--depth", "float"}, PixelType::f32},
        {h16, "f.tif", {"--depth", "float"}, PixelType::f32},
        {h16, "g.tga", {}, PixelType::u8},  // TGA stores 8 bits only
    };
    for (const Case& c : cases) {
        std::vector<std::string> args{"from-height", c.in, "-o", dir + "/" + c.out, "-q"};
        args.insert(args.end(), c.extra.begin(), c.extra.end());
        const auto r = run_bumpkit(args);
        ASSERT_EQ(r.exit_code, 0) << c.out << ": " << r.err;
        EXPECT_EQ(load(dir + "/" + c.out).info.type, c.expect) << c.out;
    }
    // Float outputs hold signed components: some are negative.
    const LoadedImage exr = load(dir + "/d.exr");
    float lowest = 1.0f;
    for (std::size_t i = 0; i < exr.pixels.sample_count(); ++i)
        lowest = std::min(lowest, exr.pixels.data()[i]);
    EXPECT_LT(lowest, -0.01f);
}

TEST(CliFromHeight, SixteenBitInputIsNotSqueezedThroughEightBits) {
    // A ramp rising by one 16-bit code per texel: invisible in 8 bits.
    const std::string dir = test::temp_dir("cli_16bit");
    Image ramp(256, 4, 1);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 256; ++x)
            ramp.at(x, y, 0) = static_cast<float>(30000 + x) / 65535.0f;
    WriteOptions w;
    w.type = PixelType::u16;
    ASSERT_TRUE(write_image(dir + "/ramp.png", quantize(ramp.view(), PixelType::u16), w).ok());
    const auto r = run_bumpkit({"from-height", dir + "/ramp.png", "-o", dir + "/n.png",
                                "--texel-strength", "655.35", "--edge", "clamp", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    // Slope 0.01 per texel -> n = normalize(-0.01, 0, 1), within a 16-bit code.
    const LoadedImage n = load(dir + "/n.png");
    const double nx = static_cast<double>(n.pixels.at(128, 2, 0)) * 2.0 - 1.0;
    EXPECT_NEAR(nx, -0.01 / std::sqrt(1.0001), 2e-5);
}

TEST(CliFromHeight, ReadsTgaTiffJpegExrAndDds) {
    const std::string dir = test::temp_dir("cli_formats");
    const std::string src = synth_file(dir, "h.png", "8", "bumps");
    for (const char* ext : {".tga", ".tif", ".jpg", ".exr"}) {
        const std::string conv = dir + "/h" + ext;
        std::vector<std::string> args{"synth", "--pattern", "bumps", "--size",
                                      "64",    "-q",        "-o",    conv};
        if (std::string(ext) == ".exr")
            args.insert(args.end(), {"--depth", "half"});
        else
            args.insert(args.end(), {"--depth", "8"});
        ASSERT_EQ(run_bumpkit(args).exit_code, 0) << ext;
        const auto r = run_bumpkit({"from-height", conv, "-o", dir + "/n" + ext + ".png", "-q"});
        EXPECT_EQ(r.exit_code, 0) << ext << ": " << r.err;
    }
    std::vector<std::uint8_t> grey(16 * 8);
    for (std::size_t i = 0; i < grey.size(); ++i)
        grey[i] = static_cast<std::uint8_t>(i * 2);
    write_dds(dir + "/h.dds", 16, 8, grey);
    const auto r = run_bumpkit({"from-height", dir + "/h.dds", "-o", dir + "/dds.png", "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(load(dir + "/dds.png").info.width, 16);
}

// Issue 17, item 11: WebP and JPEG 2000 (OpenImageIO reads both) pass the
// signature guard; TGA on standard input is known by its header. The lossy
// WebP and the JPEG 2000 decode to within a few codes of the PNG they came
// from, so their normals are compared loosely.
TEST(CliFromHeight, ReadsWebPJpeg2000AndTgaOnStandardInput) {
    const std::string dir = test::temp_dir("cli_formats_more");
    ASSERT_EQ(run_bumpkit({"synth", "--pattern", "bumps", "--size", "64", "--depth", "8", "-o",
                           dir + "/h.png", "-q"})
                  .exit_code,
              0);
    ASSERT_EQ(run_bumpkit({"from-height", dir + "/h.png", "-o", dir + "/png.png", "-q"}).exit_code,
              0);
    for (const char* f : {"formats/bumps64.webp", "formats/bumps64.jp2"}) {
        const std::string out = dir + "/" + std::filesystem::path(f).stem().string() +
                                std::filesystem::path(f).extension().string().substr(1) + ".png";
        const auto r = run_bumpkit({"from-height", test::testdata(f), "-o", out, "-q"});
        ASSERT_EQ(r.exit_code, 0) << f << ": " << r.err;
        const auto c = run_bumpkit({"compare", dir + "/png.png", out, "--tolerance", "20"});
        EXPECT_EQ(c.exit_code, 0) << f << ": " << c.out << c.err;
    }
    ASSERT_EQ(run_bumpkit({"convert", dir + "/png.png", "-o", dir + "/n.tga", "-q"}).exit_code, 0);
    const auto piped = run_bumpkit({"validate", "-"}, test::read_bytes(dir + "/n.tga"));
    EXPECT_EQ(piped.exit_code, 0) << piped.err;
    EXPECT_NE(piped.out.find("unit-normals"), std::string::npos) << piped.out;
    const auto zeros = run_bumpkit({"validate", "-"}, std::string(4096, '\0'));
    EXPECT_EQ(zeros.exit_code, 3);
    EXPECT_NE(zeros.err.find("WebP, JPEG 2000 or TGA"), std::string::npos) << zeros.err;
}

TEST(CliFromHeight, OutputCarriesProvenance) {
    const std::string dir = test::temp_dir("cli_provenance");
    const auto r = run_bumpkit({"from-height", test::testdata("rock_formation_hm.png"), "-o",
                                dir + "/n.png", "--kernel", "scharr", "--strength", "0.03", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto info = read_image_info(dir + "/n.png");
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info.value().attribute("Software"), std::string("bumpkit ") + BUMPKIT_VERSION_STRING);
    EXPECT_EQ(info.value().attribute("bumpkit:command"), "from-height");
    // The options as given (the key's source), and the resolved settings.
    EXPECT_EQ(info.value().attribute("bumpkit:parameters"), "--kernel scharr --strength 0.03");
    const std::string settings = info.value().attribute("bumpkit:settings");
    EXPECT_NE(settings.find("kernel=scharr"), std::string::npos) << settings;
    EXPECT_NE(settings.find("strength=0.03"), std::string::npos) << settings;
}

TEST(CliFromHeight, ByteIdenticalForEveryThreadCountAndSimdSetting) {
    const std::string dir = test::temp_dir("cli_threads");
    const std::string h = synth_file(dir, "h.png", "16", "noise", 300);
    std::string first;
    for (const char* threads : {"1", "2", "8"})
        for (const char* simd : {"auto", "off"}) {
            const std::string out = dir + "/n_" + threads + simd + ".png";
            const auto r = run_bumpkit(
                {"from-height", h, "-o", out, "--threads", threads, "--simd", simd, "-q"});
            ASSERT_EQ(r.exit_code, 0) << r.err;
            if (first.empty()) first = bytes_of(out);
            EXPECT_EQ(bytes_of(out), first) << threads << " " << simd;
        }
}

TEST(CliFromHeight, YDownFlipsGreenAndKeepAlphaCopiesAlpha) {
    const std::string dir = test::temp_dir("cli_y");
    const std::string in = test::testdata("wooden_planks_hm.png");  // RGBA, alpha 255
    ASSERT_EQ(run_bumpkit({"from-height", in, "-o", dir + "/up.png", "-q"}).exit_code, 0);
    ASSERT_EQ(run_bumpkit(
                  {"from-height", in, "-o", dir + "/down.png", "--y", "down", "--keep-alpha", "-q"})
                  .exit_code,
              0);
    const LoadedImage up = load(dir + "/up.png"), down = load(dir + "/down.png");
    ASSERT_EQ(down.info.channels, 4);
    int flipped = 0;
    for (int y = 0; y < 600; y += 7)
        for (int x = 0; x < 600; x += 7) {
            EXPECT_EQ(down.pixels.at(x, y, 0), up.pixels.at(x, y, 0));
            // 8-bit codes: g_down = 255 - g_up or 256 - g_up (rounding of the mirror).
            const long gu = std::lround(up.pixels.at(x, y, 1) * 255),
                       gd = std::lround(down.pixels.at(x, y, 1) * 255);
            EXPECT_LE(std::abs(gu + gd - 256), 1) << x << "," << y;
            flipped += gu != gd;
            EXPECT_EQ(down.pixels.at(x, y, 3), 1.0f);
        }
    EXPECT_GT(flipped, 100);
}

TEST(CliFromHeight, CompressionChangesSizeNotPixels) {
    const std::string dir = test::temp_dir("cli_compression");
    const std::string in = test::testdata("rock_formation_hm.png");
    ASSERT_EQ(run_bumpkit({"from-height", in, "-o", dir + "/c0.png", "--compression", "0", "-q"})
                  .exit_code,
              0);
    ASSERT_EQ(run_bumpkit({"from-height", in, "-o", dir + "/c9.png", "--compression", "9", "-q"})
                  .exit_code,
              0);
    // Level 0 stores the 256x256 RGB8 rows uncompressed; level 9 compresses.
    EXPECT_GE(fs::file_size(dir + "/c0.png"), 256u * 256u * 3u);
    EXPECT_LT(fs::file_size(dir + "/c9.png"), fs::file_size(dir + "/c0.png") * 3 / 4);
    const LoadedImage a = load(dir + "/c0.png"), b = load(dir + "/c9.png");
    ASSERT_EQ(a.pixels.sample_count(), b.pixels.sample_count());
    EXPECT_EQ(
        std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.sample_count() * sizeof(float)), 0);
}

TEST(CliFromHeight, ReplacesAnExistingOutputAndQuietPrintsNothing) {
    const std::string dir = test::temp_dir("cli_replace");
    const std::string out = dir + "/n.png";
    std::ofstream(out) << "old contents";
    const auto r =
        run_bumpkit({"from-height", test::testdata("rock_formation_hm.png"), "-o", out, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(r.out.empty() && r.err.empty());
    EXPECT_EQ(load(out).info.width, 256);
    int entries = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir))
        ++entries;
    EXPECT_EQ(entries, 1);  // no temporary file left behind
}

TEST(CliFromHeight, HelpAndVersion) {
    const auto v = run_bumpkit({"--version"});
    EXPECT_EQ(v.exit_code, 0);
    EXPECT_NE(v.out.find(BUMPKIT_VERSION_STRING), std::string::npos);
    const auto h = run_bumpkit({"from-height", "--help"});
    EXPECT_EQ(h.exit_code, 0);
    // Help text takes its choices and defaults from the enum tables.
    EXPECT_NE(h.out.find(enum_choices<GradientKernel>()), std::string::npos) << h.out;
    EXPECT_NE(h.out.find("default sobel"), std::string::npos);
    EXPECT_NE(h.out.find("default wrap"), std::string::npos);
}

// --stream (issue 14): the streamed path (rows through decode, kernel and
// encode) writes the bytes of the whole-image path, key and provenance
// included. Where this build has no streaming PNG codec, --stream on says
// so (exit 2) and the comparison is skipped; auto and off read whole.
TEST(CliFromHeight, StreamedAndWholeImageOutputsAreTheSameBytes) {
    const std::string dir = test::temp_dir("cli_stream");
    const std::string h16 = synth_file(dir, "h16.png", "16", "noise", 160);
    const std::string h8 = synth_file(dir, "h8.png", "8", "bumps", 97);
    const std::vector<std::vector<std::string>> cases{
        {h16, "--edge", "wrap", "--kernel", "multiscale"},
        {h16, "--edge", "mirror", "--depth", "8", "--invert"},
        {h8, "--edge", "clamp", "--y", "down", "--kernel", "sobel5"},
        {h16, "--edge", "wrap,clamp", "--kernel", "multiscale"},  // per axis (issue 17, item 10)
    };
    // (--stream off is in CliBuildSteps.OutputNeutralOptionsLeaveTheBytesAlone.)
    const std::vector<std::string> modes{"", "auto", "on"};
    std::vector<test::Args> runs;
    for (std::size_t c = 0; c < cases.size(); ++c)
        for (const std::string& mode : modes) {
            test::Args a{"from-height"};
            a.insert(a.end(), cases[c].begin(), cases[c].end());
            a.insert(a.end(), {"-q", "-o", dir + "/" + std::to_string(c) + mode + ".png"});
            if (!mode.empty()) a.insert(a.end(), {"--stream", mode});
            runs.push_back(a);
        }
    const auto r = test::run_all(runs);
    for (std::size_t c = 0; c < cases.size(); ++c) {
        const std::string plain = dir + "/" + std::to_string(c) + ".png";
        for (std::size_t m = 0; m < modes.size(); ++m) {
            const test::RunResult& run = r[c * modes.size() + m];
            const std::string out = dir + "/" + std::to_string(c) + modes[m] + ".png";
            if (modes[m] == "on" && run.exit_code == 2 &&
                run.err.find("no streaming PNG decoder") != std::string::npos) {
                EXPECT_FALSE(fs::exists(out));  // a build without the codec
                continue;
            }
            ASSERT_EQ(run.exit_code, 0) << run.err;
            EXPECT_TRUE(bytes_of(out) == bytes_of(plain))
                << modes[m] << " " << c << ": not the bytes of the whole-image run";
        }
    }
}

TEST(CliFromHeight, StreamOnRefusesWhatCannotStream) {
    const std::string dir = test::temp_dir("cli_stream_refused");
    const std::string h = synth_file(dir, "h.png", "16", "noise", 32);
    ASSERT_EQ(
        run_bumpkit({"from-height", h, "--stream", "off", "-q", "-o", dir + "/x.exr"}).exit_code,
        0);
    fs::remove(dir + "/x.exr");
    const std::vector<std::vector<std::string>> refused{
        {"from-height", h, "--stream", "on", "-o", dir + "/n.exr"},  // not a PNG output
        {"from-height", h, "--stream", "on", "-o", "-"},             // standard output
        {"from-height", h, "--stream", "on", "then", "shade", "-o", dir + "/s.png"},  // a chain
    };
    std::vector<test::Args> runs(refused.begin(), refused.end());
    runs.push_back({"from-height", h, "--stream", "on", "-o", dir + "/n.png"});
    runs.push_back({"from-height", h, "--stream", "sometimes", "-o", dir + "/m.png"});
    const auto r = test::run_all(runs);
    for (std::size_t i = 0; i < refused.size(); ++i)
        test::expect_clean_failure(r[i], {{2}, {"--stream on", "h.png"}, {"only stage", "PNG"}});
    if (r[3].exit_code != 0)  // a build without the streaming codec
        test::expect_clean_failure(r[3],
                                   {{2}, {"--stream on", "h.png"}, {"no streaming PNG decoder"}});
    EXPECT_EQ(r[4].exit_code, 2);
    EXPECT_FALSE(fs::exists(dir + "/m.png"));
    EXPECT_FALSE(fs::exists(dir + "/n.exr"));
    EXPECT_FALSE(fs::exists(dir + "/s.png"));
}

// A corrupt IDAT late in the file: the streamed path fails mid-stream (rows
// before it were already encoded into the temporary file), exit 3 naming the
// input, and leaves nothing behind, as the whole-image path does.
TEST(CliFromHeight, StreamedInputCorruptMidwayLeavesNoOutput) {
    const std::string dir = test::temp_dir("cli_stream_corrupt");
    const std::string h = synth_file(dir, "h.png", "16", "noise", 200);
    std::string bytes = test::read_bytes(h);
    const auto idat = bytes.rfind("IDAT");
    ASSERT_NE(idat, std::string::npos);
    const auto length = (static_cast<unsigned char>(bytes[idat - 4]) << 24) |
                        (static_cast<unsigned char>(bytes[idat - 3]) << 16) |
                        (static_cast<unsigned char>(bytes[idat - 2]) << 8) |
                        static_cast<unsigned char>(bytes[idat - 1]);
    bytes[idat + 4 + static_cast<std::size_t>(length) / 2] ^= '\xff';
    const std::string bad = dir + "/bad.png";
    test::write_bytes(bad, bytes);
    fs::remove(h);
    const auto r = test::run_all({{"from-height", bad, "--stream", "on", "-o", dir + "/on.png"},
                                  {"from-height", bad, "--stream", "off", "-o", dir + "/off.png"}});
    if (r[0].exit_code == 2)  // a build without the streaming codec
        test::expect_clean_failure(r[0], {{2}, {"bad.png"}, {"no streaming PNG decoder"}});
    else
        test::expect_clean_failure(r[0], {{3}, {"bad.png"}, {}});
    test::expect_clean_failure(r[1], {{3}, {"bad.png"}, {}});
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

// Issue 17, item 10: --edge X,Y in from-height, to-height and mip (a
// latitude-longitude map: wrap across, clamp at the poles). The settings
// name it; a bad half is a usage error naming the value.
TEST(CliFromHeight, PerAxisEdgesInFromHeightToHeightAndMip) {
    const std::string dir = test::temp_dir("cli_edges");
    const std::string h = synth_file(dir, "h.png", "16", "noise", 48);
    std::vector<test::Args> runs{
        {"from-height", h, "--edge", "wrap,clamp", "-q", "-o", dir + "/n.png"},
        {"from-height", h, "--edge", "wrap", "-q", "-o", dir + "/n_wrap.png"},
        {"from-height", h, "--edge", "clamp", "-q", "-o", dir + "/n_clamp.png"}};
    for (const auto& r : test::run_all(runs))
        ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto n = load(dir + "/n.png"), w = load(dir + "/n_wrap.png"),
               c = load(dir + "/n_clamp.png");
    // Row 20 is inside vertically (wrap's), column 20 horizontally (clamp's);
    // row 0 and column 0 are neither.
    for (int x = 0; x < 48; ++x)
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(n.pixels.at(x, 20, k), w.pixels.at(x, 20, k));
            EXPECT_EQ(n.pixels.at(20, x, k), c.pixels.at(20, x, k));
        }
    int row0 = 0, col0 = 0;
    for (int x = 0; x < 48; ++x)
        for (int k = 0; k < 3; ++k) {
            row0 += n.pixels.at(x, 0, k) != w.pixels.at(x, 0, k);
            col0 += n.pixels.at(0, x, k) != c.pixels.at(0, x, k);
        }
    EXPECT_GT(row0, 0) << "the top row is clamped, not wrapped";
    EXPECT_GT(col0, 0) << "the left column wraps, not clamped";
    std::vector<test::Args> later{
        {"to-height", dir + "/n.png", "--edge", "wrap,clamp", "-o", dir + "/h2.png"},
        {"mip", dir + "/n.png", "--edge", "wrap,clamp", "--filter", "kaiser", "--levels", "2", "-q",
         "-o", dir + "/m.png"}};
    const auto r = test::run_all(later);
    ASSERT_EQ(r[0].exit_code, 0) << r[0].err;
    EXPECT_NE(r[0].out.find("fft-x-dct-y"), std::string::npos) << r[0].out;
    ASSERT_EQ(r[1].exit_code, 0) << r[1].err;
    for (const std::string& f : {dir + "/n.png", dir + "/h2.png"}) {
        auto info = read_image_info(f);
        ASSERT_TRUE(info.ok());
        EXPECT_NE(info.value().attribute("bumpkit:settings").find("edge=wrap,clamp"),
                  std::string::npos)
            << f << ": " << info.value().attribute("bumpkit:settings");
    }
    for (const char* sub : {"from-height", "to-height", "mip"}) {
        const std::string out = dir + "/bad_" + sub + ".png";
        const auto bad =
            run_bumpkit({sub, dir + (std::string(sub) == "from-height" ? "/h.png" : "/n.png"),
                         "--edge", "wrap,bogus", "-o", out});
        test::expect_clean_failure(bad, {{2}, {"wrap,bogus"}, {}});
        EXPECT_FALSE(fs::exists(out));
    }
}
