// Shading: polar-table. On a plane lit by directional lights and seen
// orthographically the shaded value is a function of the texel's normal
// alone, so it is evaluated once per polar code pair, with the reference's
// float64 arithmetic (shade_reference.hpp), and every pixel is a lookup.
//
// Exact table (8 and 10-bit codes): entry (ca << bits) | cb, only the code
// pairs the map uses evaluated (a bitmap made with the map's indices). An
// entry holds either the final linear colour (no albedo, no gloss: the
// reference's number, rounded to float) or, when albedo and gloss multiply
// the terms per texel, ambient + diffuse sum and the specular sum per
// channel. Entries are 4 samples wide so a pixel is one 16-byte load and one
// store; RGB rows store 16 bytes and let the next pixel overwrite the 4th
// (the last pixel of a row stores 12).
//
// Interpolated table (12/16-bit and float maps): a grid of (N+1)^2 nodes over
// a in [-pi/2, pi/2] and b over [-pi/2, pi/2] (half range) or [-pi, pi]
// (periodic). A node holds the specular sum per channel and, per lit light,
// the signed L'.N: the diffuse clamp max(0, .) is applied after the bilinear
// interpolation, so the terminator's kink costs no accuracy and the error
// is the interpolation of smooth functions (table_bound_levels).
#include "shade_table.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <mutex>
#include <sstream>

#include "parallel.hpp"
#include "shade_reference.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#include <xmmintrin.h>
#endif

