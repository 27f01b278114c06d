// Shared by the fast normal -> height solve (to_height.cpp) and its float64
// reference (to_height_reference.cpp): the same slopes, edges and residual.
#pragma once

#include <cstddef>
#include <vector>

#include "bumpkit/allocator.hpp"
#include "bumpkit/to_height.hpp"

namespace bumpkit::detail {

/// Per-texel slopes (to_height.hpp), row-major.
struct Slopes {
    int width = 0, height = 0;
    /// dh/dx (right), dh/dy (down the rows); image memory (huge pages).
    std::vector<double, ImageAllocator<double>> p, q;
    long clamped_nz = 0, flat_fallback = 0;
};

Status check_to_height_input(ConstImageView normals, const NormalToHeightOptions& options);
Slopes slopes_of(ConstImageView normals, double gain);

/// Calls f(a, b, e) for every edge a -> b of the least-squares system (b right
/// of or below a; wrapping around along x when periodic_x, along y when
/// periodic_y), e its target h(b) - h(a).
template <class F>
void for_each_edge(const Slopes& s, bool periodic_x, bool periodic_y, F&& f) {
    const auto w = static_cast<std::size_t>(s.width), h = static_cast<std::size_t>(s.height);
    for (std::size_t y = 0; y < h; ++y) {
        const std::size_t row = y * w;
        const bool last_row = y + 1 == h;
        const std::size_t below = last_row ? 0 : row + w;  // first texel of the next row
        if (last_row && !periodic_y) {
            for (std::size_t x = 0; x + 1 < w; ++x)
                f(row + x, row + x + 1, 0.5 * (s.p[row + x] + s.p[row + x + 1]));
        } else {
            for (std::size_t x = 0; x + 1 < w; ++x) {
                const std::size_t a = row + x;
                f(a, a + 1, 0.5 * (s.p[a] + s.p[a + 1]));
                f(a, below + x, 0.5 * (s.q[a] + s.q[below + x]));
            }
            const std::size_t a = row + w - 1;  // last column: its edge down
            f(a, below + w - 1, 0.5 * (s.q[a] + s.q[below + w - 1]));
        }
        if (periodic_x) {
            const std::size_t a = row + w - 1;  // the wrap-around edge to column 0
            f(a, row, 0.5 * (s.p[a] + s.p[row]));
        }
    }
}

/// The normal equations' right-hand side into `rhs` (one value per texel):
/// L h = rhs with L the graph Laplacian of the edges (rhs(a) -= e, rhs(b) += e).
void right_hand_side(const Slopes& s, bool periodic_x, bool periodic_y, double* rhs);

/// Removes the mean of h (one value per texel) and fills the report's
/// residual and counts.
void finish(const Slopes& s, bool periodic_x, bool periodic_y, double* h,
            NormalToHeightReport* report);

}  // namespace bumpkit::detail
