// Private: angle statistics between two normal images, shared by
// angular_error (convert's and polar's storage error) and compare.
#pragma once

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <vector>

#include "bumpkit/allocator.hpp"
#include "bumpkit/execution.hpp"
#include "bumpkit/normal_codec.hpp"
#include "select.hpp"
#include "simd.hpp"

namespace bumpkit::detail {

/// Angles between a and b (ca and cb >= 3 channels, any length) over w x h
/// texels, row y of each given by row_a(y, scratch) / row_b(y, scratch) (a
/// pointer into the image, or a row decoded into `scratch`, an Image the
/// caller's thread owns): max, mean, rms and p99 over texels where both are finite
/// and non-zero. With `heat` (w x h floats, rows contiguous) it receives the
/// angle in degrees per texel, 0 where both are skipped and 180 where only
/// one is. Rows in parallel, AVX2 dispatch; per-row sums in double combined
/// in row order and an exact p99, so the result is the same for every
/// Execution setting. The float64 reference is angular_error_reference.
template <class RowA, class RowB>
AngularError angle_stats(int w, int h, int ca, int cb, const RowA& row_a, const RowB& row_b,
                         float* heat, const Execution& exec) {
    constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
    AngularError e;
    if (w <= 0 || h <= 0) return e;
    const std::size_t row = static_cast<std::size_t>(w);
    std::vector<float, ImageAllocator<float>> own;
    const bool keep = heat != nullptr;
    if (!keep) {
        own.resize(row * static_cast<std::size_t>(h));
        heat = own.data();
    }
    struct Row {
        double sum = 0, sum2 = 0, max = 0;
        long texels = 0;
    };
    std::vector<Row> rows(static_cast<std::size_t>(h));
    // Skipped texels are marked -1 (both) or -2 (one side) for the p99 pass.
    detail::parallel_rows_simd(h, w, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        std::vector<double> d(row);
        Image scratch_a, scratch_b;
        for (int y = y0; y < y1; ++y) {
            const float* __restrict pa = row_a(y, scratch_a);
            const float* __restrict pb = row_b(y, scratch_b);
            float* __restrict hr = heat + static_cast<std::size_t>(y) * row;
            double* __restrict dr = d.data();
            for (int x = 0; x < w; ++x) {
                const std::ptrdiff_t ia = static_cast<std::ptrdiff_t>(x) * ca,
                                     ib = static_cast<std::ptrdiff_t>(x) * cb;
                const double ax = pa[ia], ay = pa[ia + 1], az = pa[ia + 2];
                const double bx = pb[ib], by = pb[ib + 1], bz = pb[ib + 2];
                const double la = ax * ax + ay * ay + az * az, lb = bx * bx + by * by + bz * bz;
                const bool ok_a = la > 0.0 && la <= DBL_MAX, ok_b = lb > 0.0 && lb <= DBL_MAX;
                const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
                const double angle = atan2_nonneg(std::sqrt(cx * cx + cy * cy + cz * cz),
                                                  ax * bx + ay * by + az * bz) *
                                     kRadToDeg;
                const bool ok = ok_a && ok_b;
                dr[x] = ok ? angle : -1.0;
                hr[x] = ok ? static_cast<float>(angle) : (ok_a == ok_b ? -1.0f : -2.0f);
            }
            Row r;
            for (int x = 0; x < w; ++x) {
                if (!(dr[x] >= 0.0)) continue;
                r.sum += dr[x];
                r.sum2 += dr[x] * dr[x];
                r.max = std::max(r.max, dr[x]);
                ++r.texels;
            }
            rows[static_cast<std::size_t>(y)] = r;
        }
    });
    double sum = 0, sum2 = 0;
    for (const Row& r : rows) {  // in row order: the same sums for any thread count
        sum += r.sum;
        sum2 += r.sum2;
        e.max_deg = std::max(e.max_deg, r.max);
        e.texels += r.texels;
    }
    e.skipped = static_cast<long>(w) * h - e.texels;
    const int threads = resolve_threads(exec.threads);
    if (e.texels > 0) {
        const double n = static_cast<double>(e.texels);
        e.mean_deg = sum / n;
        e.rms_deg = std::sqrt(sum2 / n);
        const auto k = static_cast<std::uint64_t>((n - 1.0) * 0.99);
        e.p99_deg = kth_nonnegative(heat, w, h, k, threads);
    }
    if (keep)
        parallel_rows(h, w, threads, [&](int y0, int y1) {
            for (float* p = heat + static_cast<std::size_t>(y0) * row;
                 p < heat + static_cast<std::size_t>(y1) * row; ++p)
                *p = *p == -1.0f ? 0.0f : (*p == -2.0f ? 180.0f : *p);
        });
    return e;
}

}  // namespace bumpkit::detail