namespace bumpkit::detail {

struct TableMap {
    PolarLayout layout;  // of the codes the table is indexed by
    bool interpolated = false;
    int bits = 0;                                                     // exact: code bits per angle
    std::vector<std::uint16_t, ImageAllocator<std::uint16_t>> idx16;  // bits <= 8
    std::vector<std::uint32_t, ImageAllocator<std::uint32_t>> idx32;  // bits 9..10
    std::vector<std::uint64_t> used;                                  // exact: code pairs present
    std::size_t used_count = 0;                                       // exact: pairs present
    std::vector<double> sa, ca, sb, cb;                // exact: sin/cos of the angles of each code
    std::vector<float, ImageAllocator<float>> ta, tb;  // interpolated: grid coordinates
    int axis = 0;                                      // interpolated: cells per axis
    double ha = 0, hb = 0, b0 = 0;
    bool periodic_b = false;
    bool direct = true;                // output pixel = texel
    std::vector<std::int32_t> tx, ty;  // else: texel column per x, row per y
    int map_w = 0;
};

namespace {

constexpr double kPi = 3.14159265358979323846;

using ref::V;

// The lights that reach the plane (L . Ng > 0), in the tangent frame.
struct LitLight {
    const Light* light;
    ref::FrameLight fl;
    double negligible = 0;  // H'.N whose power is below 1e-60 of this light's weight
};
std::vector<LitLight> lit_lights(const ShadeSetup& s) {
    const ref::Frame f = ref::frame_of(0, 0);  // the plane's frame (surface_at: a = b = 0)
    const V Vw{s.view_dir.x, s.view_dir.y, s.view_dir.z};
    std::vector<LitLight> out;
    for (std::size_t i = 0; i < s.scene.lights.size(); ++i) {
        const Vec3 d = s.light_dirs[i];
        const ref::FrameLight fl = ref::light_in_frame(f, {d.x, d.y, d.z}, Vw, s.scene.ks > 0);
        if (!fl.lit) continue;
        // The power of a base below this, times the light's weight, is under
        // 1e-60: far below the double rounding of any sum it could join (and
        // of float's smallest denormal), so it is not evaluated.
        const Light& L = s.scene.lights[i];
        const double w = s.scene.ks * L.intensity * std::max({L.color.x, L.color.y, L.color.z});
        const double negligible =
            w > 0 ? std::exp((-138.0 - std::log(w)) / s.scene.shininess) : 2.0;
        out.push_back({&L, fl, std::isfinite(negligible) ? std::min(negligible, 2.0) : 0.0});
    }
    return out;
}

std::vector<Vec3> unit_dirs(const ShadeScene& s) {
    std::vector<Vec3> d;
    for (const Light& l : s.lights)
        d.push_back(normalized(l.vector, {0, 0, 1}));
    return d;
}

// Sum over the lights above the plane of intensity * the largest channel.
double lit_weight(const ShadeScene& s, const std::vector<Vec3>& dirs) {
    double w = 0;
    for (std::size_t i = 0; i < s.lights.size(); ++i)
        if (dirs[i].z > 0)
            w += s.lights[i].intensity *
                 std::max({s.lights[i].color.x, s.lights[i].color.y, s.lights[i].color.z});
    return w;
}

float finite_or_zero(double v) {
    const float f = static_cast<float>(v);
    return std::fabs(f) <= FLT_MAX ? f : 0.0f;  // NaN and overflow store 0
}

// --- the exact table ------------------------------------------------------

// Per code: sin/cos of the latitude and the longitude it stands for.
void code_trig(TableMap& m, int cells) {
    for (auto* v : {&m.sa, &m.ca, &m.sb, &m.cb})
        v->resize(static_cast<std::size_t>(cells));
    for (int c = 0; c < cells; ++c) {
        double a, b;
        decode_polar_angles(m.layout, static_cast<float>(c), static_cast<float>(c), a, b);
        const auto i = static_cast<std::size_t>(c);
        m.sa[i] = std::sin(a), m.ca[i] = std::cos(a), m.sb[i] = std::sin(b), m.cb[i] = std::cos(b);
    }
}

enum class EntryKind { final_colour, split };

// Evaluates every used entry: final colour into `a` (4 per entry, alpha 1),
// or ambient + diffuse into `a` and specular into `sp`. Calls visit(e) for
// each evaluated entry index, per code row, on the thread that evaluated it
// (rows are disjoint).
template <class Visit>
void build_exact(const ShadeSetup& s, const TableMap& m, EntryKind kind, float* a, float* sp,
                 bool gloss_map, int threads, Visit&& visit) {
    const int cells = 1 << m.bits;
    std::vector<LitLight> lights = lit_lights(s);
    if (gloss_map)  // a gloss map scales the specular sum per texel: evaluate every power
        for (LitLight& l : lights)
            l.negligible = 0;
    const ShadeScene& sc = s.scene;
    const bool specular = sc.ks > 0;
    const double one[3] = {1, 1, 1}, zero[3] = {0, 0, 0};
    // Rows in small chunks (the used pairs cluster around a few latitudes);
    // a few thousand evaluations are not worth a thread.
    const std::size_t evaluations = m.used_count * std::max<std::size_t>(lights.size(), 1);
    parallel_rows(
        cells, static_cast<int>(kGrainPixels / 8), evaluations < 4096 ? 1 : threads,
        [&](int r0, int r1) {
            for (int row = r0; row < r1; ++row)
                for (int w = 0; w < cells / 64; ++w) {
                    const std::size_t word =
                        (static_cast<std::size_t>(row) * static_cast<std::size_t>(cells)) / 64 +
                        static_cast<std::size_t>(w);
                    std::uint64_t bitsleft = m.used[word];
                    while (bitsleft) {
                        const int bit = __builtin_ctzll(bitsleft);
                        bitsleft &= bitsleft - 1;
                        const std::size_t e = word * 64 + static_cast<std::size_t>(bit);
                        const auto cb =
                            static_cast<std::size_t>(e & static_cast<std::size_t>(cells - 1));
                        const auto ca = static_cast<std::size_t>(row);
                        const V n = ref::normal_of(m.sa[ca], m.ca[ca], m.sb[cb], m.cb[cb]);
                        double c[3] = {sc.ambient.x * one[0], sc.ambient.y * one[1],
                                       sc.ambient.z * one[2]};
                        double cs[3] = {0, 0, 0};
                        for (const LitLight& l : lights) {
                            double diff, spec;
                            ref::terms(l.fl, n, specular, sc.shininess, diff, spec, l.negligible);
                            if (kind == EntryKind::final_colour) {
                                ref::accumulate(*l.light, sc.kd, sc.ks, one, 1.0, diff, spec, c);
                            } else {
                                ref::accumulate(*l.light, sc.kd, sc.ks, one, 0.0, diff, spec, c);
                                ref::accumulate(*l.light, sc.kd, sc.ks, zero, 1.0, diff, spec, cs);
                            }
                        }
                        float* pa = a + 4 * e;
                        pa[0] = finite_or_zero(c[0]), pa[1] = finite_or_zero(c[1]);
                        pa[2] = finite_or_zero(c[2]), pa[3] = 1.0f;
                        if (kind == EntryKind::split) {
                            float* ps = sp + 4 * e;
                            ps[0] = finite_or_zero(cs[0]), ps[1] = finite_or_zero(cs[1]);
                            ps[2] = finite_or_zero(cs[2]), ps[3] = 0.0f;
                        }
                        visit(e);
                    }
                }
        });
}

// Code-pair index of output pixel x in row y.
template <class Idx>
struct Codes {
    const Idx* idx;
    const TableMap& m;
    int width;
    const Idx* row(int y) const {
        return m.direct ? idx + static_cast<std::size_t>(y) * static_cast<std::size_t>(width)
                        : nullptr;
    }
    std::size_t texel(int x, int y) const {
        return m.direct ? static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                              static_cast<std::size_t>(x)
                        : static_cast<std::size_t>(m.ty[static_cast<std::size_t>(y)]) *
                                  static_cast<std::size_t>(m.map_w) +
                              static_cast<std::size_t>(m.tx[static_cast<std::size_t>(x)]);
    }
};

#if defined(__SSE2__)
// Float RGB: 4 entries (r g b 1) -> 3 full 16-byte stores, streamed past the
// caches when `stream` (an output far larger than them), else plain.
template <class Idx>
void lookup_rgb_f32(const Idx* in, const float* table, float* o, int w, bool stream) {
    int x = 0;
    const bool aligned = (reinterpret_cast<std::uintptr_t>(o) & 15) == 0;
    for (; x + 4 <= w; x += 4) {
        const __m128 e0 = _mm_loadu_ps(table + 4 * std::size_t{in[x]});
        const __m128 e1 = _mm_loadu_ps(table + 4 * std::size_t{in[x + 1]});
        const __m128 e2 = _mm_loadu_ps(table + 4 * std::size_t{in[x + 2]});
        const __m128 e3 = _mm_loadu_ps(table + 4 * std::size_t{in[x + 3]});
        const __m128 t0 = _mm_shuffle_ps(e0, e1, _MM_SHUFFLE(0, 0, 2, 2));  // b0 b0 r1 r1
        const __m128 v0 = _mm_shuffle_ps(e0, t0, _MM_SHUFFLE(2, 0, 1, 0));  // r0 g0 b0 r1
        const __m128 v1 = _mm_shuffle_ps(e1, e2, _MM_SHUFFLE(1, 0, 2, 1));  // g1 b1 r2 g2
        const __m128 t2 = _mm_shuffle_ps(e2, e3, _MM_SHUFFLE(0, 0, 2, 2));  // b2 b2 r3 r3
        const __m128 v2 = _mm_shuffle_ps(t2, e3, _MM_SHUFFLE(2, 1, 2, 0));  // b2 r3 g3 b3
        float* p = o + 3 * static_cast<std::size_t>(x);
        if (stream && aligned) {
            _mm_stream_ps(p, v0), _mm_stream_ps(p + 4, v1), _mm_stream_ps(p + 8, v2);
        } else {
            _mm_storeu_ps(p, v0), _mm_storeu_ps(p + 4, v1), _mm_storeu_ps(p + 8, v2);
        }
    }
    for (; x < w; ++x)
        std::memcpy(o + 3 * static_cast<std::size_t>(x), table + 4 * std::size_t{in[x]},
                    3 * sizeof(float));
}
#endif

// Pixels straight from a table of 4-sample entries (float, u8 or u16).
template <class S, class Idx>
void lookup_rows(const Codes<Idx>& codes, const S* table, S* out, int w, int channels, int y0,
                 int y1, bool stream = false) {
    constexpr std::size_t entry = 4 * sizeof(S);
#if defined(__SSE2__)
    if constexpr (std::is_same_v<S, float>) {
        if (channels == 3 && codes.m.direct) {
            for (int y = y0; y < y1; ++y)
                lookup_rgb_f32(codes.row(y), table,
                               out + static_cast<std::size_t>(y) * static_cast<std::size_t>(w) * 3,
                               w, stream);
            if (stream) _mm_sfence();  // streamed stores visible before the join
            return;
        }
    }
#endif
    (void)stream;
    for (int y = y0; y < y1; ++y) {
        S* o = out + static_cast<std::size_t>(y) * static_cast<std::size_t>(w) *
                         static_cast<std::size_t>(channels);
        const Idx* in = codes.row(y);
        auto code = [&](int x) -> std::size_t { return in ? in[x] : codes.idx[codes.texel(x, y)]; };
        if (channels == 4) {
            for (int x = 0; x < w; ++x)
                std::memcpy(o + 4 * static_cast<std::size_t>(x), table + 4 * code(x), entry);
        } else {
            if (in) {
                for (int x = 0; x + 1 < w; ++x)  // 16 bytes; the next pixel overwrites the 4th
                    std::memcpy(o + 3 * static_cast<std::size_t>(x), table + 4 * std::size_t{in[x]},
                                entry);
            } else {
                for (int x = 0; x + 1 < w; ++x)
                    std::memcpy(o + 3 * static_cast<std::size_t>(x), table + 4 * code(x), entry);
            }
            std::memcpy(o + 3 * static_cast<std::size_t>(w - 1), table + 4 * code(w - 1),
                        3 * sizeof(S));
        }
    }
}

// Albedo and gloss multiply the table's terms per texel.
template <class Idx, bool Albedo, bool Gloss>
void split_rows(const Codes<Idx>& codes, const MapData& aux, const float* ta, const float* ts,
                float* out, int w, int channels, int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
        float* o = out + static_cast<std::size_t>(y) * static_cast<std::size_t>(w) *
                             static_cast<std::size_t>(channels);
        for (int x = 0; x < w; ++x) {
            const std::size_t t = codes.texel(x, y);
            const std::size_t e = 4 * std::size_t{codes.idx[t]};
            const float g = Gloss ? aux.gloss[t] : 1.0f;
            const float al[3] = {Albedo ? aux.albedo_r[t] : 1.0f, Albedo ? aux.albedo_g[t] : 1.0f,
                                 Albedo ? aux.albedo_b[t] : 1.0f};
            float* p = o + static_cast<std::size_t>(x) * static_cast<std::size_t>(channels);
            for (int k = 0; k < 3; ++k) {
                const float v = al[k] * ta[e + static_cast<std::size_t>(k)] +
                                g * ts[e + static_cast<std::size_t>(k)];
                p[k] = v <= FLT_MAX ? v : 0.0f;
            }
            if (channels == 4) p[3] = 1.0f;
        }
    }
}

// --- the interpolated table -------------------------------------------------

struct Grid {
    int axis = 0, nodes_b = 0, stride = 0;
    std::vector<float> v;  // per node: specular r, g, b, then signed L'.N per lit light
};

Grid build_grid(const ShadeSetup& s, const TableMap& m, const std::vector<LitLight>& lights,
                bool gloss_map, int threads) {
    Grid g;
    g.axis = m.axis;
    g.nodes_b = m.axis + 1;
    g.stride = 3 + static_cast<int>(lights.size());
    const int nodes = m.axis + 1;
    g.v.resize(static_cast<std::size_t>(nodes) * static_cast<std::size_t>(nodes) *
               static_cast<std::size_t>(g.stride));
    std::vector<double> sa(static_cast<std::size_t>(nodes)), ca(sa), sb(sa), cb(sa);
    for (int i = 0; i < nodes; ++i) {
        const double a = -kPi / 2 + i * m.ha, b = m.b0 + i * m.hb;
        const auto k = static_cast<std::size_t>(i);
        sa[k] = std::sin(a), ca[k] = std::cos(a), sb[k] = std::sin(b), cb[k] = std::cos(b);
    }
    const ShadeScene& sc = s.scene;
    const bool specular = sc.ks > 0;
    const double zero[3] = {0, 0, 0};
    parallel_rows(nodes, nodes, threads, [&](int r0, int r1) {
        for (int i = r0; i < r1; ++i)
            for (int j = 0; j < nodes; ++j) {
                const auto ii = static_cast<std::size_t>(i), jj = static_cast<std::size_t>(j);
                const V n = ref::normal_of(sa[ii], ca[ii], sb[jj], cb[jj]);
                float* node = g.v.data() + (ii * static_cast<std::size_t>(nodes) + jj) *
                                               static_cast<std::size_t>(g.stride);
                double cs[3] = {0, 0, 0};
                for (std::size_t l = 0; l < lights.size(); ++l) {
                    double diff, spec;
                    ref::terms(lights[l].fl, n, specular, sc.shininess, diff, spec,
                               gloss_map ? 0.0 : lights[l].negligible);
                    ref::accumulate(*lights[l].light, sc.kd, sc.ks, zero, 1.0, diff, spec, cs);
                    node[3 + l] = finite_or_zero(ref::dot(lights[l].fl.Lt, n));
                }
                node[0] = finite_or_zero(cs[0]), node[1] = finite_or_zero(cs[1]);
                node[2] = finite_or_zero(cs[2]);
            }
    });
    return g;
}

void interpolated_rows(const ShadeSetup& s, const TableMap& m, const MapData& aux, const Grid& g,
                       const std::vector<LitLight>& lights, float* out, int w, int channels, int y0,
                       int y1) {
    const ShadeScene& sc = s.scene;
    const float amb[3] = {static_cast<float>(sc.ambient.x), static_cast<float>(sc.ambient.y),
                          static_cast<float>(sc.ambient.z)};
    std::vector<float> wd(3 * lights.size());  // kd * I * C per lit light
    for (std::size_t l = 0; l < lights.size(); ++l) {
        const Light& L = *lights[l].light;
        wd[3 * l] = static_cast<float>(sc.kd * L.intensity * L.color.x);
        wd[3 * l + 1] = static_cast<float>(sc.kd * L.intensity * L.color.y);
        wd[3 * l + 2] = static_cast<float>(sc.kd * L.intensity * L.color.z);
    }
    const bool albedo = !aux.albedo_r.empty(), gloss = !aux.gloss.empty();
    const auto stride = static_cast<std::size_t>(g.stride);
    const std::size_t row_step = static_cast<std::size_t>(g.nodes_b) * stride;
    std::vector<float> v(stride);
    Codes<std::uint16_t> where{nullptr, m, m.map_w};
    for (int y = y0; y < y1; ++y) {
        float* o = out + static_cast<std::size_t>(y) * static_cast<std::size_t>(w) *
                             static_cast<std::size_t>(channels);
        for (int x = 0; x < w; ++x) {
            const std::size_t t = where.texel(x, y);
            const float fa_full = m.ta[t], fb_full = m.tb[t];
            const int ia = std::min(static_cast<int>(fa_full), g.axis - 1);
            const int ib = std::min(static_cast<int>(fb_full), g.axis - 1);
            const float fa = fa_full - static_cast<float>(ia),
                        fb = fb_full - static_cast<float>(ib);
            const float* e00 = g.v.data() + static_cast<std::size_t>(ia) * row_step +
                               static_cast<std::size_t>(ib) * stride;
            const float* e01 = e00 + stride;
            const float* e10 = e00 + row_step;
            const float* e11 = e10 + stride;
            const float w00 = (1 - fa) * (1 - fb), w01 = (1 - fa) * fb, w10 = fa * (1 - fb),
                        w11 = fa * fb;
            for (std::size_t k = 0; k < stride; ++k)
                v[k] = w00 * e00[k] + w01 * e01[k] + w10 * e10[k] + w11 * e11[k];
            float d[3] = {0, 0, 0};
            for (std::size_t l = 0; l < lights.size(); ++l) {
                const float dl = std::max(0.0f, v[3 + l]);
                d[0] += wd[3 * l] * dl, d[1] += wd[3 * l + 1] * dl, d[2] += wd[3 * l + 2] * dl;
            }
            const float gl = gloss ? aux.gloss[t] : 1.0f;
            const float al[3] = {albedo ? aux.albedo_r[t] : 1.0f, albedo ? aux.albedo_g[t] : 1.0f,
                                 albedo ? aux.albedo_b[t] : 1.0f};
            float* p = o + static_cast<std::size_t>(x) * static_cast<std::size_t>(channels);
            for (int k = 0; k < 3; ++k) {
                const float c = al[k] * (amb[k] + d[k]) + gl * v[static_cast<std::size_t>(k)];
                p[k] = c <= FLT_MAX ? c : 0.0f;
            }
            if (channels == 4) p[3] = 1.0f;
        }
    }
}

// --- bounds -----------------------------------------------------------------

// max over theta of |d/dtheta cos^n(theta)|.
double spec_slope(double n) {
    if (n <= 1) return 1.0;
    const double t = std::atan(1.0 / std::sqrt(n - 1));
    return n * std::pow(std::cos(t), n - 1) * std::sin(t);
}

int choose_axis(const ShadeScene& s, const std::vector<Vec3>& dirs, bool periodic) {
    for (int axis = 256; axis < 2048; axis *= 2)
        if (table_bound_levels(s, dirs, axis, periodic) <= 0.1) return axis;
    return 2048;
}

std::string bits_text(PolarBits b) {
    return std::string(to_string(b)) + (b == PolarBits::f32 ? "" : "-bit");
}

}  // namespace

