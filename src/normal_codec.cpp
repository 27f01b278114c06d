// Decoding stored normal maps; octahedral encoding.
#include "bumpkit/normal_codec.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <type_traits>
#include <vector>

#include "bumpkit/allocator.hpp"

#include "angle_stats.hpp"
#include "select.hpp"
#include "simd.hpp"

namespace bumpkit {

ChannelLayout detect_normal_layout(ConstImageView v, PixelType type) noexcept {
    if (v.channels == 2) return ChannelLayout::xy;
    if (v.channels != 4 || v.width <= 0 || v.height <= 0 || is_float(type))
        return ChannelLayout::xyz;
    const long n = static_cast<long>(v.width) * v.height;
    const long samples = std::min<long>(n, 1024);
    float lo[4] = {FLT_MAX, FLT_MAX, FLT_MAX, FLT_MAX},
          hi[4] = {-FLT_MAX, -FLT_MAX, -FLT_MAX, -FLT_MAX};
    long in_disc = 0, unit_xyz = 0;
    for (long k = 0; k < samples; ++k) {
        const long i = k * n / samples;  // evenly spread
        const float* p =
            v.row(static_cast<int>(i / v.width)) + static_cast<std::ptrdiff_t>(i % v.width) * 4;
        for (int c = 0; c < 4; ++c)
            lo[c] = std::min(lo[c], p[c]), hi[c] = std::max(hi[c], p[c]);
        const double x = 2.0 * double{p[3]} - 1, y = 2.0 * double{p[1]} - 1;
        in_disc += x * x + y * y <= 1.05 ? 1 : 0;
        const double r = 2.0 * double{p[0]} - 1, b = 2.0 * double{p[2]} - 1;
        unit_xyz += std::abs(std::sqrt(r * r + y * y + b * b) - 1) < 0.1 ? 1 : 0;
    }
    constexpr float kConstant = 2.0f / 255.0f;
    const bool rb_constant = hi[0] - lo[0] <= kConstant && hi[2] - lo[2] <= kConstant;
    const bool alpha_varies = hi[3] - lo[3] > 4.0f / 255.0f;
    return rb_constant && alpha_varies && in_disc * 100 >= samples * 99 && unit_xyz * 2 < samples
               ? ChannelLayout::dxt5nm
               : ChannelLayout::xyz;
}

SampleRange detect_sample_range(ConstImageView v, PixelType type) noexcept {
    if (!is_float(type)) return SampleRange::unit_interval;
    if (v.channels < 3 || v.width <= 0 || v.height <= 0) return SampleRange::signed_values;
    const long n = static_cast<long>(v.width) * v.height;
    const long samples = std::min<long>(n, 1024);
    std::vector<float> as_signed, as_unsigned;
    for (long k = 0; k < samples; ++k) {
        const long i = k * n / samples;  // evenly spread
        const float* p = v.row(static_cast<int>(i / v.width)) +
                         static_cast<std::ptrdiff_t>(i % v.width) * v.channels;
        double s2 = 0, u2 = 0;
        for (int c = 0; c < 3; ++c) {
            const double x = p[c];
            if (!(x >= 0.0 && x <= 1.0)) return SampleRange::signed_values;  // NaN too
            s2 += x * x;
            u2 += (2 * x - 1) * (2 * x - 1);
        }
        as_signed.push_back(static_cast<float>(std::sqrt(s2)));
        as_unsigned.push_back(static_cast<float>(std::sqrt(u2)));
    }
    auto median = [](std::vector<float>& l) {
        const auto mid = l.begin() + static_cast<std::ptrdiff_t>(l.size() / 2);
        std::nth_element(l.begin(), mid, l.end());
        return static_cast<double>(*mid);
    };
    return std::abs(median(as_unsigned) - 1) < std::abs(median(as_signed) - 1)
               ? SampleRange::unit_interval
               : SampleRange::signed_values;
}

Status decode_normals(ConstImageView in, PixelType type, const NormalDecodeOptions& o, Image& out,
                      const Execution& exec, DecodedAs* decoded_as) {
    if (in.empty()) return Status::error(ErrorCode::input, "decode", "", "the normal map is empty");
    if (in.channels < 2)
        return Status::error(ErrorCode::usage, "decode", "",
                             "1-channel image: a normal map needs X and Y at least (a height map "
                             "goes through from-height)");
    ChannelLayout layout =
        o.layout == ChannelLayout::automatic ? detect_normal_layout(in, type) : o.layout;
    if (layout == ChannelLayout::dxt5nm && in.channels < 4) layout = ChannelLayout::xy;
    if (layout == ChannelLayout::xyz && in.channels < 3) layout = ChannelLayout::xy;
    if (o.reconstruct_z && layout == ChannelLayout::xyz) layout = ChannelLayout::xy;
    const SampleRange encoding = !is_float(type) ? SampleRange::unit_interval
                                 : o.encoding == SampleRange::automatic
                                     ? detect_sample_range(in, type)
                                     : o.encoding;
    if (decoded_as) *decoded_as = {layout, encoding};
    const bool two = layout != ChannelLayout::xyz;
    const int xc = layout == ChannelLayout::dxt5nm ? 3 : 0;  // the channel holding X
    const bool unorm = encoding == SampleRange::unit_interval;
    const float sy = o.y == YConvention::down ? -1.0f : 1.0f;
    out = Image::uninitialized(in.width, in.height, 3);
    const ImageView ov = out.view();
    const int w = in.width, ch = in.channels;
    // Rows in parallel; the common 3-channel case as one contiguous loop the
    // compiler vectorizes (then the Y flip on every third sample).
    detail::parallel_rows_simd(in.height, w, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        for (int y = y0; y < y1; ++y) {
            const float* __restrict src = in.row(y);
            float* __restrict dst = ov.row(y);
            if (ch == 3 && !two) {
                if (unorm)
                    for (int i = 0; i < 3 * w; ++i)
                        dst[i] = src[i] * 2.0f - 1.0f;
                else
                    for (int i = 0; i < 3 * w; ++i)
                        dst[i] = src[i];
                if (sy < 0.0f)
                    for (int x = 0; x < w; ++x)
                        dst[3 * x + 1] = sy * dst[3 * x + 1];  // as below (NaN keeps its sign)
                continue;
            }
            for (int x = 0; x < w; ++x) {
                const float* p = src + static_cast<std::ptrdiff_t>(x) * ch;
                auto decode = [&](float v) { return unorm ? v * 2.0f - 1.0f : v; };
                const float nx = decode(p[xc]);
                const float ny = decode(p[1]);
                float nz;
                if (two) {
                    const float r = 1.0f - nx * nx - ny * ny;
                    nz = r > 0.0f ? std::sqrt(r) : 0.0f;  // NaN inputs give r = NaN -> 0
                } else {
                    nz = decode(p[2]);
                }
                dst[3 * x + 0] = nx;
                dst[3 * x + 1] = sy * ny;
                dst[3 * x + 2] = nz;
            }
        }
    });
    return {};
}

