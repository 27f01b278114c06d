// Shading: validation, the plan, geometry, and dispatch to a method.
#include "bumpkit/shade.hpp"

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "parallel.hpp"
#include "shade_internal.hpp"
#include "shade_table.hpp"
#include "simd.hpp"
#include "turn.hpp"
#include "vec8.hpp"

namespace bumpkit {
namespace {

constexpr double kPi = 3.14159265358979323846;

Status bad_scene(const std::string& cause) {
    return Status::error(ErrorCode::usage, "shade", "", cause);
}

bool finite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
double length(const Vec3& v) {
    return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

Status validate(const ShadeInputs& in, const ShadeScene& s, const ShadeOptions& o) {
    if ((in.normals == nullptr) == (in.polar == nullptr))
        return Status::error(ErrorCode::internal, "shade", "",
                             "give exactly one of normals and polar");
    if (in.normals && (in.normals->width() <= 0 || in.normals->channels() < 3))
        return Status::error(ErrorCode::input, "shade", "",
                             "the normal map is empty or has fewer than 3 channels");
    if (in.polar && in.polar->angles.width() <= 0)
        return Status::error(ErrorCode::input, "shade", "", "the polar map is empty");
    if (s.lights.empty()) return bad_scene("at least one light is needed (ShadeScene::lights)");
    for (const Light& l : s.lights) {
        if (!finite(l.vector) || !finite(l.color) || !std::isfinite(l.intensity))
            return bad_scene("light values must be finite");
        if (s.light_type == LightType::directional && length(l.vector) < 1e-12)
            return bad_scene("a directional light needs a non-zero direction");
        if (l.intensity < 0 || l.color.x < 0 || l.color.y < 0 || l.color.z < 0)
            return bad_scene("light colour and intensity must not be negative");
    }
    if (!finite(s.view) || length(s.view) < 1e-12)
        return bad_scene("ShadeScene::view needs a non-zero, finite direction");
    if (!(s.kd >= 0) || !(s.ks >= 0) || !std::isfinite(s.kd) || !std::isfinite(s.ks))
        return bad_scene("ShadeScene::kd and ShadeScene::ks must be finite and >= 0");
    if (!(s.shininess >= 1) || !(s.shininess <= 100000))
        return bad_scene("ShadeScene::shininess must be in [1, 100000]");
    if (!finite(s.ambient) || s.ambient.x < 0 || s.ambient.y < 0 || s.ambient.z < 0)
        return bad_scene("ShadeScene::ambient must be finite and >= 0");
    if (!(s.tile_u > 0) || !(s.tile_v > 0) || s.tile_u > 1e6 || s.tile_v > 1e6)
        return bad_scene("ShadeScene::tile_u/v need positive repeat counts");
    if (s.width < 0 || s.height < 0 || s.width > 65536 || s.height > 65536)
        return bad_scene("output size must be in [1, 65536]");
    if (s.projection == Projection::perspective && !(s.camera_distance > 1.0))
        return bad_scene("ShadeScene::camera_distance must be greater than 1 (outside the object)");
    if (o.method == ShadeMethod::polar_lut || o.method == ShadeMethod::automatic) {
        auto t = SinCosTable::make(o.lut_size);
        if (!t) return t.status().with_what("shade");
    }
    return {};
}

}  // namespace

OpCounts shade_op_counts(ShadeMethod m, const ShadePlan& p) {
    // Per pixel and light, for diffuse (+ specular when the plan has it), as
    // the kernels in src/shade_kernels.cpp are written (a sign flip or a
    // select counts as nothing). Trig counts sin and cos separately (the
    // polar method evaluates them with v8::sincos, polar-lut reads a table).
    const int terms = p.specular ? 2 : 1;
    const bool constant = p.identity_frame && !p.light_per_pixel && !p.view_per_pixel;
    OpCounts c;
    auto world_vectors = [&] {  // L, V per pixel as needed; H = normalize(L + V); the L . Ng gate
        if (p.light_per_pixel) c.mul += 6, c.add += 5, c.sqrt += 1, c.div += 1;
        if (p.view_per_pixel) c.mul += 6, c.add += 5, c.sqrt += 1, c.div += 1;
        if (p.specular && (p.light_per_pixel || p.view_per_pixel))
            c.mul += 6, c.add += 5, c.sqrt += 1, c.div += 1;
        c.mul += 3, c.add += 2;
    };
    if (m == ShadeMethod::polar_table) {
        // Per pixel, whatever the number of lights: one lookup (exact table)
        // or a bilinear blend of 4 nodes of 3 + lights values, then the clamp.
        if (p.table_interpolated)
            c.lookups = 4, c.mul = 4 * (3 + p.lights) + 3 * p.lights + 6,
            c.add = 3 * (3 + p.lights) + 3 * p.lights + 6;
        else
            c.lookups = 1;
        return c;
    }
    const bool polar = m == ShadeMethod::polar || m == ShadeMethod::polar_lut;
    int& fetch = m == ShadeMethod::polar_lut ? c.lookups : c.trig;  // sin/cos: table or v8::sincos
    if (!polar) {
        if (constant) {
            c.mul = 3 * terms;  // a dot per term (N' is unit already, L and H per image)
            c.add = 2 * terms;
        } else {
            world_vectors();
            if (p.identity_frame) {
                c.mul += 3 * terms, c.add += 2 * terms;  // tangent space = world: a dot
            } else {
                c.mul += 4;  // the frame's products (Ng, and B's x and z)
                // [T; B; N] v (8 mul 5 add), normalize (4 mul 2 add), dot
                c.mul += terms * (8 + 4 + 3), c.add += terms * (5 + 2 + 2);
                c.sqrt += terms, c.div += terms;
            }
        }
        if (m == ShadeMethod::reference && !p.identity_frame) c.trig += 4;
    } else if (constant) {
        // z-form of eq. 5: sin aL sin aN + cos aL cos aN cos(bL - bN)
        c.mul = 3 * terms;
        c.add = 2 * terms;  // the sum and the angle difference
        fetch = 2 + terms;  // sin/cos aN, cos(bv - bN) per term
        if (m == ShadeMethod::polar && terms * p.lights > 1) {
            // polar with two or more terms: sin/cos bN once, cos(bV - bN)
            // by the difference identity (2 mul, and an add for the
            // subtraction's)
            c.trig = 4;
            c.mul += 2 * terms;
        }
    } else {
        world_vectors();
        c.mul += 2;  // N' from its angles
        fetch += 4;  // sin/cos aN, sin/cos bN
        if (p.identity_frame) {
            c.mul += 3 * terms, c.add += 2 * terms;  // a dot
        } else {
            // Eq. 5 with the vector's polar sines/cosines taken from its
            // components and the difference identities for bV - bG (8 mul
            // 4 add), then the dot; the frame's Ng (2 mul).
            c.mul += 2 + terms * (8 + 3), c.add += terms * (4 + 2);
        }
    }
    return c;
}

std::string ShadePlan::explain() const {
    std::ostringstream s;
    s << "plan: method " << to_string(method) << " (" << why << "), " << width << "x" << height
      << ", " << lights << (lights == 1 ? " light" : " lights")
      << (polar_input ? ", polar map input" : ", normal map input") << "\n";
    if (method == ShadeMethod::polar_table) return s.str() + detail::table_explain(*this);
    std::vector<std::string> per_image;
    if (!light_per_pixel)
        per_image.push_back(std::string("light directions L") +
                            (specular && !view_per_pixel ? " and half vectors H" : ""));
    if (identity_frame && !light_per_pixel &&
        (method == ShadeMethod::polar || method == ShadeMethod::polar_lut))
        per_image.push_back(std::string("their polar angles (aL, bL") +
                            (specular && !view_per_pixel ? ", aH, bH" : "") + ")");
    if (!identity_frame || light_per_pixel || view_per_pixel)
        per_image.push_back("geometry buffer (texel, frame angles aG bG, position)");
    if (!polar_input && (method == ShadeMethod::polar || method == ShadeMethod::polar_lut)) {
        // Half a step in a and half a double step in b (b over 360 degrees):
        // the largest move of a normal by the storage (docs/accuracy.md).
        const int bits = polar_bits == PolarBits::b8    ? 8
                         : polar_bits == PolarBits::b10 ? 10
                         : polar_bits == PolarBits::b12 ? 12
                         : polar_bits == PolarBits::b16 ? 16
                                                        : 0;
        const double deg = bits ? 180.0 / std::ldexp(1.0, bits) * std::sqrt(5.0) / 2 : 8e-6;
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "normal map -> %s polar angles (aN, bN), a storage error of up to %.2g "
                      "degrees per normal (16 bits, default material: up to 0.013 8-bit levels "
                      "at n = 1, 0.04 at n = 1000; auto counts it)",
                      bits ? (std::to_string(bits) + "-bit").c_str() : "float", deg);
        per_image.push_back(buf);
    }
    if (polar_input && (method == ShadeMethod::reference || method == ShadeMethod::tbn))
        per_image.push_back("polar map -> normals");
    if (method == ShadeMethod::polar_lut)
        per_image.push_back("sin/cos table of " + std::to_string(lut_size) + " entries");
    s << "  per image: ";
    for (std::size_t i = 0; i < per_image.size(); ++i)
        s << (i ? "; " : "") << per_image[i];
    if (per_image.empty()) s << "nothing beyond the plan";
    s << "\n  per pixel: ";
    if (identity_frame)
        s << "identity frame (plane): no tangent transform";
    else
        s << "tangent frame from the geometric normal's angles (aG, bG)";
    if (light_per_pixel) s << "; L from the light position";
    if (view_per_pixel) s << "; V and H from the camera position";
    s << (specular ? "; diffuse + specular"
                   : "; diffuse only (ks = 0: no half vector, no specular)")
      << "\n";
    s << "  ops per pixel and light: " << ops.mul << " mul, " << ops.add << " add, " << ops.lookups
      << " table lookups, " << ops.sqrt << " sqrt, " << ops.div << " div, " << ops.trig
      << " trig calls";
    if (specular) s << ", plus log2(n) multiplies for the power";
    s << "\n  paper's claim for one vector transform: 6 mul + 3 add + 6 lookups (no "
         "normalization)\n";
    return s.str();
}

Result<ShadePlan> plan_shade(const ShadeInputs& in, const ShadeScene& s, const ShadeOptions& o) {
    if (Status st = validate(in, s, o); !st) return st;
    ShadePlan p;
    const int mw = in.normals ? in.normals->width() : in.polar->angles.width();
    const int mh = in.normals ? in.normals->height() : in.polar->angles.height();
    const bool plane = s.geometry == Geometry::plane;
    p.width = s.width > 0 ? s.width : (plane ? mw : 512);
    p.height = s.height > 0 ? s.height : (plane ? mh : 512);
    p.identity_frame = plane;
    p.light_per_pixel = s.light_type == LightType::point;
    p.view_per_pixel = s.projection == Projection::perspective;
    p.specular = s.ks > 0;
    p.polar_input = in.polar != nullptr;
    p.lights = static_cast<int>(s.lights.size());
    p.lut_size = o.lut_size;
    p.lut_interp = o.lut_interp;
    p.polar_bits = o.method == ShadeMethod::polar ? PolarBits::f32 : PolarBits::b16;
    if (p.polar_input) p.polar_bits = in.polar->layout.bits;
    if (o.method == ShadeMethod::automatic) {
        if (Status st = detail::choose_automatic(p, o, s, in); !st) return st;
        // polar-table, where the scene allows it, is not in the measured
        // table: its error is bounded per plan (0 on 8/10-bit polar codes,
        // float rounding; a normal map's storage bound otherwise). It wins
        // from the sizes measured in docs/performance.md (8-bit codes: 1.5x
        // tbn at 512^2 float output, 7x at 1024^2; 10-bit codes, whose
        // table is 16x larger: 1.0x at 2048^2, 2.4x at 4096^2).
        ShadePlan table = p;
        table.method = ShadeMethod::polar_table;
        if (detail::table_plan(in, s, o, table)) {
            const double predicted = table.table_bound_levels + table.storage_bound_levels + 1e-4;
            const double pixels = static_cast<double>(p.width) * p.height;
            const double needed = table.polar_bits == PolarBits::b8 ? 1024.0 * 1024 : 4096.0 * 2048;
            const bool exact =
                table.polar_bits == PolarBits::b8 || table.polar_bits == PolarBits::b10;
            if (exact && predicted <= o.tolerance_levels && pixels >= needed) {
                char buf[320];
                std::snprintf(buf, sizeof buf,
                              "auto: polar-table (one lookup per pixel from a table of the "
                              "lighting per code pair; predicted error %.3g levels, within %g; "
                              "%.3g Mpx, at least the %.3g Mpx where it outruns tbn)",
                              predicted, o.tolerance_levels, pixels * 1e-6, needed * 1e-6);
                table.why = buf;
                p = table;
            }
        }
    } else {
        p.method = o.method;
        p.why = "requested";
    }
    if (p.method == ShadeMethod::polar_table && o.method != ShadeMethod::automatic)
        if (Status st = detail::table_plan(in, s, o, p); !st) return st;
    p.ops = shade_op_counts(p.method, p);
    return p;
}

namespace detail {

SurfacePoint surface_at(const ShadeSetup& s, int x, int y) noexcept {
    SurfacePoint sp;
    const ShadePlan& p = s.plan;
    const double fx = (x + 0.5) / p.width, fy = (y + 0.5) / p.height;  // [0, 1], y down
    double u = 0, v = 0;                                               // texture coordinates, v up
    switch (s.scene.geometry) {
    case Geometry::plane:
        sp.covered = true;
        sp.p[0] = (fx * 2 - 1) * s.aspect;
        sp.p[1] = 1 - fy * 2;
        u = fx;
        v = 1 - fy;
        break;
    case Geometry::sphere:
    case Geometry::cylinder: {
        constexpr double margin = 1.05;  // a little background around the object
        const double X = (fx * 2 - 1) * margin * std::max(1.0, s.aspect);
        const double Y = (1 - fy * 2) * margin * std::max(1.0, 1.0 / s.aspect);
        if (s.scene.geometry == Geometry::sphere) {
            const double r2 = X * X + Y * Y;
            if (r2 >= 1.0) return sp;
            const double Z = std::sqrt(1.0 - r2);
            sp.p[0] = X, sp.p[1] = Y, sp.p[2] = Z;
            sp.a = std::atan2(Y, std::hypot(X, Z));
            sp.b = std::atan2(X, Z);
            v = sp.a / kPi + 0.5;
        } else {
            if (std::abs(X) >= 1.0 || std::abs(Y) > 1.0) return sp;
            const double Z = std::sqrt(1.0 - X * X);
            sp.p[0] = X, sp.p[1] = Y, sp.p[2] = Z;
            sp.a = 0;
            sp.b = std::atan2(X, Z);
            v = (Y + 1) / 2;
        }
        sp.covered = true;
        u = sp.b / (2 * kPi) + 0.5;
        break;
    }
    }
    // Nearest texel of (u, v) repeated by the tile counts; row 0 is v = 1.
    auto wrap = [](double t, int n) {
        const auto i = static_cast<long long>(std::floor(t * n));
        return static_cast<int>(((i % n) + n) % n);
    };
    const int tx = wrap(u * s.scene.tile_u, s.map_w);
    const int ty = wrap((1 - v) * s.scene.tile_v, s.map_h);
    sp.texel = ty * s.map_w + tx;
    return sp;
}

namespace {

using v8::D4;
using v8::dabs;
using v8::dfloor;
using v8::dselect;
using v8::dsplat;
using v8::dsqrt;
using v8::L4;

// atan2(y, x) for x >= 0 (Z >= 0 here) in double, with the float
// polynomial of polar.cpp and the kernels after the usual reduction (y/x,
// (y - x)/(y + x) or -x/y: one division): absolute error 8e-9 rad
// (measured), taken as 1e-6 by the texel margins
// (Shade.GeometryBufferMatchesSurfaceAt holds the result to std::atan2's
// texels, and fails without the margins).
BUMPKIT_INLINE D4 atan2_approx(D4 y, D4 x) {
    const D4 ay = dabs(y);
    const L4 big = ay > 2.41421356237309504880 * x;  // y/x > tan(3 pi / 8)
    const L4 mid = ay > 0.41421356237309504880 * x;  // y/x > tan(pi / 8)
    const D4 num = dselect(big, -x, dselect(mid, ay - x, ay));
    const D4 den = dselect(big, ay, dselect(mid, ay + x, x));
    const L4 zero = den == 0.0;  // x = y = 0
    const D4 r = num / dselect(zero, dsplat(1.0), den);
    const D4 base = dselect(big, dsplat(1.57079632679489661923),
                            dselect(mid, dsplat(0.78539816339744830962), D4{}));
    const D4 z = r * r;
    const D4 t = base + ((((8.05374449538e-2 * z - 1.38776856032e-1) * z + 1.99777106478e-1) * z -
                          3.33329491539e-1) *
                             z * r +
                         r);
    return dselect(y < 0.0, -t, t);
}
constexpr double kAtanError = 1e-6;  // bound used for the texel margins (rad)

// surface_at's wrap(t, n) = floor(t * n) mod n for an approximate t * n off
// by at most `err`: the index, or -2 when t * n lies within err of a cell
// edge (or the modulo rounded badly): the caller takes the exact path.
BUMPKIT_INLINE D4 wrap_or_flag(D4 tn, double err, double n) {
    const D4 lo = dfloor(tn - err), hi = dfloor(tn + err);
    const D4 m = lo - n * dfloor(lo * (1.0 / n));
    return dselect((lo == hi) & (m >= 0.0) & (m < n), m, dsplat(-2.0));
}

// The first n (<= 4) lanes of v to p.
template <class T, class V>
BUMPKIT_INLINE void store4(T* p, V v, int n) {
    if (n == 4)
        std::memcpy(p, &v, sizeof v);
    else
        std::memcpy(p, &v, sizeof(T) * static_cast<std::size_t>(n));
}

// One row of a curved geometry (sphere or cylinder), 4 pixels at a time.
// What depends on the row alone is computed once: on the unit sphere
// hypot(X, Z) = sqrt(1 - Y^2), so sin aG, cos aG and the texel row are the
// row's (the texel row from std::atan2, with the margin for hypot's
// rounding); per pixel remain Z, the longitude's polynomial and the texel
// column.
template <bool Sphere, bool Positions>
BUMPKIT_INLINE void curved_row(const ShadeSetup& s, GeometryBuffer& g, int y, double err_u) {
    const ShadePlan& p = s.plan;
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(g.width);
    constexpr double margin = 1.05;  // surface_at's, with its order of operations
    const double sx = std::max(1.0, s.aspect), sy = std::max(1.0, 1.0 / s.aspect);
    const double mw = s.map_w, mh = s.map_h, W = p.width;
    const double fy = (y + 0.5) / p.height;
    const double Yd = (1 - fy * 2) * margin * sy;
    const D4 Y = dsplat(Yd);
    // The row's latitude (sphere) or height (cylinder) and texel row.
    const double hrow = Sphere && std::abs(Yd) < 1 ? std::sqrt(1 - Yd * Yd) : 1.0;
    const double lrow = 1 / std::sqrt(Yd * Yd + hrow * hrow);
    g.sin_a[static_cast<std::size_t>(y)] = Sphere ? static_cast<float>(Yd * lrow) : 0.0f;
    g.cos_a[static_cast<std::size_t>(y)] = Sphere ? static_cast<float>(hrow * lrow) : 1.0f;
    const double v = Sphere ? std::atan2(Yd, hrow) / kPi + 0.5 : (Yd + 1) / 2;
    const double tv = (1 - v) * s.scene.tile_v * mh;  // surface_at's wrap argument
    const double ty = wrap_or_flag(dsplat(tv), 1e-9 * (std::abs(tv) + 1), mh)[0];
    const double ihrow = 1 / hrow;
    const L4 row_flag = ty < 0 ? L4{} - 1 : L4{};  // the texel row needs the exact path
    L4 flagged{};
    for (int x0 = 0; x0 < g.width; x0 += 4) {
        const int n = std::min(4, g.width - x0);
        const D4 xi = D4{0, 1, 2, 3} + static_cast<double>(x0);
        const D4 fx = (xi + 0.5) / W;
        const D4 X = (fx * 2 - 1) * margin * sx;
        L4 covered;
        D4 Z;
        if constexpr (Sphere) {
            const D4 r2 = X * X + Y * Y;
            covered = r2 < 1.0;
            Z = dsqrt(dselect(covered, 1.0 - r2, dsplat(1.0)));
        } else {
            covered = (dabs(X) < 1.0) & (std::abs(Yd) <= 1.0 ? L4{} - 1 : L4{});
            Z = dsqrt(dselect(covered, 1.0 - X * X, dsplat(1.0)));
        }
        const D4 u = atan2_approx(X, Z) * (1 / (2 * kPi)) + 0.5;
        const D4 sb = X * ihrow, cb = Z * ihrow;
        const D4 tx = wrap_or_flag(u * s.scene.tile_u * mw, err_u, mw);
        const D4 t = dselect((tx < 0.0) | row_flag, dsplat(-2.0), ty * mw + tx);
        const D4 texel = dselect(covered, t, dsplat(-1.0));
        flagged |= texel == -2.0;
        const std::size_t o = row + static_cast<std::size_t>(x0);
        store4(g.texel.data() + o, v8::to_i4(texel), n);
        store4(g.sin_b.data() + o, v8::to_f4(sb), n);
        store4(g.cos_b.data() + o, v8::to_f4(cb), n);
        if constexpr (Positions) {
            store4(g.px.data() + o, v8::to_f4(dselect(covered, X, D4{})), n);
            store4(g.py.data() + o, v8::to_f4(dselect(covered, Y, D4{})), n);
            store4(g.pz.data() + o, v8::to_f4(dselect(covered, Z, D4{})), n);
        }
    }
    bool exact_needed = false;
    for (int i = 0; i < 4; ++i)
        exact_needed |= flagged[i] != 0;
    if (exact_needed)  // the few pixels near a texel edge: std::atan2
        for (int x = 0; x < g.width; ++x) {
            std::int32_t& t = g.texel[row + static_cast<std::size_t>(x)];
            if (t == -2) t = surface_at(s, x, y).texel;
        }
}
}  // namespace

// The buffer without per-pixel trig: the frame's sines and cosines are the
// position's components (sin aG = y / |p|, cos aG = hypot(x, z) / |p|,
// sin bG = x / hypot(x, z), cos bG = z / hypot(x, z)), and the texel comes
// from polynomial angles, except within a margin of a texel edge, where
// surface_at (std::atan2 in double) decides; so every texel index equals
// surface_at's (Shade.GeometryBufferMatchesSurfaceAt).
GeometryBuffer build_geometry(const ShadeSetup& s, int threads) {
    GeometryBuffer g;
    const ShadePlan& p = s.plan;
    g.width = p.width;
    g.height = p.height;
    const bool positions = p.light_per_pixel || p.view_per_pixel;
    const Geometry geom = s.scene.geometry;
    const bool plane = geom == Geometry::plane;
    if (plane && p.width == s.map_w && p.height == s.map_h && s.scene.tile_u == 1 &&
        s.scene.tile_v == 1) {
        g.direct = true;  // texel = pixel
        if (positions) {
            g.col_px.resize(static_cast<std::size_t>(g.width));
            g.row_py.resize(static_cast<std::size_t>(g.height));
            for (int x = 0; x < g.width; ++x)
                g.col_px[static_cast<std::size_t>(x)] =
                    static_cast<float>(surface_at(s, x, 0).p[0]);
            for (int y = 0; y < g.height; ++y)
                g.row_py[static_cast<std::size_t>(y)] =
                    static_cast<float>(surface_at(s, 0, y).p[1]);
        }
        return g;
    }
    const std::size_t n = static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height);
    g.texel.resize(n);
    if (!plane) {
        g.sin_a.resize(static_cast<std::size_t>(g.height));
        g.cos_a.resize(static_cast<std::size_t>(g.height));
        for (auto* v : {&g.sin_b, &g.cos_b})
            v->resize(n);
    }
    if (positions)
        for (auto* v : {&g.px, &g.py, &g.pz})
            v->resize(n);
    const double nu = s.scene.tile_u * s.map_w;
    // Error of t * n from the approximate angles, plus rounding.
    const double err_u = kAtanError / (2 * kPi) * nu + 1e-9 * (nu + 1);
    const bool sphere = geom == Geometry::sphere;
    Execution exec;  // SIMD automatic: both builds give the same bits
    exec.threads = threads;
    parallel_rows_simd(g.height, g.width, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        for (int y = y0; y < y1; ++y) {
            if (plane) {  // no trig: surface_at itself
                const std::size_t row =
                    static_cast<std::size_t>(y) * static_cast<std::size_t>(g.width);
                for (int x = 0; x < g.width; ++x) {
                    const SurfacePoint sp = surface_at(s, x, y);
                    const std::size_t o = row + static_cast<std::size_t>(x);
                    g.texel[o] = sp.texel;
                    if (positions) {
                        g.px[o] = static_cast<float>(sp.p[0]);
                        g.py[o] = static_cast<float>(sp.p[1]);
                        g.pz[o] = 0.0f;
                    }
                }
            } else if (sphere) {
                if (positions)
                    curved_row<true, true>(s, g, y, err_u);
                else
                    curved_row<true, false>(s, g, y, err_u);
            } else {
                if (positions)
                    curved_row<false, true>(s, g, y, err_u);
                else
                    curved_row<false, false>(s, g, y, err_u);
            }
        }
    });
    return g;
}

}  // namespace detail

