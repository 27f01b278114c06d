// Tier 1: reliability of the OpenImageIO adapter (issue 12): scratch files
// outside the system temp folder, every sample type decoded as OIIO's own
// whole-image read decodes it, one open per input with its content hash,
// multi-file writes that roll back, FIFO outputs refused, stale temporaries.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/inotify.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "atomic_file.hpp"
#include "bumpkit/bumpkit.hpp"
#include "bumpkit/content_hash.hpp"
#include "contract.hpp"
#include "gradient.hpp"
#include "run.hpp"
#include "scoped_env.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using test::gradient;

namespace {

using test::read_bytes;
using test::write_bytes;

std::vector<std::string> listing(const std::string& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir))
        names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

// An 8-bit gradient image file.
Status write_u8(const std::string& path, int w, int h, int c) {
    WriteOptions o;
    o.type = PixelType::u8;
    return write_image(path, gradient(PixelType::u8, w, h, c), o);
}

ImageFile image_file(const std::string& path, PixelType t, std::vector<PixelBuffer> images) {
    ImageFile f;
    f.path = path;
    f.subimages = std::move(images);
    f.options.type = t;
    return f;
}

// The pid of a process that has exited and been reaped (spawned, not
// forked: see tests/support/run.cpp on forking threaded processes).
pid_t dead_pid() {
    pid_t child = 0;
    char arg0[] = "true";
    char* argv[] = {arg0, nullptr};
    if (::posix_spawn(&child, "/bin/true", nullptr, nullptr, argv, environ) != 0) return 0;
    int status = 0;
    ::waitpid(child, &status, 0);
    return child;
}

}  // namespace

// Item 1: the old scratch file was /tmp/bumpkit-encode-<pid>-<n>.exr, opened
// through whatever link a local user had put there: the victim was
// overwritten. Now nothing is created in $TMPDIR at all.
TEST(IoScratch, MultiSubimageWritesNeverTouchTheTempFolder) {
    const std::string dir = test::temp_dir("io_scratch");
    const std::string tmp = dir + "/tmp", out = dir + "/out", other = dir + "/other";
    fs::create_directories(tmp);
    fs::create_directories(out);
    fs::create_directories(other);
    write_bytes(other + "/victim.txt", "victim");
    // Links at every name the old code could pick in this process, to the
    // victim (.exr) and into a folder that does not exist (.tif: nothing
    // can be created through them, like a full or unwritable $TMPDIR).
    const std::string pid = std::to_string(::getpid());
    for (int n = 0; n < 256; ++n) {
        const std::string stem = tmp + "/bumpkit-encode-" + pid + "-" + std::to_string(n);
        fs::create_symlink(other + "/victim.txt", stem + ".exr");
        fs::create_symlink(other + "/missing/x.tif", stem + ".tif");
    }
    const test::ScopedEnv env("TMPDIR", tmp);
    std::vector<ImageFile> files;
    files.push_back(
        image_file(out + "/m.exr", PixelType::f16,
                   {gradient(PixelType::f16, 8, 8, 3), gradient(PixelType::f16, 4, 4, 3)}));
    files.push_back(
        image_file(out + "/m.tif", PixelType::u16,
                   {gradient(PixelType::u16, 8, 8, 3), gradient(PixelType::u16, 4, 4, 3)}));
    const Status s = write_images(files);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(read_bytes(other + "/victim.txt"), "victim");
    EXPECT_EQ(listing(other), std::vector<std::string>{"victim.txt"});
    EXPECT_EQ(listing(tmp).size(), 512u);
    // No scratch folder left beside the outputs.
    EXPECT_EQ(listing(out), (std::vector<std::string>{"m.exr", "m.tif"}));
    for (const char* name : {"/m.exr", "/m.tif"}) {
        auto levels = read_image_subimages(out + name);
        ASSERT_TRUE(levels.ok()) << levels.status().message();
        ASSERT_EQ(levels.value().size(), 2u);
        EXPECT_EQ(levels.value()[1].pixels.width(), 4);
    }
}

