// Shared by the fast normal -> height solve (to_height.cpp) and its float64
// reference (to_height_reference.cpp): the same slopes, edges and residual.
#pragma once

#include <cstddef>
#include <vector>

#include "bumpkit/to_height.hpp"

namespace bumpkit::detail {

/// Per-texel slopes (to_height.hpp), row-major.
struct Slopes {
    int width = 0, height = 0;
    std::vector<double> p, q;  ///< dh/dx (right), dh/dy (down the rows)
    long clamped_nz = 0, flat_fallback = 0;
};

Status check_to_height_input(ConstImageView normals, const NormalToHeightOptions& options);
Slopes slopes_of(ConstImageView normals, double gain);

/// Calls f(a, b, e) for every edge a -> b of the least-squares system (b right
/// of or below a; wrapping around when periodic), e its target h(b) - h(a).
template <class F>
void for_each_edge(const Slopes& s, bool periodic, F&& f) {
    const auto w = static_cast<std::size_t>(s.width), h = static_cast<std::size_t>(s.height);
    for (std::size_t y = 0; y < h; ++y)
        for (std::size_t x = 0; x < w; ++x) {
            const std::size_t a = y * w + x;
            if (x + 1 < w || periodic) {
                const std::size_t b = y * w + (x + 1) % w;
                f(a, b, 0.5 * (s.p[a] + s.p[b]));
            }
            if (y + 1 < h || periodic) {
                const std::size_t b = ((y + 1) % h) * w + x;
                f(a, b, 0.5 * (s.q[a] + s.q[b]));
            }
        }
}

/// The normal equations' right-hand side: L h = rhs with L the graph
/// Laplacian of the edges (rhs(a) -= e, rhs(b) += e per edge).
std::vector<double> right_hand_side(const Slopes& s, bool periodic);

/// Removes the mean of h and fills the report's residual and counts.
void finish(const Slopes& s, bool periodic, std::vector<double>& h, NormalToHeightReport* report);

}  // namespace bumpkit::detail
