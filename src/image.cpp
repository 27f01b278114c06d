#include "bumpkit/image.hpp"

#include <algorithm>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstring>

#include "simd.hpp"

namespace bumpkit {

namespace {
std::size_t count(int w, int h, int c) {
    return static_cast<std::size_t>(std::max(w, 0)) * static_cast<std::size_t>(std::max(h, 0)) *
           static_cast<std::size_t>(std::max(c, 0));
}
}  // namespace

Image::Image(int width, int height, int channels, float fill)
    : width_(width),
      height_(height),
      channels_(channels),
      pixels_(count(width, height, channels), fill) {}

Image Image::uninitialized(int width, int height, int channels) {
    Image img;
    img.width_ = width;
    img.height_ = height;
    img.channels_ = channels;
    img.pixels_.resize(count(width, height, channels));  // default-init: see allocator.hpp
    return img;
}

ImageView Image::view() noexcept {
    return {pixels_.data(), width_, height_, channels_,
            static_cast<std::ptrdiff_t>(width_) * channels_};
}

ConstImageView Image::view() const noexcept {
    return {pixels_.data(), width_, height_, channels_,
            static_cast<std::ptrdiff_t>(width_) * channels_};
}

float& Image::at(int x, int y, int c) {
    assert(x >= 0 && x < width_ && y >= 0 && y < height_ && c >= 0 && c < channels_);
    return pixels_[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                    static_cast<std::size_t>(x)) *
                       static_cast<std::size_t>(channels_) +
                   static_cast<std::size_t>(c)];
}

float Image::at(int x, int y, int c) const {
    return const_cast<Image*>(this)->at(x, y, c);
}

int unorm_max(PixelType type) noexcept {
    switch (type) {
    case PixelType::u8: return 255;
    case PixelType::u16: return 65535;
    default: return 0;
    }
}

bool is_float(PixelType type) noexcept {
    return type == PixelType::f16 || type == PixelType::f32;
}

PixelBuffer::PixelBuffer(PixelType type, int width, int height, int channels)
    : type_(type), width_(width), height_(height), channels_(channels) {
    bytes_.resize(count(width, height, channels) * sample_bytes());
}

void PixelBuffer::reset(PixelType type, int width, int height, int channels) {
    type_ = type;
    width_ = width;
    height_ = height;
    channels_ = channels;
    bytes_.resize(count(width, height, channels) * sample_bytes());
}

std::size_t PixelBuffer::sample_bytes() const noexcept {
    switch (type_) {
    case PixelType::u8: return 1;
    case PixelType::u16: return 2;
    default: return 4;
    }
}

std::size_t PixelBuffer::row_bytes() const noexcept {
    return count(width_, 1, channels_) * sample_bytes();
}

namespace {
template <class T>
BUMPKIT_INLINE void quantize_row(const float* __restrict src, T* __restrict dst, int n, float max) {
    for (int i = 0; i < n; ++i) {
        // Written so the loop vectorizes: NaN and +-Inf fail the first test.
        const float v = src[i];
        const bool finite = v <= FLT_MAX && v >= -FLT_MAX;
        const float c = finite ? (v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v)) : 0.0f;
        dst[i] = static_cast<T>(static_cast<std::int32_t>(c * max + 0.5f));
    }
}
}  // namespace

PixelBuffer quantize(ConstImageView in, PixelType type, const Execution& exec) {
    PixelBuffer out(type, in.width, in.height, in.channels);
    const int n = in.width * in.channels;
    detail::parallel_rows_simd(
        in.height, in.width, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
            for (int y = y0; y < y1; ++y) {
                const float* src = in.row(y);
                switch (type) {
                case PixelType::u8: quantize_row(src, out.row<std::uint8_t>(y), n, 255.0f); break;
                case PixelType::u16:
                    quantize_row(src, out.row<std::uint16_t>(y), n, 65535.0f);
                    break;
                default: {
                    float* __restrict dst = out.row<float>(y);
                    for (int i = 0; i < n; ++i)
                        dst[i] = std::isfinite(src[i]) ? src[i] : 0.0f;
                }
                }
            }
        });
    return out;
}

}  // namespace bumpkit