namespace {

// Texel data the chosen method reads, prepared once per image, rows in
// parallel and vectorized (AVX2 dispatch; both builds give the same bits).

// Unit length once per texel (zero and non-finite texels: +Z), so the
// kernels do no per-pixel normalization of N': detail::normalized's test, in
// double (a reciprocal and three products).
template <int Channels>
BUMPKIT_INLINE void unit_row(const float* __restrict px, int channels, int w, float* __restrict nx,
                             float* __restrict ny, float* __restrict nz) {
    const int ch = Channels > 0 ? Channels : channels;
    for (int x = 0; x < w; ++x) {
        const double X = px[static_cast<std::ptrdiff_t>(x) * ch],
                     Y = px[static_cast<std::ptrdiff_t>(x) * ch + 1],
                     Z = px[static_cast<std::ptrdiff_t>(x) * ch + 2];
        const double l = std::sqrt(X * X + Y * Y + Z * Z);
        const bool ok = l > 1e-300 && l <= DBL_MAX;  // detail::normalized's test
        const double inv = 1.0 / (ok ? l : 1.0);     // one division per texel, not three
        nx[x] = ok ? static_cast<float>(X * inv) : 0.0f;
        ny[x] = ok ? static_cast<float>(Y * inv) : 0.0f;
        nz[x] = ok ? static_cast<float>(Z * inv) : 1.0f;
    }
}

// unit_row for 3 channels, 8 texels at a time: the reciprocal length from a
// float estimate and one Newton step in double (relative error 1.5e-14), so
// the three divisions and the double sqrt are gone and the result is
// unit_row's but where X / l lies within 1.5e-14 of a float rounding edge
// (Shade.FastUnitNormalsMatchTheDoublePath: at most 1 ulp, almost never).
// Texels the float estimate cannot take (zero, huge, tiny, non-finite) go
// through unit_row.
BUMPKIT_INLINE void unit_row3_fast(const float* __restrict px, int w, float* __restrict nx,
                                   float* __restrict ny, float* __restrict nz) {
    using detail::v8::D4;
    using detail::v8::F4;
    int x = 0;
    for (; x + 8 <= w; x += 8) {
        detail::v8::F fx, fy, fz;
        detail::v8::load_rgb(px + 3 * static_cast<std::ptrdiff_t>(x), fx, fy, fz);
        bool fallback = false;
        for (int h = 0; h < 2; ++h) {
            F4 hx, hy, hz;
            std::memcpy(&hx, reinterpret_cast<const float*>(&fx) + 4 * h, sizeof hx);
            std::memcpy(&hy, reinterpret_cast<const float*>(&fy) + 4 * h, sizeof hy);
            std::memcpy(&hz, reinterpret_cast<const float*>(&fz) + 4 * h, sizeof hz);
            const D4 X = __builtin_convertvector(hx, D4), Y = __builtin_convertvector(hy, D4),
                     Z = __builtin_convertvector(hz, D4);
            const D4 l2 = X * X + Y * Y + Z * Z;
            // The float estimate's range (and no NaN, no zero).
            const detail::v8::L4 ok = (l2 > 1e-30) & (l2 < 1e30);
            const F4 l2f =
                __builtin_convertvector(detail::v8::dselect(ok, l2, detail::v8::dsplat(1.0)), F4);
            F4 r0;
            for (int i = 0; i < 4; ++i)
                r0[i] = 1.0f / __builtin_sqrtf(l2f[i]);
            D4 r = __builtin_convertvector(r0, D4);
            r = r * (1.5 - 0.5 * l2 * r * r);  // Newton: 1/sqrt(l2) to 1.5e-14
            const F4 ox = __builtin_convertvector(X * r, F4);
            const F4 oy = __builtin_convertvector(Y * r, F4);
            const F4 oz = __builtin_convertvector(Z * r, F4);
            std::memcpy(nx + x + 4 * h, &ox, sizeof ox);
            std::memcpy(ny + x + 4 * h, &oy, sizeof oy);
            std::memcpy(nz + x + 4 * h, &oz, sizeof oz);
            for (int i = 0; i < 4; ++i)
                fallback |= ok[i] == 0;
        }
        if (fallback)
            unit_row<3>(px + 3 * static_cast<std::ptrdiff_t>(x), 3, 8, nx + x, ny + x, nz + x);
    }
    unit_row<3>(px + 3 * static_cast<std::ptrdiff_t>(x), 3, w - x, nx + x, ny + x, nz + x);
}

}  // namespace

