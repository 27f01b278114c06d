// Shading: validation, the plan, geometry, and dispatch to a method.
#include "bumpkit/shade.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <sstream>

#include "parallel.hpp"
#include "shade_internal.hpp"
#include "shade_table.hpp"
#include "simd.hpp"
#include "turn.hpp"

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
    if (s.lights.empty()) return bad_scene("at least one --light is needed");
    for (const Light& l : s.lights) {
        if (!finite(l.vector) || !finite(l.color) || !std::isfinite(l.intensity))
            return bad_scene("light values must be finite");
        if (s.light_type == LightType::directional && length(l.vector) < 1e-12)
            return bad_scene("a directional light needs a non-zero direction");
        if (l.intensity < 0 || l.color.x < 0 || l.color.y < 0 || l.color.z < 0)
            return bad_scene("light colour and intensity must not be negative");
    }
    if (!finite(s.view) || length(s.view) < 1e-12)
        return bad_scene("--view needs a non-zero, finite direction");
    if (!(s.kd >= 0) || !(s.ks >= 0) || !std::isfinite(s.kd) || !std::isfinite(s.ks))
        return bad_scene("--kd and --ks must be finite and >= 0");
    if (!(s.shininess >= 1) || !(s.shininess <= 100000))
        return bad_scene("--shininess must be in [1, 100000]");
    if (!finite(s.ambient) || s.ambient.x < 0 || s.ambient.y < 0 || s.ambient.z < 0)
        return bad_scene("--ambient must be finite and >= 0");
    if (!(s.tile_u > 0) || !(s.tile_v > 0) || s.tile_u > 1e6 || s.tile_v > 1e6)
        return bad_scene("--tile needs positive repeat counts");
    if (s.width < 0 || s.height < 0 || s.width > 65536 || s.height > 65536)
        return bad_scene("output size must be in [1, 65536]");
    if (s.projection == Projection::perspective && !(s.camera_distance > 1.0))
        return bad_scene("--distance must be greater than 1 (outside the object)");
    if (o.method == ShadeMethod::polar_lut || o.method == ShadeMethod::automatic) {
        auto t = SinCosTable::make(o.lut_size);
        if (!t) return t.status().with_what("shade");
    }
    return {};
}

}  // namespace

OpCounts shade_op_counts(ShadeMethod m, const ShadePlan& p) {
    // Per pixel and light, for diffuse (+ specular when the plan has it), as
    // the kernels in src/shade_kernels.cpp are written. atan2 counts as a
    // trig call (polar-lut evaluates it with a polynomial, polar with libm).
    const int terms = p.specular ? 2 : 1;
    const bool constant = p.identity_frame && !p.light_per_pixel && !p.view_per_pixel;
    OpCounts c;
    auto world_vectors = [&] {  // L, V per pixel as needed; H = normalize(L + V); the L . Ng gate
        if (p.light_per_pixel) c.mul += 6, c.add += 5, c.sqrt += 1, c.div += 1;
        if (p.view_per_pixel) c.mul += 6, c.add += 5, c.sqrt += 1, c.div += 1;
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
    int& fetch = m == ShadeMethod::polar_lut ? c.lookups : c.trig;  // sin/cos: table or libm
    if (!polar) {
        if (constant) {
            c.mul = 3 * terms;  // a dot per term (N' is unit already, L and H per image)
            c.add = 2 * terms;
        } else {
            world_vectors();
            c.mul += 6;  // T, B, N from the frame's sines and cosines
            c.mul += terms * (9 + 3 + 3 + 1), c.add += terms * (6 + 2 + 2);  // 3x3, normalize, dot
            c.sqrt += terms, c.div += terms;
        }
        if (m == ShadeMethod::reference && !p.identity_frame) c.trig += 4;
    } else if (constant) {
        // z-form of eq. 5: sin aL sin aN + cos aL cos aN cos(bL - bN)
        c.mul = 3 * terms;
        c.add = 2 * terms;  // the sum and the angle difference
        fetch = 2 + terms;  // sin/cos aN, cos(bv - bN) per term
    } else {
        world_vectors();
        c.mul += 2;  // N' from its angles
        fetch += 4;  // sin/cos aN, sin/cos bN
        const int varying = (p.light_per_pixel ? 1 : 0) +
                            (p.specular && (p.light_per_pixel || p.view_per_pixel) ? 1 : 0);
        c.trig += 2 * varying, c.sqrt += varying, c.mul += 2 * varying,
            c.add += varying;  // polar angles
        fetch += 2 * varying;  // sin/cos av
        fetch += 2 * terms;    // sin/cos(bv - bG)
        if (m == ShadeMethod::polar)
            c.mul += 4 * terms, c.add += 2 * terms;          // difference identities
        c.mul += terms * (6 + 3), c.add += terms * (2 + 2);  // eq. 5, dot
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
    if (!polar_input && (method == ShadeMethod::polar || method == ShadeMethod::polar_lut))
        per_image.push_back("normal map -> polar angles (aN, bN)");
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

namespace detail {
Status choose_automatic(ShadePlan& p, const ShadeOptions& o);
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
        if (Status st = detail::choose_automatic(p, o); !st) return st;
    } else {
        p.method = o.method;
        p.why = "requested";
    }
    if (p.method == ShadeMethod::polar_table)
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

GeometryBuffer build_geometry(const ShadeSetup& s, int threads) {
    GeometryBuffer g;
    g.width = s.plan.width;
    g.height = s.plan.height;
    const std::size_t n = static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height);
    g.texel.resize(n);
    for (auto* v : {&g.sin_a, &g.cos_a, &g.sin_b, &g.cos_b, &g.px, &g.py, &g.pz})
        v->resize(n);
    g.turn_a.resize(n);
    g.turn_b.resize(n);
    parallel_rows(g.height, g.width, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < g.width; ++x) {
                const std::size_t i =
                    static_cast<std::size_t>(y) * static_cast<std::size_t>(g.width) +
                    static_cast<std::size_t>(x);
                const SurfacePoint sp = surface_at(s, x, y);
                g.texel[i] = sp.covered ? sp.texel : -1;
                g.sin_a[i] = static_cast<float>(std::sin(sp.a));
                g.cos_a[i] = static_cast<float>(std::cos(sp.a));
                g.sin_b[i] = static_cast<float>(std::sin(sp.b));
                g.cos_b[i] = static_cast<float>(std::cos(sp.b));
                g.turn_a[i] = turn_from_radians(sp.a);
                g.turn_b[i] = turn_from_radians(sp.b);
                g.px[i] = static_cast<float>(sp.p[0]);
                g.py[i] = static_cast<float>(sp.p[1]);
                g.pz[i] = static_cast<float>(sp.p[2]);
            }
    });
    return g;
}

}  // namespace detail

