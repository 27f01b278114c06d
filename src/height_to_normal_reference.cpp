// Height map -> normal map: the float64 reference.
//
// Direct evaluation of every 2-D tap of every term, in double precision, with
// the edge mode applied per sample. No separation into passes, no padding, no
// threads: it shares only the tap definitions with the fast path, so it
// checks the fast path's passes, edges, gain and encoding.
#include <cmath>

#include "height_kernels.hpp"

namespace bumpkit {

Status height_to_normal_reference(ConstImageView height, const HeightToNormalOptions& o,
                                  std::vector<double>& normals) {
    if (Status s = validate_height_input(height, o); !s) return s;
    Image storage;
    const ConstImageView h = detail::height_plane(height, o, storage);
    for (int y = 0; y < h.height; ++y)
        for (int x = 0; x < h.width; ++x)
            if (!std::isfinite(h.row(y)[x])) return detail::nonfinite_height_error(height, o, 1);
    const auto terms = detail::kernel_terms(o.kernel);
    const double k = texel_gain(o, h.width) * (o.invert ? -1.0 : 1.0);
    const double ky = o.y == YConvention::up ? k : -k;
    const int w = h.width, ht = h.height;
    normals.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(ht) * 3, 0.0);

    for (int y = 0; y < ht; ++y) {
        for (int x = 0; x < w; ++x) {
            double gx = 0.0, gy = 0.0;
            for (const auto& t : terms) {
                double tx = 0.0, ty = 0.0;
                for (int j = -t.radius; j <= t.radius; ++j) {
                    const float* row = h.row(detail::resolve_edge(y + j, ht, o.edge.y));
                    for (int i = -t.radius; i <= t.radius; ++i) {
                        const double v = row[detail::resolve_edge(x + i, w, o.edge.x)];
                        const auto ji = static_cast<std::size_t>(j + t.radius);
                        const auto ii = static_cast<std::size_t>(i + t.radius);
                        tx += t.smooth[ji] * t.derive[ii] * v;
                        ty += t.derive[ji] * t.smooth[ii] * v;
                    }
                }
                gx += t.weight * tx;
                gy += t.weight * ty;
            }
            const double nx = -k * gx, ny = ky * gy;
            const double inv = 1.0 / std::sqrt(nx * nx + ny * ny + 1.0);
            double* n = &normals[(static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                  static_cast<std::size_t>(x)) *
                                 3];
            n[0] = nx * inv;
            n[1] = ny * inv;
            n[2] = inv;
        }
    }
    return {};
}

}  // namespace bumpkit