namespace detail {
void unit_normals(ConstImageView src, const Execution& exec, float* nx, float* ny, float* nz) {
    const int w = src.width;
    detail::parallel_rows_simd(src.height, w, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        for (int y = y0; y < y1; ++y) {
            const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
            if (src.channels == 3)
                unit_row3_fast(src.row(y), w, nx + i, ny + i, nz + i);
            else if (src.channels == 4)
                unit_row<4>(src.row(y), 4, w, nx + i, ny + i, nz + i);
            else
                unit_row<0>(src.row(y), src.channels, w, nx + i, ny + i, nz + i);
        }
    });
}
}  // namespace detail

namespace {

// True when every texel of a tightly packed 3-channel map is finite and
// unit length to float rounding (|n|^2 within 2^-22 of 1, about twice what
// rounding a normalized vector to float leaves): the kernels can then read
// the map in place, and what they compute differs from the normalized copy
// by float rounding (Shade.UnitMapsAreReadInPlace). A read-only pass; the
// copy costs an allocation, a read and a write.
bool unit_already(ConstImageView v, const Execution& exec) {
    if (v.row_stride != static_cast<std::ptrdiff_t>(v.width) * 3) return false;
    // The kernels' gathers index it with int32 (3 * texel).
    if (static_cast<double>(v.width) * v.height * 3 > 2147483647.0) return false;
    std::atomic<bool> unit{true};
    detail::parallel_rows_simd(v.height, v.width, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        for (int y = y0; y < y1 && unit.load(std::memory_order_relaxed); ++y) {
            const float* __restrict p = v.row(y);
            bool ok = true;
            for (int x = 0; x < v.width; ++x) {  // branch-free: vectorized
                const double X = p[3 * x], Y = p[3 * x + 1], Z = p[3 * x + 2];
                const double l2 = X * X + Y * Y + Z * Z;  // NaN fails both tests
                ok &= l2 >= 1 - 0x1p-22 && l2 <= 1 + 0x1p-22;
            }
            if (!ok) unit.store(false, std::memory_order_relaxed);
        }
    });
    return unit.load();
}

