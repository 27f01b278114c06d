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

/// One separable term: g_x = weight * (smooth over rows) x (derive over
/// columns), g_y = weight * (derive over rows) x (smooth over columns).
/// Taps are indexed -radius..radius at [0 .. 2 * radius].
/// Normalization: sum(smooth) = 1, sum(k * derive[k]) = 1 (slope units).
struct SeparableTerm {
    int radius = 1;
    std::array<double, 2 * kMaxKernelRadius + 1> smooth{};
    std::array<double, 2 * kMaxKernelRadius + 1> derive{};
    double weight = 1.0;
};

/// The terms of a kernel (one, or four for multiscale).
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

/// Channel index of alpha in an input with `channels` channels, -1 if none.
int alpha_index(int channels) noexcept;

}  // namespace bumpkit::detail
