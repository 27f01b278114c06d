// Shading: the float64 reference. Classic TBN transform with normalization
// and exact trig, every vector in double precision, per pixel and per light
// exactly as the formula in shade.hpp reads. Slow by design.
#include <algorithm>
#include <cmath>

#include "parallel.hpp"
#include "shade_reference.hpp"

namespace bumpkit::detail {
namespace {

using ref::V;

// The map's normal at a texel, normalized (flat for zero or non-finite).
V texel_normal(const ShadeInputs& in, int texel, int map_w) {
    const int x = texel % map_w, y = texel / map_w;
    if (in.normals)
        return ref::unit(
            {in.normals->at(x, y, 0), in.normals->at(x, y, 1), in.normals->at(x, y, 2)}, {0, 0, 1});
    double a, b;
    decode_polar_angles(in.polar->layout, in.polar->angles.at(x, y, 0),
                        in.polar->angles.at(x, y, 1), a, b);
    return ref::normal_of(std::sin(a), std::cos(a), std::sin(b), std::cos(b));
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
                    const ref::Frame f = ref::frame_of(sp.a, sp.b);
                    const V P{sp.p[0], sp.p[1], sp.p[2]};
                    const V n = texel_normal(in, sp.texel, s.map_w);
                    V Vw{s.view_dir.x, s.view_dir.y, s.view_dir.z};
                    if (sc.projection == Projection::perspective) {
                        const double d = sc.camera_distance;
                        Vw = ref::unit({Vw.x * d - P.x, Vw.y * d - P.y, Vw.z * d - P.z}, {0, 0, 1});
                    }
                    c[0] = sc.ambient.x * alb[0];
                    c[1] = sc.ambient.y * alb[1];
                    c[2] = sc.ambient.z * alb[2];
                    for (std::size_t li = 0; li < sc.lights.size(); ++li) {
                        const Vec3 ld = s.light_dirs[li];
                        V L{ld.x, ld.y, ld.z};
                        if (sc.light_type == LightType::point)
                            L = ref::unit({L.x - P.x, L.y - P.y, L.z - P.z}, {0, 0, 0});
                        const ref::FrameLight fl = ref::light_in_frame(f, L, Vw, sc.ks > 0);
                        if (!fl.lit) continue;
                        double diff, spec;
                        ref::terms(fl, n, sc.ks > 0, sc.shininess, diff, spec);
                        ref::accumulate(sc.lights[li], sc.kd, sc.ks, alb, gloss, diff, spec, c);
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