double table_bound_levels(const ShadeScene& s, const std::vector<Vec3>& dirs, int axis,
                          bool periodic_b) {
    const double ha = kPi / axis, hb = (periodic_b ? 2 * kPi : kPi) / axis;
    const double h2 = (ha * ha + hb * hb) / 8;  // bilinear: (ha^2 |f_aa| + hb^2 |f_bb|) / 8
    const double n = s.shininess;
    // |second derivative| of cos^n along a grid line: <= n (n >= 2); below 2
    // the curvature is unbounded at the horizon and the cell's own size bounds it.
    const double spec = s.ks > 0 ? (n >= 2 ? n * h2 : std::pow(std::max(ha, hb), n) + n * h2) : 0;
    return 255.0 * lit_weight(s, dirs) * (s.kd * h2 + s.ks * spec) + 1e-4;  // + float rounding
}

double storage_bound_levels(const ShadeScene& s, const std::vector<Vec3>& dirs, int bits) {
    // Rounding to the nearest code: |da| <= step/2, |db| <= step (b over the
    // full circle), so the normal moves at most step/2 * sqrt(5) (+ the
    // conversion's atan2, ~3e-7 rad).
    const double step = kPi / std::ldexp(1.0, bits);
    const double delta = step / 2 * std::sqrt(5.0) + 1e-6;
    const double spec = s.ks > 0 ? std::min(1.0, spec_slope(s.shininess) * delta) : 0;
    return 255.0 * lit_weight(s, dirs) * (s.kd * std::min(1.0, delta) + s.ks * spec);
}