// Item 1: a signal during a multi-subimage write removes the scratch file
// and its private folder (files first, then folders).
TEST(IoScratch, PendingScratchFoldersAreRemovedOnSignals) {
    const std::string dir = test::temp_dir("io_scratch_signal");
    const std::string folder = dir + "/.bumpkit-scratch-test";
    fs::create_directories(folder);
    write_bytes(folder + "/scratch.exr", "partial");
    const detail::PendingFile pending_folder(folder);
    const detail::PendingFile pending_file(folder + "/scratch.exr");
    remove_pending_temp_files();
    EXPECT_FALSE(fs::exists(folder + "/scratch.exr"));
    EXPECT_FALSE(fs::exists(folder));
}

// Item 2: every sample type of every format bumpkit reads decodes to what
// OIIO's own whole-image read of the file gives (64-bit float TIFFs read as
// zeros through the scanline path). Files are written by OIIO in each type;
// where a format cannot store a type, OIIO's writer converts, and the test
// compares with what OIIO reads back. Tiled TIFFs were refused outright
// ("Can not read scanlines from a tiled image"); tiled 64-bit ones OIIO 2.4
// cannot read, and they are refused with a cause. (DDS: OIIO 2.4 has no DDS
// writer.)
TEST(IoDecode, EverySampleTypeDecodesAsOiioReadImage) {
    const std::string dir = test::temp_dir("io_decode_types");
    struct Format {
        const char* ext;
        int channels;
        bool tiled;
    };
    const Format formats[] = {{"tif", 3, false}, {"tif", 2, true},  {"exr", 3, false},
                              {"exr", 1, true},  {"png", 3, false}, {"png", 2, false},
                              {"ppm", 3, false}, {"pgm", 1, false}, {"bmp", 3, false},
                              {"tga", 4, false}, {"jpg", 3, false}, {"hdr", 3, false}};
    const OIIO::TypeDesc types[] = {
        OIIO::TypeDesc::INT8,   OIIO::TypeDesc::UINT8, OIIO::TypeDesc::INT16,
        OIIO::TypeDesc::UINT16, OIIO::TypeDesc::INT32, OIIO::TypeDesc::UINT32,
        OIIO::TypeDesc::HALF,   OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::DOUBLE};
    const int w = 24, h = 20;
    int checked = 0;
    for (const Format& f : formats) {
        for (const OIIO::TypeDesc& t : types) {
            const std::string path = dir + "/" + std::string(t.c_str()) +
                                     (f.tiled ? "_tiled" : "") + std::to_string(f.channels) + "." +
                                     f.ext;
            SCOPED_TRACE(path);
            OIIO::ImageSpec spec(w, h, f.channels, t);
            if (f.tiled) spec.tile_width = spec.tile_height = 16;
            // Negative, fractional and out-of-range values, so conversions show.
            std::vector<float> src(static_cast<std::size_t>(w * h * f.channels));
            for (std::size_t i = 0; i < src.size(); ++i)
                src[i] = static_cast<float>(static_cast<int>(i * 37 % 301) - 100) / 97.0f;
            auto out = OIIO::ImageOutput::create(path);
            ASSERT_TRUE(out);
            ASSERT_TRUE(out->open(path, spec)) << out->geterror();
            ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, src.data())) << out->geterror();
            ASSERT_TRUE(out->close());
            out.reset();

            // bumpkit's convention: alpha is data, never premultiplied on read.
            OIIO::ImageSpec config;
            config.attribute("oiio:UnassociatedAlpha", 1);
            auto in = OIIO::ImageInput::open(path, &config);
            ASSERT_TRUE(in) << OIIO::geterror();
            const OIIO::ImageSpec& stored = in->spec();
            std::vector<float> expect(
                static_cast<std::size_t>(stored.width * stored.height * stored.nchannels));
            ASSERT_TRUE(
                in->read_image(0, 0, 0, stored.nchannels, OIIO::TypeDesc::FLOAT, expect.data()));
            const std::string stored_type = stored.format.c_str();
            in.reset();

            auto got = read_image(path);
            if (f.tiled && std::string(f.ext) == "tif" && t == OIIO::TypeDesc::DOUBLE) {
                // OIIO 2.4 reads these wrong (its own read_image differs
                // between a file and the same bytes in memory): refused.
                EXPECT_EQ(got.status().code(), ErrorCode::input);
                EXPECT_NE(got.status().message().find("64-bit float samples is not supported"),
                          std::string::npos)
                    << got.status().message();
                ++checked;
                continue;
            }
            ASSERT_TRUE(got.ok()) << got.status().message();
            ASSERT_EQ(got.value().pixels.sample_count(), expect.size());
            std::size_t differ = 0, first = 0;
            for (std::size_t i = 0; i < expect.size(); ++i)
                if (std::memcmp(&expect[i], got.value().pixels.data() + i, sizeof(float)) != 0 &&
                    differ++ == 0)
                    first = i;
            EXPECT_EQ(differ, 0u) << "stored as " << stored_type << "; first at sample " << first
                                  << ": " << got.value().pixels.data()[first] << " instead of "
                                  << expect[first];
            ++checked;
        }
    }
    EXPECT_EQ(checked, 12 * 9);
}