// Angles of the codes (decode_polar_angles) in radians (polar: a_out,
// b_out) or as Turns (polar-lut: ta_out, tb_out; exact for table codes);
// the outputs a method does not read are null and not computed.
void polar_angles(const PolarMap& pm, const Execution& exec, float* a_out, float* b_out,
                  Turn* ta_out, Turn* tb_out) {
    const int w = pm.angles.width();
    const PolarLayout& l = pm.layout;
    const bool f32 = l.bits == PolarBits::f32;
    const int bits = f32 ? 1 : l.code_bits();
    // decode_polar_angles' arithmetic, hoisted.
    const double step = kPi / std::ldexp(1.0, bits), half = std::ldexp(1.0, bits - 1);
    const bool full = l.b_range == BRange::full;
    const ConstImageView v = pm.angles.view();
    const bool radians = a_out != nullptr;
    detail::parallel_rows_simd(v.height, w, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        for (int y = y0; y < y1; ++y) {
            const float* __restrict codes = v.row(y);
            const std::size_t o = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
            if (radians) {
                float* __restrict ar = a_out + o;
                float* __restrict br = b_out + o;
                for (int x = 0; x < w; ++x) {
                    const double ca = codes[2 * x], cb = codes[2 * x + 1];
                    ar[x] = static_cast<float>(f32 ? ca : (ca - half) * step);
                    br[x] = static_cast<float>(f32 ? cb
                                                   : (full ? cb * 2.0 * step : (cb - half) * step));
                }
            } else {
                Turn* __restrict tar = ta_out + o;
                Turn* __restrict tbr = tb_out + o;
                for (int x = 0; x < w; ++x) {
                    const double ca = codes[2 * x], cb = codes[2 * x + 1];
                    const double a = f32 ? ca : (ca - half) * step;
                    const double b = f32 ? cb : (full ? cb * 2.0 * step : (cb - half) * step);
                    tar[x] = detail::turn_from_radians_inline(a);
                    tbr[x] = detail::turn_from_radians_inline(b);
                }
            }
        }
    });
}