Status table_plan(const ShadeInputs& in, const ShadeScene& s, const ShadeOptions& o, ShadePlan& p) {
    std::string why;
    if (s.geometry != Geometry::plane)
        why = std::string(to_string(s.geometry)) + " geometry: the frame varies per pixel";
    else if (s.light_type == LightType::point)
        why = "point lights: L varies per pixel";
    else if (s.projection == Projection::perspective)
        why = "perspective: V varies per pixel";
    if (!why.empty())
        return Status::error(ErrorCode::usage, "ShadeOptions::method", "",
                             "polar-table needs plane geometry, directional lights and an "
                             "orthographic view (" +
                                 why + "); use tbn or auto");
    if (!in.polar && o.table_bits != PolarBits::b8 && o.table_bits != PolarBits::b10)
        return Status::error(ErrorCode::usage, "ShadeOptions::table_bits", "", "must be 8 or 10");
    if (o.table_axis != 0 && (o.table_axis < 16 || o.table_axis > 4096))
        return Status::error(ErrorCode::usage, "ShadeOptions::table_axis", "",
                             "must be 0 or in [16, 4096]");
    const std::vector<Vec3> dirs = unit_dirs(s);
    p.polar_bits = in.polar ? in.polar->layout.bits : o.table_bits;
    const bool exact = p.polar_bits == PolarBits::b8 || p.polar_bits == PolarBits::b10;
    p.table_interpolated = !exact;
    if (exact) {
        p.table_axis = p.polar_bits == PolarBits::b8 ? 256 : 1024;
        p.table_bound_levels = 0;
    } else {
        const bool periodic =
            in.polar->layout.bits == PolarBits::f32 || in.polar->layout.b_range == BRange::full;
        p.table_axis = o.table_axis ? o.table_axis : choose_axis(s, dirs, periodic);
        p.table_bound_levels = table_bound_levels(s, dirs, p.table_axis, periodic);
    }
    p.storage_bound_levels =
        in.polar ? 0 : storage_bound_levels(s, dirs, p.polar_bits == PolarBits::b8 ? 8 : 10);
    return {};
}

