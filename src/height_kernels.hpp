// Private: the gradient kernels of height_to_normal, as separable terms, and
// the prep helpers shared by the fast path and the float64 reference.
//
// Based on: Sobel/Scharr/Prewitt separable decompositions; the multiscale
// blend follows NVTT's createNormalMap (Sobel 3x3 .. 9x9 with weights), with
// every term normalized to slope units so the blend is too.
#pragma once

#include <array>
#include <vector>

#include "bumpkit/height_to_normal.hpp"

namespace bumpkit::detail {

inline constexpr int kMaxKernelRadius = 4;

/// Integer taps of one separable filter pair, indexed -radius..radius at
/// [0 .. 2 * radius]. g_x = (smooth over rows) x (derive over columns) and
/// g_y = (derive over rows) x (smooth over columns), then scaled by
/// 1 / (sum(smooth) * sum(k * derive[k])) into slope units. These tables are
/// the single definition of every kernel: the fast path instantiates them at
/// compile time (zero taps vanish, unit taps need no multiply) and the
/// reference normalizes them in double precision.
struct KernelTaps {
    int radius = 1;
    std::array<int, 2 * kMaxKernelRadius + 1> smooth{};
    std::array<int, 2 * kMaxKernelRadius + 1> derive{};

    constexpr int smooth_sum() const {
        int s = 0;
        for (int j = 0; j <= 2 * radius; ++j)
            s += smooth[static_cast<std::size_t>(j)];
        return s;
    }
    constexpr int derive_moment() const {  // response to a unit ramp
        int m = 0;
        for (int j = 0; j <= 2 * radius; ++j)
            m += (j - radius) * derive[static_cast<std::size_t>(j)];
        return m;
    }
    /// Factor from integer-tap sums to slope units.
    constexpr double scale() const { return 1.0 / (smooth_sum() * derive_moment()); }
};

// Sobel of size n: smoothing = binomial row n-1, derivative = binomial row
// n-3 convolved with [-1 0 1].
inline constexpr KernelTaps kCentral{1, {0, 1, 0}, {-1, 0, 1}};
inline constexpr KernelTaps kSobel3{1, {1, 2, 1}, {-1, 0, 1}};
inline constexpr KernelTaps kScharr{1, {3, 10, 3}, {-1, 0, 1}};
inline constexpr KernelTaps kPrewitt{1, {1, 1, 1}, {-1, 0, 1}};
inline constexpr KernelTaps kSobel5{2, {1, 4, 6, 4, 1}, {-1, -2, 0, 2, 1}};
inline constexpr KernelTaps kSobel7{3, {1, 6, 15, 20, 15, 6, 1}, {-1, -4, -5, 0, 5, 4, 1}};
inline constexpr KernelTaps kSobel9{
    4, {1, 8, 28, 56, 70, 56, 28, 8, 1}, {-1, -6, -14, -14, 0, 14, 14, 6, 1}};

/// Multiscale blend weights of Sobel 3, 5, 7, 9 (8:4:2:1, NVTT's idea).
inline constexpr std::array<double, 4> kMultiscaleWeights{8.0 / 15, 4.0 / 15, 2.0 / 15, 1.0 / 15};

/// One term of a kernel in double precision, normalized to slope units:
/// sum(smooth) = 1 and sum(k * derive[k]) = 1, times the blend weight.
struct SeparableTerm {
    int radius = 1;
    std::array<double, 2 * kMaxKernelRadius + 1> smooth{};
    std::array<double, 2 * kMaxKernelRadius + 1> derive{};
    double weight = 1.0;
};

/// The terms of a kernel (one, or four for multiscale), derived from the
/// integer tables above.
std::vector<SeparableTerm> kernel_terms(GradientKernel kernel);

/// Index of sample i in [0, n) under an edge mode (any i, any n >= 1).
inline int resolve_edge(int i, int n, EdgeMode mode) noexcept {
    if (i >= 0 && i < n) return i;
    switch (mode) {
    case EdgeMode::clamp: return i < 0 ? 0 : n - 1;
    case EdgeMode::mirror: {
        const int period = 2 * n;
        int m = i % period;
        if (m < 0) m += period;
        return m < n ? m : period - 1 - m;
    }
    case EdgeMode::wrap:
    default: {
        int m = i % n;
        return m < 0 ? m + n : m;
    }
    }
}

/// The single-channel height plane an input resolves to: a view of the input
/// itself when it already is one finite channel, otherwise `storage` filled
/// with the selected channel (luma/avg mixed, non-finite replaced by nan_as).
/// Precondition: validate_height_input() succeeded.
ConstImageView height_plane(ConstImageView input, const HeightToNormalOptions& options,
                            Image& storage);

/// Channel a HeightChannel reads from an input with `channels` channels, or
/// -1 when it mixes R, G and B (luma, avg on 3+ channels).
int channel_index(HeightChannel channel, int channels) noexcept;

/// The error for a conversion that met `bad_texels` non-finite slopes: names
/// the first non-finite height, or reports an overflow when there is none.
Status nonfinite_height_error(ConstImageView input, const HeightToNormalOptions& options,
                              long bad_texels);

/// Channel index of alpha in an input with `channels` channels, -1 if none.
int alpha_index(int channels) noexcept;

}  // namespace bumpkit::detail