Status prepare_map(const ShadeInputs& in, const ShadePlan& p, const ShadeOptions& o,
                   detail::MapData& m, PolarMap& decoded_polar) {
    const ConstImageView nview = in.normals ? in.normals->view() : ConstImageView{};
    const int w = in.normals ? nview.width : in.polar->angles.width();
    const int h = in.normals ? nview.height : in.polar->angles.height();
    m.width = w;
    m.height = h;
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    const bool polar_method = p.method == ShadeMethod::polar || p.method == ShadeMethod::polar_lut;
    if (!polar_method) {
        if (in.normals && nview.channels == 3 && unit_already(nview, o.exec)) {
            m.normals_in = nview.data;  // read in place: no copy
            return {};
        }
        Image decoded;
        ConstImageView src = nview;
        if (in.polar) {
            if (Status s = polar_to_normals(*in.polar, o.exec, decoded); !s) return s;
            src = decoded.view();
        }
        m.nx.resize(n);
        m.ny.resize(n);
        m.nz.resize(n);
        detail::unit_normals(src, o.exec, m.nx.data(), m.ny.data(), m.nz.data());
    } else {
        const PolarMap* pm = in.polar;
        if (!pm) {
            PolarOptions po;
            po.bits = p.polar_bits;
            po.exec = o.exec;
            if (Status s = normals_to_polar(nview, po, decoded_polar, nullptr); !s) return s;
            pm = &decoded_polar;
        }
        if (p.method == ShadeMethod::polar && pm->layout.bits == PolarBits::f32 &&
            pm->angles.channels() == 2) {
            // Float codes are the angles in radians: read in place (the
            // converted map moves into the map data; an input outlives it).
            if (pm == &decoded_polar) {
                m.owned_polar = std::move(decoded_polar);
                pm = &m.owned_polar;
            }
            m.angles_in = pm->angles.data();
        } else if (p.method == ShadeMethod::polar) {
            m.a.resize(n);
            m.b.resize(n);
            polar_angles(*pm, o.exec, m.a.data(), m.b.data(), nullptr, nullptr);
        } else {
            m.turn_a.resize(n);
            m.turn_b.resize(n);
            polar_angles(*pm, o.exec, nullptr, nullptr, m.turn_a.data(), m.turn_b.data());
        }
    }
    return {};
}

