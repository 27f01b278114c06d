// Tier 3, issue 14: OpenImageIO is a module (bumpkit_oiio.so) loaded on
// first need: the tool and libbumpkit do not link it, runs on EXR never
// load it, and a missing or broken module is a one-line error naming the
// file and the module path looked for.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"
#include "run.hpp"
#include "scoped_env.hpp"

using namespace bumpkit::test;

namespace {

// `readelf -d` of a file: its dynamic section.
std::string readelf_dynamic(const std::string& file) {
    std::string out;
    FILE* p = ::popen(("readelf -d '" + file + "' 2>&1").c_str(), "r");
    if (p == nullptr) return out;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;)
        out.append(buf, n);
    ::pclose(p);
    return out;
}

// A small image of each kind the tests read: EXR (bumpkit's own codec) and
// TGA (the module's).
std::string make_input(const std::string& dir, const std::string& name, bumpkit::PixelType t) {
    bumpkit::Image img(16, 16, 1);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x)
            img.at(x, y, 0) = static_cast<float>(x + y) / 32.0f;
    bumpkit::WriteOptions w;
    w.type = t;
    const std::string path = dir + "/" + name;
    EXPECT_TRUE(bumpkit::write_image(path, bumpkit::quantize(img.view(), t), w).ok()) << path;
    return path;
}

}  // namespace

TEST(CodecModule, NeitherTheToolNorLibbumpkitLinkOpenImageIO) {
    const std::string tool = readelf_dynamic(BUMPKIT_EXE);
    ASSERT_TRUE(contains(tool, "(NEEDED)")) << tool;  // readelf ran and read it
    EXPECT_FALSE(contains(tool, "libOpenImageIO")) << tool;
    const std::string library = BUMPKIT_LIBRARY_FILE;
    if (library.size() > 3 && library.rfind(".so") != std::string::npos) {
        const std::string lib = readelf_dynamic(library);
        ASSERT_TRUE(contains(lib, "(NEEDED)")) << lib;
        EXPECT_FALSE(contains(lib, "libOpenImageIO")) << lib;
    }
    // The module does (so the check above can see it when it is there).
    const std::string module = readelf_dynamic(BUMPKIT_OIIO_MODULE_FILE);
    EXPECT_TRUE(contains(module, "libOpenImageIO")) << module;
}

TEST(CodecModule, ExrAndVersionNeedNoModule) {
    const std::string dir = temp_dir("codec_module_exr");
    const std::string in = make_input(dir, "h.exr", bumpkit::PixelType::f16);
    const ScopedEnv env("BUMPKIT_OIIO_MODULE", dir + "/no/bumpkit_oiio.so");
    const auto v = run_bumpkit({"--version"});
    EXPECT_EQ(v.exit_code, 0) << v.err;
    const auto r = run_bumpkit({"from-height", in, "-o", dir + "/n.exr"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(std::filesystem::exists(dir + "/n.exr"));
}

TEST(CodecModule, MissingOrBrokenModuleIsOneLineNamingFileAndModule) {
    const std::string dir = temp_dir("codec_module_missing");
    const std::string exr = make_input(dir, "h.exr", bumpkit::PixelType::f16);
    const std::string tga = make_input(dir, "h.tga", bumpkit::PixelType::u8);
    const std::string missing = dir + "/nowhere/bumpkit_oiio.so";
    {
        const ScopedEnv env("BUMPKIT_OIIO_MODULE", missing);
        // Reading a TGA needs the module: input error (3).
        const auto r = run_bumpkit({"from-height", tga, "-o", dir + "/a.exr"});
        expect_clean_failure(r, {{3}, {"h.tga", missing, "module"}, {}});
        // Writing one: output error (4), nothing written.
        const auto w = run_bumpkit({"from-height", exr, "-o", dir + "/b.tga"});
        expect_clean_failure(w, {{4}, {"b.tga", missing, "module"}, {}});
        EXPECT_FALSE(std::filesystem::exists(dir + "/b.tga"));
    }
    // A file that is no shared object.
    const std::string broken = dir + "/broken_oiio.so";
    write_bytes(broken, "not an ELF file\n");
    const ScopedEnv env("BUMPKIT_OIIO_MODULE", broken);
    const auto r = run_bumpkit({"from-height", tga, "-o", dir + "/c.exr"});
    expect_clean_failure(r, {{3}, {"h.tga", broken, "module"}, {}});
}
