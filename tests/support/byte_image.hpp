// Test support: 8-bit interleaved images (the BCn encoders' input) read from
// files, for the BCn tests and bumpkit_bcn_accuracy (header-only: the tool
// does not link the gtest support library).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bumpkit/bumpkit.hpp"

namespace bumpkit::test {

struct ByteImage {
    std::vector<std::uint8_t> data;
    int width = 0, height = 0, channels = 0;
    ByteImageView view() const {
        return {data.data(), width, height, channels,
                static_cast<std::ptrdiff_t>(width) * channels};
    }
};

/// The image at `path`, samples rounded to 8 bits (clamped to [0, 1]);
/// empty with `error` set when it cannot be read.
inline ByteImage load_bytes(const std::string& path, std::string* error = nullptr) {
    ByteImage b;
    auto r = read_image(path);
    if (!r) {
        if (error) *error = r.status().message();
        return b;
    }
    const Image& im = r.value().pixels;
    b.width = im.width();
    b.height = im.height();
    b.channels = im.channels();
    b.data.assign(im.sample_count(), 0);
    for (std::size_t i = 0; i < b.data.size(); ++i)
        b.data[i] =
            static_cast<std::uint8_t>(std::lround(std::clamp(im.data()[i], 0.0f, 1.0f) * 255.0f));
    return b;
}

}  // namespace bumpkit::test