namespace {

// encode_unorm_reference without floor and fmin/fmax: for a finite v the
// clamped value is in [0, 1], so truncation is floor; identical codes, and
// the loop vectorizes.
template <class T>
BUMPKIT_INLINE T encode_code(float v, double max) {
    const double u = std::min(std::max(static_cast<double>(v) * 0.5 + 0.5, 0.0), 1.0);
    return static_cast<T>(static_cast<std::int32_t>(u * max + 0.5));
}

template <class T>
BUMPKIT_INLINE void encode_row(const float* __restrict p, int channels, int w, float sy,
                               T* __restrict out) {
    const float s[3] = {1.0f, sy, 1.0f};
    for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) {
            float v = s[c] * p[static_cast<std::ptrdiff_t>(x) * channels + c];
            v = std::isfinite(v) ? v : 0.0f;
            if constexpr (std::is_same_v<T, float>)
                out[3 * x + c] = v;
            else
                out[3 * x + c] = encode_code<T>(v, sizeof(T) == 1 ? 255.0 : 65535.0);
        }
}

}  // namespace

PixelBuffer encode_normals(ConstImageView in, PixelType type, YConvention y,
                           const Execution& exec) {
    PixelBuffer out(type, in.width, in.height, 3);
    const float sy = y == YConvention::down ? -1.0f : 1.0f;
    detail::parallel_rows_simd(
        in.height, in.width, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
            for (int r = y0; r < y1; ++r) {
                const float* p = in.row(r);
                if (type == PixelType::u8)
                    encode_row(p, in.channels, in.width, sy, out.row<std::uint8_t>(r));
                else if (type == PixelType::u16)
                    encode_row(p, in.channels, in.width, sy, out.row<std::uint16_t>(r));
                else
                    encode_row(p, in.channels, in.width, sy, out.row<float>(r));
            }
        });
    return out;
}

/// The float64 reference of encode_normals, serial: encode_unorm_reference
/// per sample (tests hold the fast path to it byte for byte).
PixelBuffer encode_normals_reference(ConstImageView in, PixelType type, YConvention y) {
    PixelBuffer out(type, in.width, in.height, 3);
    const float sy = y == YConvention::down ? -1.0f : 1.0f;
    const int max = unorm_max(type);
    for (int r = 0; r < in.height; ++r)
        for (int x = 0; x < in.width; ++x) {
            const float* p = in.row(r) + static_cast<std::ptrdiff_t>(x) * in.channels;
            for (int c = 0; c < 3; ++c) {
                float v = c == 1 ? sy * p[c] : p[c];
                v = std::isfinite(v) ? v : 0.0f;
                const auto i = static_cast<std::size_t>(3 * x + c);
                if (type == PixelType::u8)
                    out.row<std::uint8_t>(r)[i] =
                        static_cast<std::uint8_t>(encode_unorm_reference(v, max));
                else if (type == PixelType::u16)
                    out.row<std::uint16_t>(r)[i] =
                        static_cast<std::uint16_t>(encode_unorm_reference(v, max));
                else
                    out.row<float>(r)[i] = v;
            }
        }
    return out;
}

