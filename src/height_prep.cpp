// Validation and input preparation shared by every height_to_normal path.
#include <atomic>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>

#include "height_kernels.hpp"
#include "parallel.hpp"

namespace bumpkit {
namespace detail {

namespace {

SeparableTerm normalized(const KernelTaps& k, double weight) {
    SeparableTerm t;
    t.radius = k.radius;
    t.weight = weight;
    for (int j = 0; j <= 2 * k.radius; ++j) {
        const auto i = static_cast<std::size_t>(j);
        t.smooth[i] = static_cast<double>(k.smooth[i]) / k.smooth_sum();
        t.derive[i] = static_cast<double>(k.derive[i]) / k.derive_moment();
    }
    return t;
}

}  // namespace

std::vector<SeparableTerm> kernel_terms(GradientKernel kernel) {
    switch (kernel) {
    case GradientKernel::central: return {normalized(kCentral, 1.0)};
    case GradientKernel::sobel: return {normalized(kSobel3, 1.0)};
    case GradientKernel::scharr: return {normalized(kScharr, 1.0)};
    case GradientKernel::prewitt: return {normalized(kPrewitt, 1.0)};
    case GradientKernel::sobel5: return {normalized(kSobel5, 1.0)};
    case GradientKernel::multiscale: break;
    }
    return {normalized(kSobel3, kMultiscaleWeights[0]), normalized(kSobel5, kMultiscaleWeights[1]),
            normalized(kSobel7, kMultiscaleWeights[2]), normalized(kSobel9, kMultiscaleWeights[3])};
}

int alpha_index(int channels) noexcept {
    if (channels == 2) return 1;
    if (channels >= 4) return 3;
    return -1;
}

int channel_index(HeightChannel c, int channels) noexcept {
    if (channels <= 2) return c == HeightChannel::a ? alpha_index(channels) : 0;
    switch (c) {
    case HeightChannel::r: return 0;
    case HeightChannel::g: return 1;
    case HeightChannel::b: return 2;
    case HeightChannel::a: return alpha_index(channels);
    default: return -1;  // mixed
    }
}

void height_plane_into(ConstImageView in, const HeightToNormalOptions& o, ImageView out) {
    const int index = channel_index(o.channel, in.channels);
    // Without nan_as a non-finite height stays as it is, so the kernel finds
    // it (an error naming it), as it does in a one-channel input.
    const bool replace = o.nan_as.has_value();
    const float fallback = o.nan_as.value_or(0.0f);
    const float wr = o.channel == HeightChannel::luma ? 0.2126f : 1.0f / 3.0f;
    const float wg = o.channel == HeightChannel::luma ? 0.7152f : 1.0f / 3.0f;
    const float wb = o.channel == HeightChannel::luma ? 0.0722f : 1.0f / 3.0f;
    parallel_rows(in.height, in.width, resolve_threads(o.exec.threads), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* src = in.row(y);
            float* dst = out.row(y);
            const auto c = static_cast<std::ptrdiff_t>(in.channels);
            for (int x = 0; x < in.width; ++x) {
                const float* p = src + x * c;
                const float v = index >= 0 ? p[index] : wr * p[0] + wg * p[1] + wb * p[2];
                dst[x] = std::isfinite(v) || !replace ? v : fallback;
            }
        }
    });
}

ConstImageView height_plane(ConstImageView in, const HeightToNormalOptions& o, Image& storage) {
    if (in.channels == 1 && !o.nan_as) return in;  // already a finite plane
    storage = Image::uninitialized(in.width, in.height, 1);
    height_plane_into(in, o, storage.view());
    return storage.view();
}

}  // namespace detail

std::string describe(const HeightToNormalOptions& o) {
    auto number = [](double v) {
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, v);
        return std::string(buf, r.ptr);
    };
    std::string s = "kernel=" + std::string(to_string(o.kernel));
    if (o.texel_strength)
        s += " texel-strength=" + number(*o.texel_strength);
    else
        s += " strength=" + number(o.strength);
    s += " edge=" + std::string(to_string(o.edge)) + " y=" + std::string(to_string(o.y)) +
         " channel=" + std::string(to_string(o.channel)) + " invert=" + (o.invert ? "1" : "0") +
         " keep-alpha=" + (o.keep_alpha ? "1" : "0");
    if (o.nan_as) s += " nan-as=" + number(*o.nan_as);
    return s;
}

