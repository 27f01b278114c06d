// Private: order statistics and angles for the checking passes (compare,
// validate, the storage error of convert and polar), threaded and
// deterministic.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <vector>

#include "parallel.hpp"
#include "simd.hpp"

namespace bumpkit::detail {

/// atan2(s, c) for s >= 0, in [0, pi]: Cephes' double-precision atan (a
/// rational approximation on [0, 0.66], (t - 1) / (t + 1) above) of
/// min / max, without branches, so a loop of it vectorizes. Within 1 ulp or
/// so of libm's atan2 (tests: relative 1e-15); 0 for (0, 0).
BUMPKIT_INLINE double atan2_nonneg(double s, double c) noexcept {
    const double ac = std::abs(c);
    const double hi = std::max(s, ac), lo = std::min(s, ac);
    const double t = hi > 0.0 ? lo / hi : 0.0;  // [0, 1]
    const bool big = t > 0.66;
    const double x = big ? (t - 1.0) / (t + 1.0) : t;
    const double z = x * x;
    const double p = (((-8.750608600031904122785E-1 * z - 1.615753718733365076637E1) * z -
                       7.500855792314704667340E1) *
                          z -
                      1.228866684490136173410E2) *
                         z -
                     6.485021904942025371773E1;
    const double q = ((((z + 2.485846490142306297962E1) * z + 1.650270098316988542046E2) * z +
                       4.328810604912902668951E2) *
                          z +
                      4.853903996359136964868E2) *
                         z +
                     1.945506571482613964425E2;
    double r = x + x * (z * p / q);
    constexpr double kPi4 = 0.78539816339744830962, kMoreBits = 6.123233995736765886130E-17;
    constexpr double kPi2 = 1.57079632679489661923, kPi = 3.14159265358979323846;
    r = big ? kPi4 + (r + 0.5 * kMoreBits) : r;
    r = s > ac ? kPi2 - r : r;
    return c < 0.0 ? kPi - r : r;
}

/// The k-th smallest (0-based) of the values >= 0 in a w x h float array
/// (rows contiguous); negative values and NaN are not counted. k must be
/// less than their number. Exact and independent of the thread count: two
/// histogram passes over the float bits (non-negative floats order as their
/// bit patterns), the high 16 bits then the low 16 within the chosen bin;
/// counts are integers, merged in any order.
inline float kth_nonnegative(const float* data, int w, int h, std::uint64_t k, int threads) {
    const std::size_t row = static_cast<std::size_t>(w);
    auto histogram = [&](std::vector<std::uint64_t>& total, auto&& bin_of) {
        std::mutex m;
        parallel_rows(h, w, threads, [&](int y0, int y1) {
            std::vector<std::uint32_t> local(total.size(), 0);
            for (int y = y0; y < y1; ++y) {
                const float* r = data + static_cast<std::size_t>(y) * row;
                for (int x = 0; x < w; ++x) {
                    std::uint32_t bits;
                    std::memcpy(&bits, &r[x], 4);
                    const std::uint32_t b = bin_of(bits);
                    if (b < local.size()) ++local[b];
                }
            }
            const std::lock_guard<std::mutex> lock(m);
            for (std::size_t i = 0; i < local.size(); ++i)
                total[i] += local[i];
        });
    };
    auto find = [](const std::vector<std::uint64_t>& hist, std::uint64_t& rank) {
        for (std::uint32_t i = 0; i < hist.size(); ++i) {
            if (rank < hist[i]) return i;
            rank -= hist[i];
        }
        return static_cast<std::uint32_t>(hist.size() - 1);  // k out of range: the largest bin
    };
    constexpr std::uint32_t kNone = 0xffffffffu;
    constexpr std::uint32_t kNan = 0x7f800000u;  // bits above: NaN (below: +Inf and finite)
    std::vector<std::uint64_t> high(0x8000, 0);
    histogram(high, [](std::uint32_t bits) { return bits > kNan ? kNone : bits >> 16; });
    std::uint64_t rank = k;
    const std::uint32_t top = find(high, rank);
    std::vector<std::uint64_t> low(0x10000, 0);
    histogram(low, [top](std::uint32_t bits) {
        return (bits >> 16) == top && bits <= kNan ? bits & 0xffffu : kNone;
    });
    const std::uint32_t bits = top << 16 | find(low, rank);
    float v;
    std::memcpy(&v, &bits, 4);
    return v;
}

}  // namespace bumpkit::detail
