// Private: the gradient kernels of height_to_normal, as separable terms, and
// the prep helpers shared by the fast path and the float64 reference.
//
// Based on: Sobel/Scharr/Prewitt separable decompositions; the multiscale
// blend follows NVTT's createNormalMap (Sobel 3x3 .. 9x9 with weights), with
// every term normalized to slope units so the blend is too.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <utility>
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
/// itself when it already is one channel and nan_as is unset, otherwise
/// `storage` filled with the selected channel (luma/avg mixed, non-finite
/// replaced by nan_as when set; kept otherwise, for the kernel to report).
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

/// height_plane() into `out` (width x height x 1, the input's size): the
/// selected channel, mixed, non-finite values replaced by nan_as when set.
void height_plane_into(ConstImageView input, const HeightToNormalOptions& options, ImageView out);

/// Position (x, y) of the first non-finite texel, in row-major order, of the
/// channels the height reads (all of R, G, B for luma and avg), if any.
std::optional<std::pair<int, int>> first_nonfinite_height(ConstImageView input,
                                                          const HeightToNormalOptions& options);

/// nonfinite_height_error() with the first non-finite height already found
/// (`first`, ignored when nan_as is set): the whole-image and the streaming
/// path give the same message.
Status nonfinite_height_error(const HeightToNormalOptions& options, long bad_texels,
                              std::optional<std::pair<int, int>> first);

/// The checks of validate_height_input() on an image's shape alone (a
/// streamed input has no view yet).
Status validate_height_shape(int width, int height, int channels,
                             const HeightToNormalOptions& options);

/// Rows of the single-channel height plane as the kernel reads them: a
/// window of consecutive rows [first, first + count) and, for a streamed
/// input whose window has moved on, copies of the first `head_rows` and the
/// last `tail_rows` rows (what the edge modes read beyond either end). The
/// whole-image path has one window holding every row.
struct HeightRows {
    int width = 0;
    int height = 0;
    const float* window = nullptr;
    std::ptrdiff_t stride = 0;  ///< floats from one window row to the next
    int first = 0, count = 0;
    const float* head = nullptr;  ///< rows [0, head_rows), width floats each
    int head_rows = 0;
    const float* tail = nullptr;  ///< rows [height - tail_rows, height)
    int tail_rows = 0;

    /// Row r in [0, height), which the caller guarantees is held.
    const float* row(int r) const noexcept {
        if (r >= first && r - first < count) return window + (r - first) * stride;
        if (r < head_rows) return head + static_cast<std::ptrdiff_t>(r) * width;
        return tail + static_cast<std::ptrdiff_t>(r - (height - tail_rows)) * width;
    }
};

/// Everything the kernel needs for a run of output rows, fixed beforehand.
struct NormalPlan {
    HeightRows rows;
    /// The original (interleaved) input rows from image row `source_first`
    /// on, for the alpha channel; alpha is the channel, -1 = no alpha output.
    ConstImageView source;
    int source_first = 0;
    int alpha = -1;
    EdgeModes edge = EdgeMode::wrap;  ///< rows read edge.y, columns edge.x
    GradientKernel kernel = GradientKernel::sobel;
    double gain_x = 1.0;  ///< n = normalize(-gain_x g_x, gain_y g_y, 1), slope units
    double gain_y = 1.0;
    bool stream = false;  ///< output far larger than the caches: non-temporal stores
};

/// The plan for `options` on an input `source_channels` wide and `width`
/// texels wide (rows, source and source_first are the caller's to set).
NormalPlan make_normal_plan(int width, int source_channels, const HeightToNormalOptions& options);

/// Output channels: 3, or 4 with keep_alpha.
int normal_output_channels(const HeightToNormalOptions& options) noexcept;

/// Radius of the kernel's taps (rows read above and below an output row).
int kernel_radius(GradientKernel kernel) noexcept;

/// The one kernel body of every height_to_normal path: output rows [y0, y1)
/// encoded as `type` (u8, u16 codes; f16/f32 floats) with `channels` (3 or
/// 4) channels, row y at out + (y - y0) * row bytes, on exec's threads.
/// Returns the number of texels whose slope was not finite (stored flat).
long normal_rows(const NormalPlan& plan, const Execution& exec, int y0, int y1, PixelType type,
                 int channels, void* out);

}  // namespace bumpkit::detail