std::string table_explain(const ShadePlan& p) {
    std::ostringstream s;
    const long long axis = p.table_axis;
    s << "  per image: light directions L and half vectors H; ";
    if (!p.polar_input)
        s << "normal map -> " << bits_text(p.polar_bits)
          << " polar codes (storage error vs reference on the normal map: at most "
          << p.storage_bound_levels << " levels, a Lipschitz bound; 12 B of float normal -> "
          << (p.polar_bits == PolarBits::b8 ? 2 : 4) << " B of code index per texel); ";
    if (!p.table_interpolated) {
        const long long entries = axis * axis;
        s << "lighting table of " << entries << " entries (" << axis << " x " << axis
          << " code pairs of " << bits_text(p.polar_bits) << ", 16 B each: " << entries * 16 / 1024
          << " KiB), only the pairs the map uses evaluated: at most " << entries << " x "
          << p.lights << (p.lights == 1 ? " light" : " lights")
          << (p.specular ? " (diffuse + specular pow)" : " (diffuse)")
          << " in float64 with the reference's arithmetic, threaded; an entry holds the final "
             "colour, or ambient + diffuse and specular sums when albedo or gloss multiply "
             "them\n";
        s << "  per pixel: one table lookup (any number of lights); albedo and gloss, when "
             "given, multiply the table's sums\n";
        s << "  error vs reference on the same polar map: float rounding\n";
    } else {
        const long long nodes = (axis + 1) * (axis + 1);
        s << "bilinear lighting table of " << nodes << " nodes (" << axis + 1
          << " per angle, for the " << bits_text(p.polar_bits) << " map; " << 3 + p.lights
          << " floats each: " << nodes * 4 * (3 + p.lights) / 1024 / 1024 << " MiB): " << nodes
          << " x " << p.lights << (p.lights == 1 ? " light" : " lights")
          << " in float64 with the reference's arithmetic, threaded: specular sum per channel "
             "and signed L'.N per light\n";
        s << "  per pixel: 4 table lookups and a bilinear blend; the diffuse clamp after "
             "interpolation\n";
        s << "  error vs reference on the same map: at most " << p.table_bound_levels
          << " levels (bilinear bound from the grid step and the shininess)\n";
    }
    return s.str();
}