AngularError angular_error(ConstImageView a, ConstImageView b, const Execution& exec) {
    auto row_a = [&](int y, Image&) { return a.row(y); };
    auto row_b = [&](int y, Image&) { return b.row(y); };
    return detail::angle_stats(std::min(a.width, b.width), std::min(a.height, b.height), a.channels,
                               b.channels, row_a, row_b, nullptr, exec);
}

AngularError angular_error_reference(ConstImageView a, ConstImageView b) {
    AngularError e;
    std::vector<float> all;
    all.reserve(static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height));
    double sum = 0, sum2 = 0;
    for (int y = 0; y < std::min(a.height, b.height); ++y)
        for (int x = 0; x < std::min(a.width, b.width); ++x) {
            const float* pa = a.row(y) + static_cast<std::ptrdiff_t>(x) * a.channels;
            const float* pb = b.row(y) + static_cast<std::ptrdiff_t>(x) * b.channels;
            const double va[3] = {pa[0], pa[1], pa[2]}, vb[3] = {pb[0], pb[1], pb[2]};
            const double la = va[0] * va[0] + va[1] * va[1] + va[2] * va[2];
            const double lb = vb[0] * vb[0] + vb[1] * vb[1] + vb[2] * vb[2];
            if (!(la > 0.0 && std::isfinite(la) && lb > 0.0 && std::isfinite(lb))) {
                ++e.skipped;
                continue;
            }
            const double d = angle_between_deg(va, vb);
            e.max_deg = std::max(e.max_deg, d);
            sum += d;
            sum2 += d * d;
            all.push_back(static_cast<float>(d));
        }
    e.texels = static_cast<long>(all.size());
    if (all.empty()) return e;
    e.mean_deg = sum / static_cast<double>(all.size());
    e.rms_deg = std::sqrt(sum2 / static_cast<double>(all.size()));
    const auto k = static_cast<std::ptrdiff_t>(static_cast<double>(all.size() - 1) * 0.99);
    std::nth_element(all.begin(), all.begin() + k, all.end());
    e.p99_deg = all[static_cast<std::size_t>(k)];
    return e;
}

void octahedral_encode(const double n[3], double& u, double& v) noexcept {
    const double l1 = std::abs(n[0]) + std::abs(n[1]) + std::abs(n[2]);
    double px = n[0] / l1, py = n[1] / l1;
    if (n[2] < 0.0) {
        const double ox = (1.0 - std::abs(py)) * (px >= 0.0 ? 1.0 : -1.0);
        const double oy = (1.0 - std::abs(px)) * (py >= 0.0 ? 1.0 : -1.0);
        px = ox;
        py = oy;
    }
    u = px;
    v = py;
}

void octahedral_decode(double u, double v, double n[3]) noexcept {
    double x = u, y = v;
    const double z = 1.0 - std::abs(u) - std::abs(v);
    if (z < 0.0) {
        x = (1.0 - std::abs(v)) * (u >= 0.0 ? 1.0 : -1.0);
        y = (1.0 - std::abs(u)) * (v >= 0.0 ? 1.0 : -1.0);
    }
    const double l = std::sqrt(x * x + y * y + z * z);
    n[0] = x / l;
    n[1] = y / l;
    n[2] = z / l;
}

float largest_finite(PixelType type) noexcept {
    switch (type) {
    case PixelType::f16: return 65504.0f;
    case PixelType::f32: return FLT_MAX;
    default: return 0.0f;
    }
}

StoreClamp clamp_to_storable(PixelBuffer& px) noexcept {
    StoreClamp r;
    if (!is_float(px.type())) return r;
    const float top = largest_finite(px.type());
    const int c = px.channels();
    for (int y = 0; y < px.height(); ++y) {
        float* row = px.row<float>(y);
        for (int x = 0; x < px.width(); ++x) {
            bool clamped = false, nan = false;
            for (int k = 0; k < c; ++k) {
                float& v = row[static_cast<std::ptrdiff_t>(x) * c + k];
                if (std::isnan(v)) {
                    v = 0.0f;
                    nan = true;
                } else if (v > top || v < -top) {
                    v = v > 0 ? top : -top;
                    clamped = true;
                }
            }
            r.clamped += clamped ? 1 : 0;
            r.nan += nan ? 1 : 0;
        }
    }
    return r;
}

}  // namespace bumpkit
