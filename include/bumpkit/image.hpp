// bumpkit: the image types every algorithm takes.
//
// Core code sees images only through these views: width, height, interleaved
// channels, a row stride counted in samples, float data. Owning images are
// plain std::vector storage. No third-party image type appears here; the
// OpenImageIO adapter (io.hpp) converts at the boundary.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bumpkit/allocator.hpp"
#include "bumpkit/enum_names.hpp"
#include "bumpkit/execution.hpp"

namespace bumpkit {

/// A mutable view of interleaved float samples. Row y starts at
/// data + y * row_stride; row_stride >= width * channels.
struct ImageView {
    float* data = nullptr;
    int width = 0;
    int height = 0;
    int channels = 0;
    std::ptrdiff_t row_stride = 0;  ///< in floats, not bytes

    float* row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * row_stride; }
    bool empty() const { return data == nullptr || width <= 0 || height <= 0 || channels <= 0; }
};

/// A read-only view of interleaved float samples (same layout as ImageView).
struct ConstImageView {
    const float* data = nullptr;
    int width = 0;
    int height = 0;
    int channels = 0;
    std::ptrdiff_t row_stride = 0;  ///< in floats, not bytes

    ConstImageView() = default;
    ConstImageView(const float* d, int w, int h, int c, std::ptrdiff_t stride)
        : data(d), width(w), height(h), channels(c), row_stride(stride) {}
    ConstImageView(const ImageView& v)  // NOLINT: implicit, adds const only
        : data(v.data),
          width(v.width),
          height(v.height),
          channels(v.channels),
          row_stride(v.row_stride) {}

    const float* row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * row_stride; }
    bool empty() const { return data == nullptr || width <= 0 || height <= 0 || channels <= 0; }
};

/// An owning, tightly packed float image.
class Image {
public:
    Image() = default;
    Image(int width, int height, int channels, float fill = 0.0f);

    /// An image whose samples are left unset, for a caller that writes every
    /// sample (its pages are then first touched by that writer, in parallel).
    static Image uninitialized(int width, int height, int channels);

    int width() const noexcept { return width_; }
    int height() const noexcept { return height_; }
    int channels() const noexcept { return channels_; }
    std::size_t sample_count() const noexcept { return pixels_.size(); }

    ImageView view() noexcept;
    ConstImageView view() const noexcept;
    float* data() noexcept { return pixels_.data(); }
    const float* data() const noexcept { return pixels_.data(); }
    float& at(int x, int y, int c);
    float at(int x, int y, int c) const;

private:
    int width_ = 0, height_ = 0, channels_ = 0;
    std::vector<float, ImageAllocator<float>> pixels_;
};

/// Sample types of stored images. Integer types are unsigned normalized
/// ("unorm"): value v stands for v / (2^bits - 1).
enum class PixelType { u8, u16, f16, f32 };

template <>
struct EnumNames<PixelType> {
    static constexpr std::array<std::pair<PixelType, std::string_view>, 4> table{{
        {PixelType::u8, "8"},
        {PixelType::u16, "16"},
        {PixelType::f16, "half"},
        {PixelType::f32, "float"},
    }};
};

/// Largest code of an integer pixel type (255, 65535); 0 for float types.
int unorm_max(PixelType type) noexcept;
bool is_float(PixelType type) noexcept;

/// Encoded output samples, interleaved and tightly packed, ready to be
/// written: uint8 samples for u8, uint16 for u16, float for f16 and f32 (an
/// f16 buffer holds floats meant for half storage; the writer rounds them).
class PixelBuffer {
public:
    PixelBuffer() = default;
    PixelBuffer(PixelType type, int width, int height, int channels);

    /// Re-shapes in place, keeping the storage when the size allows (so a
    /// buffer reused across calls is not reallocated). Contents are unspecified.
    void reset(PixelType type, int width, int height, int channels);

    PixelType type() const noexcept { return type_; }
    int width() const noexcept { return width_; }
    int height() const noexcept { return height_; }
    int channels() const noexcept { return channels_; }
    /// Bytes of one stored sample: 1, 2 or 4 (f16 is held as float).
    std::size_t sample_bytes() const noexcept;
    std::size_t row_bytes() const noexcept;

    std::byte* bytes() noexcept { return bytes_.data(); }
    const std::byte* bytes() const noexcept { return bytes_.data(); }
    std::size_t size_bytes() const noexcept { return bytes_.size(); }

    template <class T>
    T* row(int y) noexcept {
        return reinterpret_cast<T*>(bytes_.data() + static_cast<std::size_t>(y) * row_bytes());
    }
    template <class T>
    const T* row(int y) const noexcept {
        return reinterpret_cast<const T*>(bytes_.data() +
                                          static_cast<std::size_t>(y) * row_bytes());
    }

private:
    PixelType type_ = PixelType::u8;
    int width_ = 0, height_ = 0, channels_ = 0;
    std::vector<std::byte, ImageAllocator<std::byte>> bytes_;
};

/// Stores float samples as `type`: unorm codes round(clamp(v, 0, 1) * max)
/// for u8 and u16 (data such as heights or alpha, not signed normals); a copy
/// for f16/f32. Non-finite samples become 0. Rows in parallel (`exec`), the
/// same bytes for every setting.
PixelBuffer quantize(ConstImageView image, PixelType type, const Execution& exec = {});

}  // namespace bumpkit
