// Private: the float64 reference's per-normal arithmetic (shade.hpp's
// formula), shared by the reference renderer (src/shade_reference.cpp) and by
// polar-table's table build (src/shade_table.cpp), so a table entry is the
// very number the reference computes for that normal.
#pragma once

#include <algorithm>
#include <cmath>

#include "shade_internal.hpp"

namespace bumpkit::detail::ref {

struct V {
    double x, y, z;
};
inline double dot(V a, V b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline V unit(V v, V fallback) {
    const Vec3 n = normalized({v.x, v.y, v.z}, {fallback.x, fallback.y, fallback.z});
    return {n.x, n.y, n.z};
}

/// Tangent frame (T, B, N) of the geometric normal with polar angles (a, b).
struct Frame {
    V T, B, N;
};
inline Frame frame_of(double a, double b) {
    const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
    return {{cb, 0, -sb}, {-sa * sb, ca, -sa * cb}, {ca * sb, sa, ca * cb}};
}

/// A light brought into the tangent frame: L' and H' (unit), and whether it
/// is above the geometric surface at all.
struct FrameLight {
    bool lit = false;
    V Lt{0, 0, 1}, Ht{0, 0, 1};
};
/// L: unit world direction toward the light; Vw: unit toward the viewer.
inline FrameLight light_in_frame(const Frame& f, V L, V Vw, bool specular) {
    FrameLight fl;
    if (dot(L, f.N) <= 0) return fl;  // below the geometric surface
    fl.lit = true;
    fl.Lt = unit({dot(f.T, L), dot(f.B, L), dot(f.N, L)}, {0, 0, 1});
    if (specular) {
        const V Hw{L.x + Vw.x, L.y + Vw.y, L.z + Vw.z};
        const double hl = std::sqrt(dot(Hw, Hw));
        fl.Ht =
            hl > 1e-6 ? unit({dot(f.T, Hw), dot(f.B, Hw), dot(f.N, Hw)}, {0, 0, 1}) : V{0, 0, 1};
    }
    return fl;
}

/// The diffuse and specular bases of a lit light for the unit map normal n.
/// `negligible`: H'.N at or below it gives spec = 0 without the power (the
/// reference passes 0; the table passes a base whose power is far below the
/// double rounding of any sum it joins).
inline void terms(const FrameLight& fl, V n, bool specular, double shininess, double& diff,
                  double& spec, double negligible = 0) {
    diff = std::max(0.0, dot(fl.Lt, n));
    const double base = std::max(0.0, dot(fl.Ht, n));
    spec = specular && base > negligible ? std::pow(base, shininess) : 0.0;
}

/// c += I C (kd albedo diff + ks gloss spec), per channel.
inline void accumulate(const Light& light, double kd, double ks, const double alb[3], double gloss,
                       double diff, double spec, double c[3]) {
    const double col[3] = {light.color.x, light.color.y, light.color.z};
    for (int k = 0; k < 3; ++k)
        c[k] += light.intensity * col[k] * (kd * alb[k] * diff + ks * gloss * spec);
}

/// The unit normal of polar angles given by their sines and cosines
/// (flat for a degenerate result).
inline V normal_of(double sa, double ca, double sb, double cb) {
    return unit({ca * sb, sa, ca * cb}, {0, 0, 1});
}

}  // namespace bumpkit::detail::ref
