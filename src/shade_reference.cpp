// Shading: the float64 reference. Classic TBN transform with normalization
// and exact trig, every vector in double precision, per pixel and per light
// exactly as the formula in shade.hpp reads. Slow by design.
#include <algorithm>
#include <cmath>

#include "parallel.hpp"
#include "shade_internal.hpp"

namespace bumpkit::detail {
namespace {

struct V {
    double x, y, z;
};
double dot(V a, V b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
V unit(V v, V fallback) {
    const Vec3 n = normalized({v.x, v.y, v.z}, {fallback.x, fallback.y, fallback.z});
    return {n.x, n.y, n.z};
}

// The map's normal at a texel, normalized (flat for zero or non-finite).
V texel_normal(const ShadeInputs& in, int texel, int map_w) {
    const int x = texel % map_w, y = texel / map_w;
    V n{0, 0, 1};
    if (in.normals) {
        n = {in.normals->at(x, y, 0), in.normals->at(x, y, 1), in.normals->at(x, y, 2)};
    } else {
        double a, b;
        decode_polar_angles(in.polar->layout, in.polar->angles.at(x, y, 0),
                            in.polar->angles.at(x, y, 1), a, b);
        n = {std::cos(a) * std::sin(b), std::sin(a), std::cos(a) * std::cos(b)};
    }
    return unit(n, {0, 0, 1});
}

}  // namespace

Status shade_reference(const ShadeSetup& s, const ShadeInputs& in, const MapData& aux, Image& out) {
    const ShadeScene& sc = s.scene;
    const int w = s.plan.width, h = s.plan.height;
    out = Image(w, h, sc.transparent_background ? 4 : 3);
    const bool has_albedo = !aux.albedo_r.empty(), has_gloss = !aux.gloss.empty();
    parallel_rows(h, w, 1, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < w; ++x) {
                const SurfacePoint sp = surface_at(s, x, y);
                double c[3] = {sc.background.x, sc.background.y, sc.background.z};
                if (sp.covered) {
                    const auto t = static_cast<std::size_t>(sp.texel);
                    const double alb[3] = {has_albedo ? static_cast<double>(aux.albedo_r[t]) : 1.0,
                                           has_albedo ? static_cast<double>(aux.albedo_g[t]) : 1.0,
                                           has_albedo ? static_cast<double>(aux.albedo_b[t]) : 1.0};
                    const double gloss = has_gloss ? static_cast<double>(aux.gloss[t]) : 1.0;
                    const double sa = std::sin(sp.a), ca = std::cos(sp.a), sb = std::sin(sp.b),
                                 cb = std::cos(sp.b);
                    const V T{cb, 0, -sb}, B{-sa * sb, ca, -sa * cb}, N{ca * sb, sa, ca * cb};
                    const V P{sp.p[0], sp.p[1], sp.p[2]};
                    const V n = texel_normal(in, sp.texel, s.map_w);
                    V Vw{s.view_dir.x, s.view_dir.y, s.view_dir.z};
                    if (sc.projection == Projection::perspective) {
                        const double d = sc.camera_distance;
                        Vw = unit({Vw.x * d - P.x, Vw.y * d - P.y, Vw.z * d - P.z}, {0, 0, 1});
                    }
                    c[0] = sc.ambient.x * alb[0];
                    c[1] = sc.ambient.y * alb[1];
                    c[2] = sc.ambient.z * alb[2];
                    for (std::size_t li = 0; li < sc.lights.size(); ++li) {
                        const Light& light = sc.lights[li];
                        const Vec3 ld = s.light_dirs[li];
                        V L{ld.x, ld.y, ld.z};
                        if (sc.light_type == LightType::point)
                            L = unit({L.x - P.x, L.y - P.y, L.z - P.z}, {0, 0, 0});
                        if (dot(L, N) <= 0) continue;  // below the geometric surface
                        const V Lt = unit({dot(T, L), dot(B, L), dot(N, L)}, {0, 0, 1});
                        const double diff = std::max(0.0, dot(Lt, n));
                        double spec = 0;
                        if (sc.ks > 0) {
                            const V Hw{L.x + Vw.x, L.y + Vw.y, L.z + Vw.z};
                            const double hl = std::sqrt(dot(Hw, Hw));
                            const V Ht = hl > 1e-6
                                             ? unit({dot(T, Hw), dot(B, Hw), dot(N, Hw)}, {0, 0, 1})
                                             : V{0, 0, 1};
                            spec = std::pow(std::max(0.0, dot(Ht, n)), sc.shininess);
                        }
                        const double col[3] = {light.color.x, light.color.y, light.color.z};
                        for (int k = 0; k < 3; ++k)
                            c[k] += light.intensity * col[k] *
                                    (sc.kd * alb[k] * diff + sc.ks * gloss * spec);
                    }
                }
                for (int k = 0; k < 3; ++k)
                    out.at(x, y, k) = std::isfinite(c[k]) ? static_cast<float>(c[k]) : 0.0f;
                if (out.channels() == 4) out.at(x, y, 3) = sp.covered ? 1.0f : 0.0f;
            }
    });
    return {};
}

}  // namespace bumpkit::detail
