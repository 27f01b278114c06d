// Validation and input preparation shared by every height_to_normal path.
#include <charconv>
#include <cmath>
#include <string>

#include "height_kernels.hpp"
#include "parallel.hpp"

namespace bumpkit {
namespace detail {

namespace {

std::array<double, 2 * kMaxKernelRadius + 1> binomial_taps(int length) {
    // Row `length - 1` of Pascal's triangle, centred in the tap array.
    std::array<double, 2 * kMaxKernelRadius + 1> taps{};
    std::vector<double> row{1.0};
    for (int i = 1; i < length; ++i) {
        std::vector<double> next(row.size() + 1, 0.0);
        for (std::size_t j = 0; j < row.size(); ++j) {
            next[j] += row[j];
            next[j + 1] += row[j];
        }
        row = next;
    }
    const int r = (length - 1) / 2;
    for (int j = 0; j < length; ++j) taps[static_cast<std::size_t>(kMaxKernelRadius - r + j)] = row[static_cast<std::size_t>(j)];
    return taps;
}

// Sobel of odd size n: smoothing binomial(n), derivative binomial(n-2) * [-1 0 1].
SeparableTerm sobel_term(int n, double weight) {
    SeparableTerm t;
    t.radius = (n - 1) / 2;
    t.weight = weight;
    const auto s = binomial_taps(n);
    const auto b = binomial_taps(n - 2);
    for (std::size_t i = 0; i < s.size(); ++i) {
        t.smooth[i] = s[i];
        const double left = i + 1 < b.size() ? b[i + 1] : 0.0;  // b shifted right
        const double right = i >= 1 ? b[i - 1] : 0.0;          // b shifted left
        t.derive[i] = right - left;
    }
    return t;
}

void normalize(SeparableTerm& t) {
    double s = 0.0, d = 0.0;
    for (int k = -kMaxKernelRadius; k <= kMaxKernelRadius; ++k) {
        s += t.smooth[static_cast<std::size_t>(k + kMaxKernelRadius)];
        d += k * t.derive[static_cast<std::size_t>(k + kMaxKernelRadius)];
    }
    for (auto& v : t.smooth) v /= s;
    for (auto& v : t.derive) v /= d;
}

// A 3-tap term with the given smoothing weights and the [-1 0 1] derivative.
SeparableTerm three_tap(double side, double centre) {
    SeparableTerm t;
    t.radius = 1;
    t.smooth[kMaxKernelRadius - 1] = side;
    t.smooth[kMaxKernelRadius] = centre;
    t.smooth[kMaxKernelRadius + 1] = side;
    t.derive[kMaxKernelRadius - 1] = -1.0;
    t.derive[kMaxKernelRadius + 1] = 1.0;
    return t;
}

}  // namespace

std::vector<SeparableTerm> kernel_terms(GradientKernel kernel) {
    std::vector<SeparableTerm> terms;
    switch (kernel) {
    case GradientKernel::central: terms = {three_tap(0.0, 1.0)}; break;
    case GradientKernel::sobel: terms = {sobel_term(3, 1.0)}; break;
    case GradientKernel::scharr: terms = {three_tap(3.0, 10.0)}; break;
    case GradientKernel::prewitt: terms = {three_tap(1.0, 1.0)}; break;
    case GradientKernel::sobel5: terms = {sobel_term(5, 1.0)}; break;
    case GradientKernel::multiscale:
        terms = {sobel_term(3, 8.0 / 15.0), sobel_term(5, 4.0 / 15.0), sobel_term(7, 2.0 / 15.0),
                 sobel_term(9, 1.0 / 15.0)};
        break;
    }
    for (auto& t : terms) normalize(t);
    return terms;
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

ConstImageView height_plane(ConstImageView in, const HeightToNormalOptions& o, Image& storage) {
    const int index = channel_index(o.channel, in.channels);
    if (in.channels == 1 && !o.nan_as) return in;  // already a finite plane
    storage = Image(in.width, in.height, 1);
    const float fallback = o.nan_as.value_or(0.0f);
    const float wr = o.channel == HeightChannel::luma ? 0.2126f : 1.0f / 3.0f;
    const float wg = o.channel == HeightChannel::luma ? 0.7152f : 1.0f / 3.0f;
    const float wb = o.channel == HeightChannel::luma ? 0.0722f : 1.0f / 3.0f;
    ImageView out = storage.view();
    parallel_rows(in.height, in.width, resolve_threads(o.exec.threads), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* src = in.row(y);
            float* dst = out.row(y);
            const auto c = static_cast<std::ptrdiff_t>(in.channels);
            for (int x = 0; x < in.width; ++x) {
                const float* p = src + x * c;
                const float v = index >= 0 ? p[index] : wr * p[0] + wg * p[1] + wb * p[2];
                dst[x] = std::isfinite(v) ? v : fallback;
            }
        }
    });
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

double texel_gain(const HeightToNormalOptions& o, int width) noexcept {
    return o.texel_strength ? *o.texel_strength : o.strength * width;
}

Status validate_height_input(ConstImageView in, const HeightToNormalOptions& o) {
    const char* what = "from-height";
    if (in.empty())
        return Status::error(ErrorCode::input, what, "", "the height image is empty (0 pixels)");
    if (o.channel == HeightChannel::a && detail::alpha_index(in.channels) < 0)
        return Status::error(ErrorCode::usage, what, "",
                             "--channel a: the image has no alpha channel");
    if (o.keep_alpha && detail::alpha_index(in.channels) < 0)
        return Status::error(ErrorCode::usage, what, "", "--keep-alpha: the image has no alpha channel");
    const double gain = texel_gain(o, in.width);
    const double s = o.texel_strength ? *o.texel_strength : o.strength;
    if (!std::isfinite(gain) || s < 0.0 || s > kMaxStrength)
        return Status::error(ErrorCode::usage, what, "",
                             "strength must be in [0, " + std::to_string(kMaxStrength) + "]");
    if (o.nan_as && !std::isfinite(*o.nan_as))
        return Status::error(ErrorCode::usage, what, "", "--nan-as must be a finite number");
    if (o.nan_as) return {};

    // Count non-finite heights in the channels the result reads.
    const int index = detail::channel_index(o.channel, in.channels);
    const int first = index >= 0 ? index : 0;
    const int last = index >= 0 ? index : 2;
    long bad = 0;
    int first_x = -1, first_y = -1;
    for (int y = 0; y < in.height; ++y) {
        const float* row = in.row(y);
        for (int x = 0; x < in.width; ++x) {
            const float* p = row + static_cast<std::ptrdiff_t>(x) * in.channels;
            bool finite = true;
            for (int c = first; c <= last; ++c) finite = finite && std::isfinite(p[c]);
            if (!finite && bad++ == 0) {
                first_x = x;
                first_y = y;
            }
        }
    }
    if (bad > 0)
        return Status::error(ErrorCode::input, what, "",
                             std::to_string(bad) + " NaN/Inf height texels (first at x=" +
                                 std::to_string(first_x) + ", y=" + std::to_string(first_y) +
                                 "); use --nan-as VALUE to replace them");
    return {};
}

}  // namespace bumpkit