// Item 8: the structural check and the decoder read the same bytes, from
// one open of the file (three opens before: sniff, check, OIIO), and the
// content hash is of exactly those bytes.
TEST(IoInput, OneOpenPerReadAndTheContentHashOfItsBytes) {
    const std::string dir = test::temp_dir("io_one_open");
    const std::string png = dir + "/n.png", tif = dir + "/m.tif";
    ASSERT_TRUE(write_u8(png, 16, 16, 3).ok());
    ASSERT_TRUE(write_images({image_file(tif, PixelType::u16,
                                         {gradient(PixelType::u16, 8, 8, 3),
                                          gradient(PixelType::u16, 4, 4, 3)})})
                    .ok());
    const int fd = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    ASSERT_GE(fd, 0);
    auto opens = [&](const std::string& path, auto&& read) {
        const int wd = ::inotify_add_watch(fd, path.c_str(), IN_OPEN);
        EXPECT_GE(wd, 0);
        read();
        int count = 0;
        alignas(inotify_event) char buf[4096];
        for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;)
            for (ssize_t at = 0; at < n;) {
                const auto* e = reinterpret_cast<const inotify_event*>(buf + at);
                count += (e->mask & IN_OPEN) != 0;
                at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
            }
        ::inotify_rm_watch(fd, wd);
        return count;
    };
    const std::string png_bytes = read_bytes(png), tif_bytes = read_bytes(tif);
    const std::uint64_t png_hash = content_hash(png_bytes.data(), png_bytes.size());
    const std::uint64_t tif_hash = content_hash(tif_bytes.data(), tif_bytes.size());
    EXPECT_EQ(opens(png,
                    [&] {
                        auto img = read_image(png);
                        ASSERT_TRUE(img.ok()) << img.status().message();
                        EXPECT_EQ(img.value().info.content_hash, png_hash);
                    }),
              1);
    EXPECT_EQ(opens(tif,
                    [&] {
                        auto levels = read_image_subimages(tif);
                        ASSERT_TRUE(levels.ok()) << levels.status().message();
                        ASSERT_EQ(levels.value().size(), 2u);
                        for (const LoadedImage& l : levels.value())
                            EXPECT_EQ(l.info.content_hash, tif_hash);
                    }),
              1);
    EXPECT_EQ(opens(png,
                    [&] {
                        auto info = read_image_info(png);
                        ASSERT_TRUE(info.ok());
                        EXPECT_EQ(info.value().content_hash, 0u);
                    }),
              1);
    ::close(fd);
    EXPECT_NE(png_hash, tif_hash);
}

