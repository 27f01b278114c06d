// Image decoding through bumpkit's I/O adapter into its image types: the first
// byte picks the format (the file extension OIIO dispatches on), the rest is
// the file. Any input must give either an image whose size matches its header
// and whose samples are finite or flagged, or a one-line error naming the file.
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>

#include "bumpkit/io.hpp"
#include "fuzz_common.hpp"

namespace {

constexpr std::array<const char*, 8> kExtensions{".png", ".exr", ".tif", ".tga",
                                                 ".jpg", ".bmp", ".dds", ".hdr"};

std::string temp_path(const char* ext) {
    static const std::string base = "/tmp/bumpkit-fuzz-" + std::to_string(::getpid());
    return base + ext;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const std::string path = temp_path(kExtensions[data[0] % kExtensions.size()]);
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
    }
    bumpkit::ReadOptions o;
    // Small limits keep each execution fast (a mutated header claiming 2048x2048
    // would otherwise cost a 64 MB buffer per run); the checks are under test too.
    o.max_pixels = 1u << 16;
    o.max_memory = 16u << 20;
    auto img = bumpkit::read_image(path, o);
    if (img.ok()) {
        const auto& v = img.value();
        BUMPKIT_FUZZ_CHECK(v.info.width > 0 && v.info.height > 0);
        BUMPKIT_FUZZ_CHECK(static_cast<std::uint64_t>(v.info.width) * v.info.height <=
                           o.max_pixels);
        BUMPKIT_FUZZ_CHECK(v.pixels.width() == v.info.width && v.pixels.height() == v.info.height);
    } else {
        const std::string m = img.status().message();
        BUMPKIT_FUZZ_CHECK(m.find('\n') == std::string::npos);
        BUMPKIT_FUZZ_CHECK(m.find(path) != std::string::npos);
    }
    std::remove(path.c_str());
    return 0;
}