// Nearest resampling of an auxiliary map (albedo, gloss) to the map grid.
void resample(const Image* src, int w, int h, int channels, std::vector<float>* out[3]) {
    if (!src) return;
    for (int c = 0; c < channels; ++c)
        out[c]->resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) {
        const int sy = std::min(src->height() - 1, static_cast<int>((y + 0.5) * src->height() / h));
        for (int x = 0; x < w; ++x) {
            const int sx =
                std::min(src->width() - 1, static_cast<int>((x + 0.5) * src->width() / w));
            for (int c = 0; c < channels; ++c) {
                const float v = src->at(sx, sy, std::min(c, src->channels() - 1));
                (*out[c])[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                          static_cast<std::size_t>(x)] =
                    std::isfinite(v) ? std::max(v, 0.0f) : 0.0f;
            }
        }
    }
}

detail::ShadeSetup make_setup(const ShadeInputs& in, const ShadeScene& s, const ShadePlan& p) {
    detail::ShadeSetup setup;
    setup.scene = s;
    setup.plan = p;
    setup.map_w = in.normals ? in.normals->width() : in.polar->angles.width();
    setup.map_h = in.normals ? in.normals->height() : in.polar->angles.height();
    setup.aspect = static_cast<double>(p.width) / p.height;
    for (const Light& l : s.lights)
        setup.light_dirs.push_back(s.light_type == LightType::directional
                                       ? detail::normalized(l.vector, {0, 0, 1})
                                       : l.vector);
    setup.view_dir = detail::normalized(s.view, {0, 0, 1});
    return setup;
}

}  // namespace