Result<std::shared_ptr<const TableMap>> table_prepare(const ShadeInputs& in, const ShadeSetup& s,
                                                      const ShadeOptions& o) {
    auto m = std::make_shared<TableMap>();
    const ShadePlan& p = s.plan;
    PolarMap converted;
    const PolarMap* pm = in.polar;
    if (!pm) {
        PolarOptions po;
        po.bits = p.polar_bits;
        po.exec = o.exec;
        if (Status st = normals_to_polar(in.normals->view(), po, converted, nullptr); !st)
            return st;
        pm = &converted;
    }
    m->layout = pm->layout;
    m->map_w = pm->angles.width();
    const int w = pm->angles.width(), h = pm->angles.height();
    const std::size_t texels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    m->direct = p.width == w && p.height == h && s.scene.tile_u == 1 && s.scene.tile_v == 1;
    if (!m->direct) {  // the plane's texel is separable: column from x, row from y
        m->tx.resize(static_cast<std::size_t>(p.width));
        m->ty.resize(static_cast<std::size_t>(p.height));
        for (int x = 0; x < p.width; ++x)
            m->tx[static_cast<std::size_t>(x)] = surface_at(s, x, 0).texel % w;
        for (int y = 0; y < p.height; ++y)
            m->ty[static_cast<std::size_t>(y)] = surface_at(s, 0, y).texel / w;
    }
    const ConstImageView v = pm->angles.view();
    const int threads = resolve_threads(o.exec.threads);
    if (!p.table_interpolated) {
        m->bits = pm->layout.code_bits();
        const int bits = m->bits;
        const float top = static_cast<float>((1 << bits) - 1);
        const std::size_t words = (std::size_t{1} << (2 * bits)) / 64;
        m->used.assign(words, 0);
        if (bits <= 8)
            m->idx16.resize(texels);
        else
            m->idx32.resize(texels);
        std::mutex merge;
        parallel_rows(h, w, threads, [&](int y0, int y1) {
            std::vector<std::uint64_t> used(words, 0);
            for (int y = y0; y < y1; ++y) {
                const float* c = v.row(y);
                const std::size_t o0 = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
                for (int x = 0; x < w; ++x) {
                    // Codes are validated in range; NaN or stray values clamp.
                    const float fa = c[2 * x] >= 0 ? std::min(c[2 * x], top) : 0.0f;
                    const float fb = c[2 * x + 1] >= 0 ? std::min(c[2 * x + 1], top) : 0.0f;
                    const std::uint32_t e =
                        (static_cast<std::uint32_t>(fa) << bits) | static_cast<std::uint32_t>(fb);
                    used[e >> 6] |= std::uint64_t{1} << (e & 63);
                    if (bits <= 8)
                        m->idx16[o0 + static_cast<std::size_t>(x)] = static_cast<std::uint16_t>(e);
                    else
                        m->idx32[o0 + static_cast<std::size_t>(x)] = e;
                }
            }
            const std::lock_guard<std::mutex> lock(merge);
            for (std::size_t i = 0; i < words; ++i)
                m->used[i] |= used[i];
        });
        for (const std::uint64_t word : m->used)
            m->used_count += static_cast<std::size_t>(__builtin_popcountll(word));
        code_trig(*m, 1 << bits);
    } else {
        m->interpolated = true;
        m->axis = p.table_axis;
        m->periodic_b = pm->layout.bits == PolarBits::f32 || pm->layout.b_range == BRange::full;
        m->ha = kPi / m->axis;
        m->hb = (m->periodic_b ? 2 * kPi : kPi) / m->axis;
        m->b0 = m->periodic_b ? -kPi : -kPi / 2;
        m->ta.resize(texels);
        m->tb.resize(texels);
        const double axis = m->axis;
        parallel_rows(h, w, threads, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const float* c = v.row(y);
                for (int x = 0; x < w; ++x) {
                    double a, b;
                    decode_polar_angles(pm->layout, c[2 * x], c[2 * x + 1], a, b);
                    // Float maps may hold |a| > pi/2: the same normal as (pi - a, b + pi).
                    if (a > kPi / 2) a = kPi - a, b += kPi;
                    if (a < -kPi / 2) a = -kPi - a, b += kPi;
                    double ta = std::clamp((a + kPi / 2) / m->ha, 0.0, axis);
                    double tb = (b - m->b0) / m->hb;
                    if (m->periodic_b) {
                        tb -= std::floor(tb / axis) * axis;
                        if (!(tb < axis)) tb = 0;  // rounding to the period (and NaN)
                    }
                    tb = std::clamp(tb, 0.0, axis);
                    if (!(ta >= 0)) ta = axis / 2;  // NaN: the flat normal's row
                    const std::size_t i =
                        static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                        static_cast<std::size_t>(x);
                    m->ta[i] = static_cast<float>(ta);
                    m->tb[i] = static_cast<float>(tb);
                }
            }
        });
    }
    return std::shared_ptr<const TableMap>(std::move(m));
}

