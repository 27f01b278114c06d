#include "bumpkit/compare.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>
#include <vector>

#include "angle_stats.hpp"
#include "simd.hpp"

namespace bumpkit {
namespace {

double length_of(const float* p) {
    const double x = p[0], y = p[1], z = p[2];
    return std::sqrt(x * x + y * y + z * z);
}

// Angles by detail::angle_stats (atan2(|a x b|, a . b), accurate at small
// and large angles alike; rows in parallel, the same result for any thread
// count).
Result<CompareResult> compare_normals(const CompareInput& a, const CompareInput& b,
                                      const Execution& exec) {
    // Rows decoded as they are compared: no decoded copy of either map.
    const ConstImageView sa = a.samples;
    for (const CompareInput* in : {&a, &b}) {
        Image probe;  // the errors decode_normals gives depend on the channels only
        const ConstImageView& v = in->samples;
        if (Status s = decode_normals(ConstImageView(v.data, v.width, 1, v.channels, v.row_stride),
                                      in->type, in->decode, probe, Execution{1});
            !s)
            return s;
    }
    auto decoder = [](const CompareInput& in) {
        return [&in](int y, Image& scratch) {
            const ConstImageView& v = in.samples;
            (void)decode_normals(ConstImageView(v.row(y), v.width, 1, v.channels, v.row_stride),
                                 in.type, in.decode, scratch, Execution{1});  // checked above
            return static_cast<const float*>(scratch.data());
        };
    };
    CompareResult r;
    r.as = CompareAs::normals;
    r.heatmap = Image::uninitialized(sa.width, sa.height, 1);
    r.angular = detail::angle_stats(sa.width, sa.height, 3, 3, decoder(a), decoder(b),
                                    r.heatmap.data(), exec);
    return r;
}

Result<CompareResult> compare_samples(const CompareInput& a, const CompareInput& b,
                                      const Execution& exec) {
    const ConstImageView va = a.samples, vb = b.samples;
    if (va.channels != vb.channels)
        return Status::error(
            ErrorCode::input, "compare", "",
            std::to_string(va.channels) + " channels against " + std::to_string(vb.channels));
    CompareResult r;
    r.as = CompareAs::image;
    r.heatmap = Image::uninitialized(va.width, va.height, 1);
    const int c = va.channels;
    const auto cs = static_cast<std::size_t>(c);
    // Per row and channel: max, sum, sum of squares; rows combined in order.
    std::vector<double> rows(static_cast<std::size_t>(va.height) * cs * 3);
    const ImageView heatmap = r.heatmap.view();
    detail::parallel_rows_simd(
        va.height, va.width, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
            std::vector<double> d(static_cast<std::size_t>(va.width) * cs);
            for (int y = y0; y < y1; ++y) {
                const float* __restrict ra = va.row(y);
                const float* __restrict rb = vb.row(y);
                double* __restrict dr = d.data();
                for (int i = 0; i < va.width * c; ++i) {
                    const double e = std::abs(double{ra[i]} - double{rb[i]}) * 255.0;
                    dr[i] = e <= DBL_MAX ? e : (ra[i] == rb[i] ? 0.0 : 1e30);  // inf vs inf
                }
                float* heat = heatmap.row(y);
                double* acc = rows.data() + static_cast<std::size_t>(y) * cs * 3;
                for (int x = 0; x < va.width; ++x) {
                    double worst = 0;
                    for (int k = 0; k < c; ++k) {
                        const double e = dr[static_cast<std::ptrdiff_t>(x) * c + k];
                        double* ak = acc + 3 * static_cast<std::size_t>(k);
                        ak[0] = std::max(ak[0], e);
                        ak[1] += e;
                        ak[2] += e * e;
                        worst = std::max(worst, e);
                    }
                    heat[x] = static_cast<float>(std::min(worst, 1e30));
                }
            }
        });
    std::vector<double> sum(cs), sum2(cs);
    r.channels.assign(cs, {});
    for (int y = 0; y < va.height; ++y)  // in row order: the same for any thread count
        for (std::size_t k = 0; k < cs; ++k) {
            const double* ak = rows.data() + (static_cast<std::size_t>(y) * cs + k) * 3;
            r.channels[k].max_levels = std::max(r.channels[k].max_levels, ak[0]);
            sum[k] += ak[1];
            sum2[k] += ak[2];
        }
    const double n = static_cast<double>(va.width) * static_cast<double>(va.height);
    for (std::size_t k = 0; k < cs; ++k) {
        auto& e = r.channels[k];
        e.mean_levels = sum[k] / n;
        e.rms_levels = std::sqrt(sum2[k] / n);
        r.max_levels = std::max(r.max_levels, e.max_levels);
    }
    return r;
}

}  // namespace

bool looks_like_normal_map(const CompareInput& in) {
    const int c = in.samples.channels;
    if (c < 2) return false;
    const ConstImageView v = in.samples;
    if (v.empty()) return false;
    // A sample is enough: up to 65536 texels, decoded alone.
    const long total = static_cast<long>(v.width) * v.height;
    const long step = std::max(1L, total / 65536);
    const long count = (total + step - 1) / step;
    Image picked = Image::uninitialized(static_cast<int>(count), 1, c);
    for (long i = 0, j = 0; i < total; i += step, ++j) {
        const float* src =
            v.row(static_cast<int>(i / v.width)) + static_cast<std::ptrdiff_t>(i % v.width) * c;
        std::copy(src, src + c, picked.view().row(0) + static_cast<std::ptrdiff_t>(j) * c);
    }
    Image n;
    if (!decode_normals(picked.view(), in.type, in.decode, n, Execution{1})) return false;
    std::vector<float> lengths;
    for (int x = 0; x < n.width(); ++x) {
        const double len = length_of(n.view().row(0) + 3 * static_cast<std::ptrdiff_t>(x));
        if (std::isfinite(len)) lengths.push_back(static_cast<float>(len));
    }
    if (lengths.empty()) return false;
    const auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
    std::nth_element(lengths.begin(), mid, lengths.end());
    return *mid >= 0.75f && *mid <= 1.25f;
}

Result<CompareResult> compare_images(const CompareInput& a_in, const CompareInput& b_in,
                                     CompareAs as, const Execution& exec) {
    // The layout (xyz, two-channel, DXT5nm) decided once per map: the
    // normals are decoded row by row.
    CompareInput a = a_in, b = b_in;
    for (CompareInput* in : {&a, &b})
        if (in->decode.layout == ChannelLayout::automatic) {
            in->decode.layout = detect_normal_layout(in->samples, in->type);
            if (in->decode.reconstruct_z && in->decode.layout == ChannelLayout::xyz)
                in->decode.layout = ChannelLayout::xy;
        }
    for (CompareInput* in : {&a, &b})
        if (in->decode.encoding == SampleRange::automatic)
            in->decode.encoding = detect_sample_range(in->samples, in->type);
    if (a.samples.width != b.samples.width || a.samples.height != b.samples.height)
        return Status::error(ErrorCode::input, "compare", "",
                             "sizes differ: " + std::to_string(a.samples.width) + "x" +
                                 std::to_string(a.samples.height) + " against " +
                                 std::to_string(b.samples.width) + "x" +
                                 std::to_string(b.samples.height));
    if (as == CompareAs::automatic)
        as = looks_like_normal_map(a) && looks_like_normal_map(b) ? CompareAs::normals
                                                                  : CompareAs::image;
    return as == CompareAs::normals ? compare_normals(a, b, exec) : compare_samples(a, b, exec);
}

}  // namespace bumpkit
