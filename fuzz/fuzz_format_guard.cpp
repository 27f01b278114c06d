// The structural checks run before a decoder (src/format_guard.hpp), on
// arbitrary bytes in memory: they must terminate, stay in bounds and name a
// cause whenever they refuse.
#include <algorithm>
#include <cstring>

#include "format_guard.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const bumpkit::detail::ReadAt read = [&](std::uint64_t off, unsigned char* dst,
                                             std::size_t n) -> std::size_t {
        if (off >= size) return 0;
        n = std::min<std::size_t>(n, size - static_cast<std::size_t>(off));
        std::memcpy(dst, data + off, n);
        return n;
    };
    // As a PNG (the signature prepended when missing, so the walk runs).
    if (bumpkit::detail::is_png_signature(data, size)) {
        (void)bumpkit::detail::png_layout_problem(read, size);
    }
    const std::string exr = bumpkit::detail::exr_header_problem(read, size);
    BUMPKIT_FUZZ_CHECK(exr.empty() || exr.rfind("corrupt OpenEXR", 0) == 0);
    const std::string problem = bumpkit::detail::tga_colormap_problem(read, size);
    BUMPKIT_FUZZ_CHECK(problem.empty() || problem.rfind("corrupt TGA", 0) == 0);
    std::string png("\x89PNG\r\n\x1a\n", 8);
    png.append(reinterpret_cast<const char*>(data), size);
    const bumpkit::detail::ReadAt read_png = [&](std::uint64_t off, unsigned char* dst,
                                                 std::size_t n) -> std::size_t {
        if (off >= png.size()) return 0;
        n = std::min<std::size_t>(n, png.size() - static_cast<std::size_t>(off));
        std::memcpy(dst, png.data() + off, n);
        return n;
    };
    const std::string p = bumpkit::detail::png_layout_problem(read_png, png.size());
    BUMPKIT_FUZZ_CHECK(p.empty() || p.find("PNG") != std::string::npos);
    return 0;
}