// Item 7: standard input is read up to --max-memory and refused past it
// (it was read whole without a limit).
TEST(IoInput, StandardInputIsBoundedByMaxMemory) {
    const std::string dir = test::temp_dir("io_stdin_bound");
    // A PNG signature, then zeros up to one byte more than 1 MiB: the whole
    // input is consumed before the refusal, so the pipe never breaks.
    std::string input((std::size_t{1} << 20) + 1, '\0');
    input.replace(0, 8, "\x89PNG\r\n\x1a\n");
    const test::RunResult r =
        test::run_bumpkit({"from-height", "-", "-o", dir + "/o.png", "--max-memory", "1"}, input);
    test::expect_clean_failure(r, {{3}, {"standard input is larger than --max-memory 1 MiB"}, {}});
    EXPECT_TRUE(listing(dir).empty());
}

// Item 3: a failed rename in a multi-file write puts the old set back byte
// for byte, and removes the files that did not exist before.
TEST(IoWrite, FailedMultiFileWriteRestoresTheOldSet) {
    const std::string dir = test::temp_dir("io_rollback");
    for (int k = 0; k < 3; ++k)
        write_bytes(dir + "/m_mip" + std::to_string(k) + ".png", "old level " + std::to_string(k));
    fs::create_directories(dir + "/m_mip4.png/inside");  // the rename over it fails
    const std::string fresh(50, 'n');
    std::vector<detail::FileBytes> set;
    for (int k = 0; k < 5; ++k)
        set.push_back({dir + "/m_mip" + std::to_string(k) + ".png",
                       reinterpret_cast<const unsigned char*>(fresh.data()), fresh.size()});
    const Status s = detail::write_files_atomically(set);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.code(), ErrorCode::output);
    EXPECT_NE(s.message().find("m_mip4.png"), std::string::npos) << s.message();
    for (int k = 0; k < 3; ++k)
        EXPECT_EQ(read_bytes(dir + "/m_mip" + std::to_string(k) + ".png"),
                  "old level " + std::to_string(k));
    EXPECT_FALSE(fs::exists(dir + "/m_mip3.png"));  // did not exist before
    EXPECT_TRUE(fs::is_directory(dir + "/m_mip4.png/inside"));
    EXPECT_EQ(listing(dir),
              (std::vector<std::string>{"m_mip0.png", "m_mip1.png", "m_mip2.png", "m_mip4.png"}));
    // And a set that succeeds replaces the old files and leaves no backups.
    fs::remove_all(dir + "/m_mip4.png");
    ASSERT_TRUE(detail::write_files_atomically(set).ok());
    for (int k = 0; k < 5; ++k)
        EXPECT_EQ(read_bytes(dir + "/m_mip" + std::to_string(k) + ".png"), fresh);
    EXPECT_EQ(listing(dir).size(), 5u);
}

// Item 3: a signal during the renames of a multi-file write
// (remove_pending_temp_files from the CLI's handler) puts the old files back
// too: a replaced target gets its old bytes, one not yet replaced keeps them,
// and no kept copy is left behind.
TEST(IoWrite, SignalDuringMultiFileWriteRestoresTheOldFiles) {
    const std::string dir = test::temp_dir("io_rollback_signal");
    const std::string a = dir + "/a.png", b = dir + "/b.png";
    write_bytes(a, "old a");
    write_bytes(b, "old b");
    const std::string kept_a = dir + "/.a.png.bumpkit-tmp-1-0",
                      kept_b = dir + "/.b.png.bumpkit-tmp-1-1";
    ASSERT_EQ(::link(a.c_str(), kept_a.c_str()), 0);
    ASSERT_EQ(::link(b.c_str(), kept_b.c_str()), 0);
    write_bytes(dir + "/new", "new a");
    fs::rename(dir + "/new", a);  // a replaced, b not yet
    const detail::PendingRestore restore_a(kept_a, a), restore_b(kept_b, b);
    ASSERT_TRUE(restore_a.registered() && restore_b.registered());
    remove_pending_temp_files();
    EXPECT_EQ(read_bytes(a), "old a");
    EXPECT_EQ(read_bytes(b), "old b");
    EXPECT_EQ(listing(dir), (std::vector<std::string>{"a.png", "b.png"}));
}

