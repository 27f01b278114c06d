// float64 reference of normals_to_height: the same least-squares system
// (to_height_internal.hpp) solved by plain conjugate gradients, applying the
// graph Laplacian edge by edge instead of diagonalizing it.
#include <cmath>

#include "bumpkit/to_height.hpp"
#include "to_height_internal.hpp"

namespace bumpkit {

Status normals_to_height_reference(ConstImageView normals, const NormalToHeightOptions& o,
                                   std::vector<double>& heights) {
    if (Status s = detail::check_to_height_input(normals, o); !s) return s;
    const bool px = o.edge.x == EdgeMode::wrap, py = o.edge.y == EdgeMode::wrap;
    const detail::Slopes slopes = detail::slopes_of(normals, to_height_gain(o, normals.width));
    const std::size_t n = slopes.p.size();
    std::vector<double> b(n);
    detail::right_hand_side(slopes, px, py, b.data());
    auto apply = [&](const std::vector<double>& x, std::vector<double>& y) {
        y.assign(n, 0.0);
        detail::for_each_edge(slopes, px, py, [&](std::size_t i, std::size_t j, double) {
            y[i] += x[i] - x[j];
            y[j] += x[j] - x[i];
        });
    };
    auto dot = [](const std::vector<double>& u, const std::vector<double>& v) {
        double s = 0;
        for (std::size_t i = 0; i < u.size(); ++i)
            s += u[i] * v[i];
        return s;
    };
    heights.assign(n, 0.0);
    std::vector<double> r = b, d = b, ad;
    double rr = dot(r, r);
    const double stop = 1e-26 * rr;  // relative residual 1e-13
    for (std::size_t it = 0; it < 50 * n + 100 && rr > stop && rr > 0.0; ++it) {
        apply(d, ad);
        const double alpha = rr / dot(d, ad);
        for (std::size_t i = 0; i < n; ++i) {
            heights[i] += alpha * d[i];
            r[i] -= alpha * ad[i];
        }
        const double next = dot(r, r);
        for (std::size_t i = 0; i < n; ++i)
            d[i] = r[i] + next / rr * d[i];
        rr = next;
    }
    detail::finish(slopes, px, py, heights.data(), nullptr);
    return {};
}

}  // namespace bumpkit
