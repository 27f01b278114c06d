// A program outside the bumpkit tree that uses the library as a package user
// does (tests/install/run_install_test.cmake builds it against an installed
// bumpkit and inside a parent project): the version macros, a conversion on
// an in-memory image with a known result, an error returned as a Status, and
// a TGA written and read (through the OpenImageIO module the library finds).
#include <bumpkit/bumpkit.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>

namespace {

int fail(const char* what) {
    std::fprintf(stderr, "bumpkit consumer: %s\n", what);
    return 1;
}

}  // namespace

int main() {
    if (std::string_view(BUMPKIT_VERSION_STRING) != BUMPKIT_EXPECTED_VERSION) {
        std::fprintf(stderr, "bumpkit consumer: version %s, expected %s\n", BUMPKIT_VERSION_STRING,
                     BUMPKIT_EXPECTED_VERSION);
        return 1;
    }

    // A 16x16 ramp rising 1/16 per texel to the right. With a gain of 8 per
    // texel every kernel sees the slope 1/16 exactly, so the normal is
    // normalize(-8/16, 0, 1) = (-1/sqrt(5), 0, 2/sqrt(5)) away from the edges.
    bumpkit::Image height(16, 16, 1);
    for (int y = 0; y < height.height(); ++y)
        for (int x = 0; x < height.width(); ++x)
            height.at(x, y, 0) = static_cast<float>(x) / 16.0f;
    bumpkit::HeightToNormalOptions options;
    options.texel_strength = 8.0;
    options.edge = bumpkit::EdgeMode::clamp;
    bumpkit::Image normals;
    if (const bumpkit::Status s = bumpkit::height_to_normal(height.view(), options, normals); !s)
        return fail(s.message().c_str());
    if (normals.width() != 16 || normals.height() != 16 || normals.channels() != 3)
        return fail("the normal map is not 16x16x3");
    const double expected[3] = {-1.0 / std::sqrt(5.0), 0.0, 2.0 / std::sqrt(5.0)};
    for (int c = 0; c < 3; ++c) {
        const double got = static_cast<double>(normals.at(8, 8, c));
        if (!(std::fabs(got - expected[c]) < 1e-5)) {
            std::fprintf(stderr, "bumpkit consumer: normal[%d] at (8, 8) is %.7f, expected %.7f\n",
                         c, got, expected[c]);
            return 1;
        }
    }

    // Errors come back as a Status with the documented category.
    options.texel_strength = -1.0;
    const bumpkit::Status bad = bumpkit::height_to_normal(height.view(), options, normals);
    if (bad.ok() || bad.code() != bumpkit::ErrorCode::usage)
        return fail("a negative strength was not a usage error");

    // A TGA written and read back: TGA goes through the OpenImageIO module
    // (bumpkit_oiio.so), which the installed library must find by itself.
    const std::string tga = std::string(BUMPKIT_CONSUMER_DIR) + "/consumer.tga";
    bumpkit::WriteOptions write;
    write.type = bumpkit::PixelType::u8;
    const bumpkit::PixelBuffer codes = bumpkit::quantize(height.view(), write.type);
    if (const bumpkit::Status s = bumpkit::write_image(tga, codes, write); !s)
        return fail(s.message().c_str());
    auto back = bumpkit::read_image(tga);
    if (!back) return fail(back.status().message().c_str());
    if (back.value().info.format != "targa" || back.value().pixels.width() != 16 ||
        !(std::fabs(back.value().pixels.at(5, 3, 0) - 80.0f / 255.0f) < 1e-6f))
        return fail("the TGA did not read back as written");

    std::printf("bumpkit %s: normal at (8, 8) = (%.6f, %.6f, %.6f)\n", BUMPKIT_VERSION_STRING,
                static_cast<double>(normals.at(8, 8, 0)), static_cast<double>(normals.at(8, 8, 1)),
                static_cast<double>(normals.at(8, 8, 2)));
    return 0;
}