bool table_display_direct(const ShadePlan& p, const MapData& aux) noexcept {
    return p.method == ShadeMethod::polar_table && !p.table_interpolated && aux.albedo_r.empty() &&
           aux.gloss.empty();
}

Status table_render(const ShadeSetup& s, const MapData& aux, const TableMap& m,
                    const ShadeOptions& o, Image& out) {
    const ShadePlan& p = s.plan;
    const int channels = s.scene.transparent_background ? 4 : 3;
    if (out.width() != p.width || out.height() != p.height || out.channels() != channels)
        out = Image::uninitialized(p.width, p.height, channels);  // else reuse
    const int threads = resolve_threads(o.exec.threads);
    float* dst = out.data();
    const int w = p.width;
    if (m.interpolated) {
        const std::vector<LitLight> lights = lit_lights(s);
        const Grid g = build_grid(s, m, lights, !aux.gloss.empty(), threads);
        parallel_rows(p.height, w, threads, [&](int y0, int y1) {
            interpolated_rows(s, m, aux, g, lights, dst, w, channels, y0, y1);
        });
        return {};
    }
    const std::size_t entries = std::size_t{1} << (2 * m.bits);
    const bool split = !aux.albedo_r.empty() || !aux.gloss.empty();
    // Default-initialized: only the used entries are written, and read.
    std::vector<float, ImageAllocator<float>> ta(4 * entries), ts(split ? 4 * entries : 0);
    build_exact(s, m, split ? EntryKind::split : EntryKind::final_colour, ta.data(), ts.data(),
                !aux.gloss.empty(), threads, [](std::size_t) {});
    // An output far beyond the caches is streamed to memory (no read for
    // ownership of each line): measured 1.0x memcpy at 4096^2 against 0.5x
    // with plain stores.
    const bool stream = out.sample_count() * sizeof(float) >= (std::size_t{8} << 20);
    auto run = [&](const auto& codes) {
        using Idx = std::remove_cv_t<std::remove_pointer_t<decltype(codes.idx)>>;
        parallel_rows(p.height, w, threads, [&](int y0, int y1) {
            if (!split)
                lookup_rows<float, Idx>(codes, ta.data(), dst, w, channels, y0, y1, stream);
            else if (aux.gloss.empty())
                split_rows<Idx, true, false>(codes, aux, ta.data(), ts.data(), dst, w, channels, y0,
                                             y1);
            else if (aux.albedo_r.empty())
                split_rows<Idx, false, true>(codes, aux, ta.data(), ts.data(), dst, w, channels, y0,
                                             y1);
            else
                split_rows<Idx, true, true>(codes, aux, ta.data(), ts.data(), dst, w, channels, y0,
                                            y1);
        });
    };
    if (m.bits <= 8)
        run(Codes<std::uint16_t>{m.idx16.data(), m, w});
    else
        run(Codes<std::uint32_t>{m.idx32.data(), m, w});
    return {};
}