namespace {

// Texel data the chosen method reads, prepared once per image.
//
// unit_normals and polar_angles are the serial double loops they replaced,
// rows in parallel and vectorized (AVX2 dispatch) with the same operations
// in the same precision, so every float they store has the same bits
// (tests/unit/test_pipeline_fast.cpp holds them to the per-texel reference
// byte for byte).

// Unit length once per texel (zero and non-finite texels: +Z), so the
// kernels do no per-pixel normalization of N': detail::normalized in double.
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
        nx[x] = ok ? static_cast<float>(X / l) : 0.0f;
        ny[x] = ok ? static_cast<float>(Y / l) : 0.0f;
        nz[x] = ok ? static_cast<float>(Z / l) : 1.0f;
    }
}

void unit_normals(ConstImageView src, const Execution& exec, float* nx, float* ny, float* nz) {
    const int w = src.width;
    detail::parallel_rows_simd(src.height, w, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        for (int y = y0; y < y1; ++y) {
            const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
            if (src.channels == 3)
                unit_row<3>(src.row(y), 3, w, nx + i, ny + i, nz + i);
            else if (src.channels == 4)
                unit_row<4>(src.row(y), 4, w, nx + i, ny + i, nz + i);
            else
                unit_row<0>(src.row(y), src.channels, w, nx + i, ny + i, nz + i);
        }
    });
}

// Angles of the codes (decode_polar_angles) in radians and as Turns (exact
// for table codes).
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
    detail::parallel_rows_simd(v.height, w, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        for (int y = y0; y < y1; ++y) {
            const float* __restrict codes = v.row(y);
            const std::size_t o = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
            float* __restrict ar = a_out + o;
            float* __restrict br = b_out + o;
            Turn* __restrict tar = ta_out + o;
            Turn* __restrict tbr = tb_out + o;
            for (int x = 0; x < w; ++x) {
                const double ca = codes[2 * x], cb = codes[2 * x + 1];
                const double a = f32 ? ca : (ca - half) * step;
                const double b = f32 ? cb : (full ? cb * 2.0 * step : (cb - half) * step);
                ar[x] = static_cast<float>(a);
                br[x] = static_cast<float>(b);
                tar[x] = detail::turn_from_radians_inline(a);
                tbr[x] = detail::turn_from_radians_inline(b);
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
        Image decoded;
        ConstImageView src = nview;
        if (in.polar) {
            if (Status s = polar_to_normals(*in.polar, o.exec, decoded); !s) return s;
            src = decoded.view();
        }
        m.nx.resize(n);
        m.ny.resize(n);
        m.nz.resize(n);
        unit_normals(src, o.exec, m.nx.data(), m.ny.data(), m.nz.data());
    } else {
        const PolarMap* pm = in.polar;
        if (!pm) {
            PolarOptions po;
            po.bits = p.polar_bits;
            po.exec = o.exec;
            if (Status s = normals_to_polar(nview, po, decoded_polar, nullptr); !s) return s;
            pm = &decoded_polar;
        }
        m.a.resize(n);
        m.b.resize(n);
        m.turn_a.resize(n);
        m.turn_b.resize(n);
        polar_angles(*pm, o.exec, m.a.data(), m.b.data(), m.turn_a.data(), m.turn_b.data());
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
