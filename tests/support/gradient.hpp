// Test support: a small deterministic image in any stored type.
#pragma once

#include "bumpkit/image.hpp"

namespace bumpkit::test {

/// w x h x c samples (x * 7 + y * 13 + k * 5) mod 256 / 255, quantized to `t`.
inline PixelBuffer gradient(PixelType t, int w, int h, int c) {
    Image img(w, h, c);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k)
                img.at(x, y, k) = static_cast<float>((x * 7 + y * 13 + k * 5) % 256) / 255.0f;
    return quantize(img.view(), t);
}

}  // namespace bumpkit::test