// Item 11: renaming over a FIFO would replace it with a regular file.
TEST(IoWrite, FifoOutputIsRefused) {
    const std::string dir = test::temp_dir("io_fifo_out");
    const std::string fifo = dir + "/o.png";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const Status s = write_u8(fifo, 4, 4, 3);
    EXPECT_EQ(s.code(), ErrorCode::output);
    EXPECT_NE(s.message().find("is a FIFO/device, not a regular file"), std::string::npos)
        << s.message();
    const Status t = write_file(fifo, "text");
    EXPECT_EQ(t.code(), ErrorCode::output);
    struct stat st {};
    ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    EXPECT_EQ(listing(dir), std::vector<std::string>{"o.png"});
    // The CLI: exit 4, one line naming the file.
    const std::string in = dir + "/h.png";
    ASSERT_TRUE(write_u8(in, 8, 8, 1).ok());
    const test::RunResult r = test::run_bumpkit({"from-height", in, "-o", fifo});
    test::expect_clean_failure(r, {{4}, {"o.png", "is a FIFO/device, not a regular file"}, {}});
}

// Item 11: stale temporaries of dead processes, and nothing else.
TEST(IoWrite, RemoveStaleTempFilesRemovesOnlyDeadProcessesTemporaries) {
    const std::string dir = test::temp_dir("io_stale");
    const pid_t dead_child = dead_pid();
    ASSERT_GT(dead_child, 0);
    const std::string dead = std::to_string(dead_child);
    const std::string self = std::to_string(::getpid());
    const std::vector<std::string> stale = {".n.png.bumpkit-tmp-" + dead + "-0",
                                            ".m.bumpkit-tmp-1.png.bumpkit-tmp-" + dead + "-12"};
    const std::vector<std::string> kept = {
        ".n.png.bumpkit-tmp-" + self + "-0",   // this process: alive
        ".n.png.bumpkit-tmp-1-0",              // init: alive
        "n.png.bumpkit-tmp-" + dead + "-0",    // not hidden
        ".bumpkit-tmp-" + dead + "-0",         // no name
        ".n.png.bumpkit-tmp-" + dead + "-0x",  // trailing junk
        ".n.png.bumpkit-tmp-" + dead + "-",    // no counter
        ".n.png.bumpkit-tmp-" + dead,          // no counter
        ".n.png.bumpkit-tmp--0",               // no pid
        ".n.png.bumpkit-tmp-0-0",              // pid 0
        ".n.png.bumpkit-tmp-+" + dead + "-0",  // sign
        "n.png"};
    for (const std::string& name : stale)
        write_bytes(dir + "/" + name, "x");
    for (const std::string& name : kept)
        write_bytes(dir + "/" + name, "x");
    fs::create_directories(dir + "/.d.bumpkit-tmp-" + dead + "-1");  // a folder: kept
    fs::create_directories(dir + "/sub");
    write_bytes(dir + "/sub/.n.png.bumpkit-tmp-" + dead + "-0", "x");  // not recursive
    // Files that changed within the last hour may belong to a process of
    // another host sharing the folder: the default keeps them.
    EXPECT_EQ(remove_stale_temp_files(dir), 0u);
    for (const std::string& name : stale)
        EXPECT_TRUE(fs::exists(dir + "/" + name)) << name;
    EXPECT_EQ(remove_stale_temp_files(dir, 0), stale.size());
    for (const std::string& name : stale)
        EXPECT_FALSE(fs::exists(dir + "/" + name)) << name;
    for (const std::string& name : kept)
        EXPECT_TRUE(fs::exists(dir + "/" + name)) << name;
    EXPECT_TRUE(fs::exists(dir + "/.d.bumpkit-tmp-" + dead + "-1"));
    EXPECT_TRUE(fs::exists(dir + "/sub/.n.png.bumpkit-tmp-" + dead + "-0"));
    EXPECT_EQ(remove_stale_temp_files(dir, 0), 0u);
    EXPECT_EQ(remove_stale_temp_files(dir + "/missing", 0), 0u);
}