struct PreparedShade::Impl {
    ShadeInputs inputs;
    ShadeOptions options;
    detail::ShadeSetup setup;
    detail::MapData map;
    detail::GeometryBuffer geometry;
    bool has_geometry = false;
    std::optional<SinCosTable> table;
    std::shared_ptr<const detail::TableMap> table_map;  ///< polar-table
};

const ShadePlan& PreparedShade::plan() const noexcept {
    return impl_->setup.plan;
}

Status PreparedShade::render(Image& out) const {
    const Impl& m = *impl_;
    if (m.setup.plan.method == ShadeMethod::reference)
        return detail::shade_reference(m.setup, m.inputs, m.map, out);
    if (m.table_map) return detail::table_render(m.setup, m.map, *m.table_map, m.options, out);
    return detail::shade_fast(m.setup, m.map, m.has_geometry ? &m.geometry : nullptr,
                              m.table ? &*m.table : nullptr, m.options, out);
}

bool PreparedShade::display_from_table() const noexcept {
    return impl_->table_map && detail::table_display_direct(impl_->setup.plan, impl_->map);
}

Status PreparedShade::render_display(const ColorConfig& color, const std::string& colorspace,
                                     PixelType type, PixelBuffer& out) const {
    const Impl& m = *impl_;
    if (display_from_table() && (type == PixelType::u8 || type == PixelType::u16))
        return detail::table_render_display(m.setup, *m.table_map, m.options, color, colorspace,
                                            type, out);
    Image linear;
    if (Status s = render(linear); !s) return s;
    return color.convert_to_buffer(linear.view(), color.scene_linear(), colorspace, type, out);
}