namespace detail {

std::optional<std::pair<int, int>> first_nonfinite_height(ConstImageView in,
                                                          const HeightToNormalOptions& o) {
    const int index = channel_index(o.channel, in.channels);
    const int first = index >= 0 ? index : 0;
    const int last = index >= 0 ? index : 2;
    for (int y = 0; y < in.height; ++y)
        for (int x = 0; x < in.width; ++x)
            for (int c = first; c <= last; ++c)
                if (!std::isfinite(in.row(y)[static_cast<std::ptrdiff_t>(x) * in.channels + c]))
                    return std::pair{x, y};
    return std::nullopt;
}

Status nonfinite_height_error(const HeightToNormalOptions& o, long bad_texels,
                              std::optional<std::pair<int, int>> first) {
    if (o.nan_as) {
        // The NaN/Inf heights were replaced: what overflowed is a slope.
        char value[32];
        std::snprintf(value, sizeof value, "%g", static_cast<double>(*o.nan_as));
        return Status::error(
            ErrorCode::input, "from-height", "",
            std::to_string(bad_texels) +
                " texels have slopes that overflow float after HeightToNormalOptions::nan_as " +
                value +
                " replaced the NaN/Inf heights (choose a value nearer the "
                "other heights)");
    }
    if (first)
        return Status::error(ErrorCode::input, "from-height", "",
                             "NaN/Inf height texels (first at x=" + std::to_string(first->first) +
                                 ", y=" + std::to_string(first->second) +
                                 "); use HeightToNormalOptions::nan_as to replace them");
    return Status::error(ErrorCode::input, "from-height", "",
                         std::to_string(bad_texels) +
                             " texels have slopes too large for float (heights near 1e19 or more)");
}

Status nonfinite_height_error(ConstImageView in, const HeightToNormalOptions& o, long bad_texels) {
    return nonfinite_height_error(o, bad_texels,
                                  o.nan_as ? std::nullopt : first_nonfinite_height(in, o));
}

Status validate_height_shape(int width, int height, int channels, const HeightToNormalOptions& o) {
    const char* what = "from-height";
    if (width <= 0 || height <= 0 || channels <= 0)
        return Status::error(ErrorCode::input, what, "", "the height image is empty (0 pixels)");
    if (o.channel == HeightChannel::a && alpha_index(channels) < 0)
        return Status::error(ErrorCode::usage, what, "",
                             "HeightToNormalOptions::channel a: the image has no alpha channel");
    if (o.keep_alpha && alpha_index(channels) < 0)
        return Status::error(ErrorCode::usage, what, "",
                             "HeightToNormalOptions::keep_alpha: the image has no alpha channel");
    const double gain = texel_gain(o, width);
    const double s = o.texel_strength ? *o.texel_strength : o.strength;
    if (!std::isfinite(gain) || s < 0.0 || s > kMaxStrength)
        return Status::error(ErrorCode::usage, what, "",
                             "strength must be in [0, " + std::to_string(kMaxStrength) + "]");
    if (o.nan_as && !std::isfinite(*o.nan_as))
        return Status::error(ErrorCode::usage, what, "",
                             "HeightToNormalOptions::nan_as must be a finite number");
    return {};
}

}  // namespace detail

double texel_gain(const HeightToNormalOptions& o, int width) noexcept {
    return o.texel_strength ? *o.texel_strength : o.strength * width;
}

Status validate_height_input(ConstImageView in, const HeightToNormalOptions& o) {
    if (in.empty())  // a null view too
        return detail::validate_height_shape(0, 0, 0, o);
    return detail::validate_height_shape(in.width, in.height, in.channels, o);
}

}  // namespace bumpkit