namespace {

std::uint32_t crc32(const std::string& s) {
    std::uint32_t c = 0xffffffffu;
    for (const char ch : s) {
        c ^= static_cast<unsigned char>(ch);
        for (int k = 0; k < 8; ++k)
            c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return ~c;
}

std::string be32(std::uint32_t v) {
    return {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
            static_cast<char>(v)};
}

std::string png_chunk(const std::string& type, const std::string& data) {
    return be32(static_cast<std::uint32_t>(data.size())) + type + data + be32(crc32(type + data));
}

// A zlib stream of one stored (uncompressed) deflate block.
std::string zlib_stored(const std::string& text) {
    std::uint32_t a = 1, b = 0;
    for (const char ch : text) {
        a = (a + static_cast<unsigned char>(ch)) % 65521;
        b = (b + a) % 65521;
    }
    const auto n = static_cast<std::uint16_t>(text.size());
    std::string z = "\x78\x01";
    z += '\x01';
    z += static_cast<char>(n & 0xff);
    z += static_cast<char>(n >> 8);
    z += static_cast<char>(~n & 0xff);
    z += static_cast<char>((~n >> 8) & 0xff);
    return z + text + be32((b << 16) | a);
}

}  // namespace

// Item 7: libpng inflated every zTXt chunk in full (a 927 KB file of 300
// such chunks cost 1.98 GB and 20 s); they are dropped before it sees them,
// tEXt and uncompressed iTXt are kept, and the pixels are unchanged.
TEST(IoInput, CompressedPngTextIsNotInflated) {
    const std::string dir = test::temp_dir("io_ztxt");
    const std::string plain = dir + "/plain.png", texts = dir + "/texts.png";
    ASSERT_TRUE(write_u8(plain, 8, 8, 3).ok());
    const std::string bytes = read_bytes(plain);
    const std::size_t after_ihdr = 8 + 12 + 13;
    ASSERT_EQ(bytes.substr(12, 4), "IHDR");
    const std::string extra =
        png_chunk("zTXt", std::string("Zipped\0\0", 8) + zlib_stored("inflated")) +
        png_chunk("iTXt", std::string("ZippedI\0\1\0\0\0", 12) + zlib_stored("inflated too")) +
        png_chunk("iTXt", std::string("PlainI\0\0\0\0\0", 11) + "plain international") +
        png_chunk("tEXt", std::string("PlainT\0", 7) + "plain latin-1");
    write_bytes(texts, bytes.substr(0, after_ihdr) + extra + bytes.substr(after_ihdr));
    auto a = read_image(plain);
    auto b = read_image(texts);
    ASSERT_TRUE(a.ok() && b.ok()) << b.status().message();
    EXPECT_EQ(b.value().info.attribute("Zipped"), "");
    EXPECT_EQ(b.value().info.attribute("ZippedI"), "");
    EXPECT_EQ(b.value().info.attribute("PlainI"), "plain international");
    EXPECT_EQ(b.value().info.attribute("PlainT"), "plain latin-1");
    ASSERT_EQ(a.value().pixels.sample_count(), b.value().pixels.sample_count());
    EXPECT_EQ(std::memcmp(a.value().pixels.data(), b.value().pixels.data(),
                          a.value().pixels.sample_count() * sizeof(float)),
              0);
    // The content hash is of the file as it is, chunks and all.
    const std::string texts_bytes = read_bytes(texts);
    EXPECT_EQ(b.value().info.content_hash, content_hash(texts_bytes.data(), texts_bytes.size()));
}