Result<PreparedShade> prepare_shade(const ShadeInputs& in, const ShadeScene& scene,
                                    const ShadeOptions& o) {
    auto planned = plan_shade(in, scene, o);
    if (!planned) return planned.status();
    const ShadePlan& p = planned.value();
    auto impl = std::make_shared<PreparedShade::Impl>();
    impl->inputs = in;
    impl->options = o;
    impl->setup = make_setup(in, scene, p);
    detail::MapData& map = impl->map;
    map.width = impl->setup.map_w;
    map.height = impl->setup.map_h;
    std::vector<float>* albedo[3] = {&map.albedo_r, &map.albedo_g, &map.albedo_b};
    std::vector<float>* gloss[3] = {&map.gloss, nullptr, nullptr};
    resample(in.albedo, map.width, map.height, 3, albedo);
    resample(in.gloss, map.width, map.height, 1, gloss);
    if (p.method == ShadeMethod::polar_table) {
        auto tm = detail::table_prepare(in, impl->setup, o);
        if (!tm) return tm.status();
        impl->table_map = std::move(tm).value();
    } else if (p.method != ShadeMethod::reference) {
        PolarMap converted;
        if (Status s = prepare_map(in, p, o, map, converted); !s) return s;
        impl->has_geometry = !p.identity_frame || p.light_per_pixel || p.view_per_pixel ||
                             p.width != map.width || p.height != map.height || scene.tile_u != 1 ||
                             scene.tile_v != 1;
        if (impl->has_geometry)
            impl->geometry = detail::build_geometry(impl->setup, resolve_threads(o.exec.threads));
        if (p.method == ShadeMethod::polar_lut) impl->table = SinCosTable::make(p.lut_size).value();
    }
    PreparedShade prepared;
    prepared.impl_ = impl;
    return prepared;
}

Status shade(const ShadeInputs& in, const ShadeScene& scene, const ShadeOptions& o, Image& out,
             ShadePlan* plan_out) {
    auto prepared = prepare_shade(in, scene, o);
    if (!prepared) return prepared.status();
    if (plan_out) *plan_out = prepared.value().plan();
    return prepared.value().render(out);
}

}  // namespace bumpkit