Status table_render_display(const ShadeSetup& s, const TableMap& m, const ShadeOptions& o,
                            const ColorConfig& color, const std::string& colorspace, PixelType type,
                            PixelBuffer& out) {
    const ShadePlan& p = s.plan;
    const int channels = s.scene.transparent_background ? 4 : 3;
    const int threads = resolve_threads(o.exec.threads);
    const std::size_t entries = std::size_t{1} << (2 * m.bits);
    std::vector<float, ImageAllocator<float>> linear(4 * entries);
    build_exact(s, m, EntryKind::final_colour, linear.data(), nullptr, false, threads,
                [](std::size_t) {});
    // The used entries, packed as an image of `channels` samples (as the
    // float path's image is), converted once each.
    std::vector<std::uint32_t> list;
    for (std::size_t word = 0; word < m.used.size(); ++word)
        for (std::uint64_t b = m.used[word]; b; b &= b - 1)
            list.push_back(static_cast<std::uint32_t>(
                word * 64 + static_cast<std::size_t>(__builtin_ctzll(b))));
    const int cols = 1024;
    const int rows = static_cast<int>((list.size() + cols - 1) / cols);
    Image packed(cols, std::max(rows, 1), channels);
    for (std::size_t i = 0; i < list.size(); ++i)
        for (int k = 0; k < channels; ++k)
            packed.data()[i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(k)] =
                linear[4 * std::size_t{list[i]} + static_cast<std::size_t>(k)];
    // Converted in row chunks on the threads (OCIO's CPU processor is
    // per-pixel: the same bytes for any chunking, see the unit test).
    const std::size_t sample_bytes = type == PixelType::u8 ? 1 : 2;
    std::vector<std::byte> conv((list.size() + static_cast<std::size_t>(cols)) *
                                static_cast<std::size_t>(channels) * sample_bytes);
    std::mutex failed_mutex;
    Status failed;
    // One slice per thread: each conversion builds its own OCIO processor.
    const int slices = std::min(threads, packed.height());
    parallel_rows(slices, static_cast<int>(kGrainPixels), slices, [&](int s0, int s1) {
        const int y0 = s0 * packed.height() / slices, y1 = s1 * packed.height() / slices;
        const ConstImageView all = packed.view();
        const ConstImageView part(all.row(y0), cols, y1 - y0, channels, all.row_stride);
        PixelBuffer chunk;
        if (Status st =
                color.convert_to_buffer(part, color.scene_linear(), colorspace, type, chunk);
            !st) {
            const std::lock_guard<std::mutex> lock(failed_mutex);
            failed = st;
            return;
        }
        const std::size_t begin = static_cast<std::size_t>(y0) * chunk.row_bytes();
        const std::size_t bytes = std::min(chunk.size_bytes(), conv.size() - begin);
        std::memcpy(conv.data() + begin, chunk.bytes(), bytes);
    });
    if (!failed) return failed;
    out.reset(type, p.width, p.height, channels);
    auto finish = [&](auto sample) {
        using S = decltype(sample);
        // Default-initialized: only the used entries are written, and read.
        std::vector<S, ImageAllocator<S>> table(4 * entries);
        const S* c = reinterpret_cast<const S*>(conv.data());
        for (std::size_t i = 0; i < list.size(); ++i) {
            S* e = table.data() + 4 * std::size_t{list[i]};
            e[3] = 0;  // RGB: read with the entry, overwritten by the next pixel
            for (int k = 0; k < channels; ++k)
                e[k] = c[i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(k)];
        }
        S* dst = reinterpret_cast<S*>(out.bytes());
        auto run = [&](const auto& codes) {
            using Idx = std::remove_cv_t<std::remove_pointer_t<decltype(codes.idx)>>;
            parallel_rows(p.height, p.width, threads, [&](int y0, int y1) {
                lookup_rows<S, Idx>(codes, table.data(), dst, p.width, channels, y0, y1);
            });
        };
        if (m.bits <= 8)
            run(Codes<std::uint16_t>{m.idx16.data(), m, p.width});
        else
            run(Codes<std::uint32_t>{m.idx32.data(), m, p.width});
    };
    if (type == PixelType::u8)
        finish(std::uint8_t{});
    else
        finish(std::uint16_t{});
    return {};
}

}  // namespace bumpkit::detail
