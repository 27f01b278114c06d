// Shading: the fast methods (tbn, polar, polar-lut).
//
// Fused: 8 pixels at a time go through every stage in registers (v8::F, see
// vec8.hpp), and the interleaved RGB is written straight from them:
//   1. fetch the texels (normals, angles or Turns; direct loads when texel =
//      pixel, else through the geometry buffer's index)
//   2. per light: the diffuse and specular bases, computed only as the plan
//      says (identity frame: no transform; constant L and H: per image)
//   3. the specular power by repeated squaring (integer n, unrolled over the
//      loop-invariant exponent) or pow
//   4. compose with albedo, gloss, ambient, background, the no-NaN guard
// The polar method takes its sines and cosines from v8::sincos (sincos.hpp),
// polar-lut from the SinCosTable.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "bumpkit/polar_transform.hpp"
#include "parallel.hpp"
#include "shade_internal.hpp"
#include "simd.hpp"
#include "sincos.hpp"
#include "vec8.hpp"

namespace bumpkit::detail {
namespace {

struct LightConst {
    float lx = 0, ly = 0, lz = 1;  // unit L (directional), or position (point)
    float hx = 0, hy = 0, hz = 1;  // unit H (directional + ortho)
    float sin_al = 0, cos_al = 1, sin_ah = 0, cos_ah = 1;
    float bl = 0, bh = 0;  // longitudes in radians
    Turn turn_bl = 0, turn_bh = 0;
    float r = 1, g = 1, b = 1;  // intensity * colour
    bool h_degenerate = false;  // L = -V: no half vector; H' = +Z (the geometric normal) per pixel
    // The same, broadcast to 8 lanes once (the kernels read them per group).
    v8::F vlx, vly, vlz, vhx, vhy, vhz, vsin_al, vcos_al, vsin_ah, vcos_ah, vbl, vbh, vr, vg, vb;
    v8::F vsin_bl, vcos_bl, vsin_bh, vcos_bh;  // set by light_constants
    v8::U vturn_bl, vturn_bh;
    void broadcast() {
        vlx = v8::splat(lx), vly = v8::splat(ly), vlz = v8::splat(lz);
        vhx = v8::splat(hx), vhy = v8::splat(hy), vhz = v8::splat(hz);
        vsin_al = v8::splat(sin_al), vcos_al = v8::splat(cos_al);
        vsin_ah = v8::splat(sin_ah), vcos_ah = v8::splat(cos_ah);
        vbl = v8::splat(bl), vbh = v8::splat(bh);
        vr = v8::splat(r), vg = v8::splat(g), vb = v8::splat(b);
        vturn_bl = v8::splatu(turn_bl), vturn_bh = v8::splatu(turn_bh);
    }
};

struct Ctx {
    const ShadeSetup* s = nullptr;
    const MapData* map = nullptr;
    const GeometryBuffer* geo = nullptr;
    const float* sin_t = nullptr;
    const float* cos_t = nullptr;
    int log2_table = 0;
    ImageView out;
    std::vector<LightConst> lights;
    float vx = 0, vy = 0, vz = 1;  // unit V (ortho) or camera position (perspective)
    float kd = 1, ks = 0, n = 1;
    int n_int = 0;  // > 0: integer shininess, repeated squaring
    float amb_r = 0, amb_g = 0, amb_b = 0;
    float bg_r = 0, bg_g = 0, bg_b = 0;
    // Broadcast copies for the kernels.
    v8::F vvx, vvy, vvz, vkd, vks, vamb_r, vamb_g, vamb_b, vbg_r, vbg_g, vbg_b;
    void broadcast() {
        vvx = v8::splat(vx), vvy = v8::splat(vy), vvz = v8::splat(vz);
        vkd = v8::splat(kd), vks = v8::splat(ks);
        vamb_r = v8::splat(amb_r), vamb_g = v8::splat(amb_g), vamb_b = v8::splat(amb_b);
        vbg_r = v8::splat(bg_r), vbg_g = v8::splat(bg_g), vbg_b = v8::splat(bg_b);
        for (LightConst& l : lights)
            l.broadcast();
    }
    bool transparent = false, specular = true, per_pixel_l = false, per_pixel_v = false,
         identity = true;
    ShadeMethod method = ShadeMethod::tbn;
    bool linear = true;
    // polar, constant case: cos(bV - bN) by the difference identity from
    // sin/cos bN (one sincos per pixel for every term) rather than a cos per
    // term: when there are two or more terms (specular, or lights).
    bool polar_expand = false;
    bool stream = false;  // non-temporal output stores (large outputs)
    bool avx2 = false;
};

// --- one group of 8 pixels ---------------------------------------------------
//
// Everything below works on v8::F (8 floats, one ymm register in the AVX2
// build, two xmm registers in the baseline build): a pixel's whole
// computation, from the texel fetch to the interleaved store, stays in
// registers. Tails (the last pixels of a row when the width is not a
// multiple of 8) go through the same code with padded copies, so every pixel
// gets the same arithmetic wherever it lies.

using v8::F;
using v8::I;
using v8::kLanes;
using v8::U;

// p[0..n) into the lanes, `fill` in the rest.
BUMPKIT_INLINE F load_n(const float* p, int n, float fill) {
    if (n == kLanes) return v8::load(p);
    F r = v8::splat(fill);
    for (int i = 0; i < n; ++i)
        r[i] = p[i];
    return r;
}
BUMPKIT_INLINE I load_n(const std::int32_t* p, int n, std::int32_t fill) {
    if (n == kLanes) return v8::loadi(p);
    I r = v8::splati(fill);
    for (int i = 0; i < n; ++i)
        r[i] = p[i];
    return r;
}
BUMPKIT_INLINE U load_n(const Turn* p, int n) {
    if (n == kLanes) return v8::loadu(p);
    U r = v8::splatu(0);
    for (int i = 0; i < n; ++i)
        r[i] = p[i];
    return r;
}

BUMPKIT_INLINE F dot3(F ax, F ay, F az, F bx, F by, F bz) {
    return ax * bx + ay * by + az * bz;
}

// The texels of a group: direct (texel = pixel, plain loads) or through the
// geometry buffer's index (background texels read texel 0).
struct Texels {
    std::size_t base = 0;  // direct: first texel
    I index;               // indirect: texel per lane, >= 0
    int n = kLanes;
};
template <bool Direct>
BUMPKIT_INLINE F fetch(const float* data, const Texels& t, float fill) {
    if constexpr (Direct)
        return load_n(data + t.base, t.n, fill);
    else
        return v8::gather(data, t.index);
}
template <bool Direct>
BUMPKIT_INLINE U fetch(const Turn* data, const Texels& t) {
    if constexpr (Direct) {
        return load_n(data + t.base, t.n);
    } else {
        U r;
        for (int i = 0; i < kLanes; ++i)
            r[i] = data[t.index[i]];
        return r;
    }
}

// Interleaved RGB texels (a map read in place) into planes.
template <bool Direct>
BUMPKIT_INLINE void fetch_rgb(const float* data, const Texels& t, F& x, F& y, F& z) {
    if constexpr (Direct) {
        const float* p = data + 3 * t.base;
        float tmp[3 * kLanes];
        if (t.n < kLanes) {
            for (int i = 0; i < kLanes; ++i)
                tmp[3 * i] = 0.0f, tmp[3 * i + 1] = 0.0f, tmp[3 * i + 2] = 1.0f;
            std::memcpy(tmp, p, sizeof(float) * 3 * static_cast<std::size_t>(t.n));
            p = tmp;
        }
        v8::load_rgb(p, x, y, z);
    } else {
        const I i3 = t.index * 3;
        x = v8::gather(data, i3);
        y = v8::gather(data + 1, i3);
        z = v8::gather(data + 2, i3);
    }
}

// Interleaved (a, b) pairs (a float polar map read in place) into planes.
template <bool Direct>
BUMPKIT_INLINE void fetch_pairs(const float* data, const Texels& t, F& a, F& b) {
    if constexpr (Direct) {
        const float* p = data + 2 * t.base;
        float tmp[2 * kLanes] = {};
        if (t.n < kLanes) {
            std::memcpy(tmp, p, sizeof(float) * 2 * static_cast<std::size_t>(t.n));
            p = tmp;
        }
        v8::load_pairs(p, a, b);
    } else {
        const I i2 = t.index * 2;
        a = v8::gather(data, i2);
        b = v8::gather(data + 1, i2);
    }
}

// Per-pixel geometry of a group: the frame's sines and cosines (identity:
// 0, 1), the geometric normal, the world position and the view vector.
struct Frame {
    F sa, ca, sb, cb;
    F ngx, ngy, ngz;
    F px, py, pz;
    F vx, vy, vz;
};

// World L and H (unit) of a light for a group, and the geometric gate
// (L . Ng > 0). H only when the plan has specular.
struct WorldLH {
    F lx, ly, lz, hx, hy, hz;
    I gate;
};
BUMPKIT_INLINE WorldLH world_lh(const Ctx& c, const LightConst& l, const Frame& f) {
    WorldLH w;
    if (c.per_pixel_l) {
        F lx = l.vlx - f.px, ly = l.vly - f.py, lz = l.vlz - f.pz;
        const F len2 = dot3(lx, ly, lz, lx, ly, lz);
        const F inv = v8::select(len2 > 1e-30f, 1.0f / v8::sqrt(len2), F{});
        w.lx = lx * inv, w.ly = ly * inv, w.lz = lz * inv;
    } else {
        w.lx = l.vlx, w.ly = l.vly, w.lz = l.vlz;
    }
    if (c.specular) {
        if (c.per_pixel_l || c.per_pixel_v) {
            const F hx = w.lx + f.vx, hy = w.ly + f.vy, hz = w.lz + f.vz;
            const F h2 = dot3(hx, hy, hz, hx, hy, hz);
            const I ok = h2 > 1e-12f;
            const F hinv = 1.0f / v8::sqrt(v8::select(ok, h2, v8::splat(1.0f)));
            // L = -V: no half vector; the geometric normal (+Z in tangent space).
            w.hx = v8::select(ok, hx * hinv, f.ngx);
            w.hy = v8::select(ok, hy * hinv, f.ngy);
            w.hz = v8::select(ok, hz * hinv, f.ngz);
        } else if (l.h_degenerate) {
            w.hx = f.ngx, w.hy = f.ngy, w.hz = f.ngz;
        } else {
            w.hx = l.vhx, w.hy = l.vhy, w.hz = l.vhz;
        }
    }
    w.gate = dot3(w.lx, w.ly, w.lz, f.ngx, f.ngy, f.ngz) > 0.0f;
    return w;
}

// tbn: v into the frame by [T; B; N] v, normalized (as a renderer with
// interpolated frames must), dotted with the unit N'.
BUMPKIT_INLINE F tbn_term(const Frame& f, F vx, F vy, F vz, F nx, F ny, F nz) {
    const F a0 = f.cb * vx - f.sb * vz;
    const F a1 = (-f.sa * f.sb) * vx + f.ca * vy + (-f.sa * f.cb) * vz;
    const F a2 = dot3(f.ngx, f.ngy, f.ngz, vx, vy, vz);
    const F inv = 1.0f / v8::sqrt(v8::maxv(dot3(a0, a1, a2, a0, a1, a2), v8::splat(1e-30f)));
    return v8::max0(dot3(a0, a1, a2, nx, ny, nz) * inv);
}

// polar: eq. 5, v in the frame of the angles (aG, bG), dotted with N' from
// its angles. The vector's polar sines and cosines are its components (sin
// aV = vy, cos aV sin bV = vx, cos aV cos bV = vz: no atan2), and
// sin/cos(bV - bG) expand by the difference identities. No normalization:
// the frame of two angles is orthonormal by construction.
BUMPKIT_INLINE F polar_term(const Frame& f, F vx, F vy, F vz, F nx, F ny, F nz) {
    const F tx = vx * f.cb - vz * f.sb;  // cos aV sin(bV - bG)
    const F vk = vz * f.cb + vx * f.sb;  // cos aV cos(bV - bG)
    const F ty = vy * f.ca - vk * f.sa;
    const F tz = vy * f.sa + vk * f.ca;
    return v8::max0(dot3(tx, ty, tz, nx, ny, nz));
}

// The specular power: repeated squaring for an integer n, pow otherwise.
BUMPKIT_INLINE F power(const Ctx& c, F s) {
    if (c.n_int > 0) {
        F result = v8::splat(1.0f), base = s;
        for (int e = c.n_int; e > 0; e >>= 1) {
            if (e & 1) result *= base;
            if (e > 1) base *= base;
        }
        return result;
    }
    for (int i = 0; i < kLanes; ++i)
        s[i] = std::pow(s[i], c.n);
    return s;
}

// Table sine and cosine of Turns (polar-lut), nearest or linear.
template <bool Linear>
BUMPKIT_INLINE void table_sincos(const Ctx& c, U t, F& s, F& co) {
    const int shift = 32 - c.log2_table;
    if constexpr (Linear) {
        const U i = t >> shift;
        const U frac = t & ((Turn{1} << shift) - 1);
        const F f = v8::to_float(v8::as_i(frac)) * (1.0f / static_cast<float>(Turn{1} << shift));
        const F s0 = v8::gather(c.sin_t, i), s1 = v8::gather(c.sin_t, i + 1u);
        const F c0 = v8::gather(c.cos_t, i), c1 = v8::gather(c.cos_t, i + 1u);
        s = s0 + f * (s1 - s0);
        co = c0 + f * (c1 - c0);
    } else {
        const U i = ((t + (Turn{1} << (shift - 1))) >> shift) & ((1u << c.log2_table) - 1);
        s = v8::gather(c.sin_t, i);
        co = v8::gather(c.cos_t, i);
    }
}
template <bool Linear>
BUMPKIT_INLINE F table_cos(const Ctx& c, U t) {
    F s, co;
    table_sincos<Linear>(c, t, s, co);
    return co;
}

enum class Kind { tbn, polar, lut_nearest, lut_linear };

// Non-temporal output: rows far larger than the caches are written with
// streaming stores (no read for ownership: 12 bytes per pixel of memory
// traffic saved), staged per kStream pixels in L1. Not inlined (GCC does not
// inline an AVX2 function into a default-target one); the head up to a
// 32-byte boundary and the tail are plain stores.
constexpr int kStream = 128;
BUMPKIT_TARGET_AVX2 void stream_floats_avx2(float* __restrict dst, const float* __restrict src,
                                            int n) {
    int i = 0;
    for (; i < n && (reinterpret_cast<std::uintptr_t>(dst + i) & 31) != 0; ++i)
        dst[i] = src[i];
    for (; i + 8 <= n; i += 8)
        _mm256_stream_ps(dst + i, _mm256_loadu_ps(src + i));
    for (; i < n; ++i)
        dst[i] = src[i];
}
void stream_floats_sse(float* __restrict dst, const float* __restrict src, int n) {
    int i = 0;
    for (; i < n && (reinterpret_cast<std::uintptr_t>(dst + i) & 15) != 0; ++i)
        dst[i] = src[i];
    for (; i + 4 <= n; i += 4)
        _mm_stream_ps(dst + i, _mm_loadu_ps(src + i));
    for (; i < n; ++i)
        dst[i] = src[i];
}
BUMPKIT_INLINE void stream_floats(float* dst, const float* src, int n, bool avx2) {
    if (avx2)
        stream_floats_avx2(dst, src, n);
    else
        stream_floats_sse(dst, src, n);
}

// --- a row ------------------------------------------------------------------------

// Direct: texel = pixel (the plane at the map's size). Constant: identity
// frame with per-image L and H (the plane, directional, ortho).
template <Kind K, bool Direct, bool Constant>
BUMPKIT_INLINE void shade_row(const Ctx& c, int y) {
    constexpr bool kLut = K == Kind::lut_nearest || K == Kind::lut_linear;
    constexpr bool kLinear = K == Kind::lut_linear;
    const int w = c.out.width;
    const MapData& m = *c.map;
    const bool has_albedo = !m.albedo_r.empty(), has_gloss = !m.gloss.empty();
    const bool positions = c.per_pixel_l || c.per_pixel_v;
    float* dst = c.out.row(y);
    const int channels = c.out.channels;
    const std::size_t row0 = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    const GeometryBuffer* geo = c.geo;
    const float row_py =
        geo && geo->direct && positions ? geo->row_py[static_cast<std::size_t>(y)] : 0.0f;
    alignas(64) float staged[3 * kStream + 3 * kLanes];  // c.stream: the pixels not yet written
    for (int x0 = 0; x0 < w; x0 += kLanes) {
        const int n = std::min(kLanes, w - x0);
        const std::size_t p0 = row0 + static_cast<std::size_t>(x0);  // first pixel
        Texels t;
        t.n = n;
        t.base = p0;
        I background{};
        if constexpr (!Direct) {
            const I index = load_n(geo->texel.data() + p0, n, -1);
            background = index < 0;
            t.index = index & ~background;
        }
        // The texel's normal data.
        F nx{}, ny{}, nz{}, sn{}, cn{}, bn{}, sbn{}, cbn{};
        U tb{};
        if constexpr (K == Kind::tbn) {
            if (m.normals_in)
                fetch_rgb<Direct>(m.normals_in, t, nx, ny, nz);
            else {
                nx = fetch<Direct>(m.nx.data(), t, 0.0f);
                ny = fetch<Direct>(m.ny.data(), t, 0.0f);
                nz = fetch<Direct>(m.nz.data(), t, 1.0f);
            }
        } else if constexpr (K == Kind::polar) {
            F an;
            if (m.angles_in) {
                fetch_pairs<Direct>(m.angles_in, t, an, bn);
            } else {
                an = fetch<Direct>(m.a.data(), t, 0.0f);
                bn = fetch<Direct>(m.b.data(), t, 0.0f);
            }
            v8::sincos(an, sn, cn);
            if constexpr (Constant)
                if (c.polar_expand) v8::sincos(bn, sbn, cbn);
        } else {
            table_sincos<kLinear>(c, fetch<Direct>(m.turn_a.data(), t), sn, cn);
            tb = fetch<Direct>(m.turn_b.data(), t);
        }
        if constexpr (!Constant && K != Kind::tbn) {  // N' from its angles
            F sb, cb;
            if constexpr (kLut)
                table_sincos<kLinear>(c, tb, sb, cb);
            else
                v8::sincos(bn, sb, cb);
            nx = cn * sb, ny = sn, nz = cn * cb;
        }
        // Albedo, gloss, ambient.
        F ar = v8::splat(1.0f), ag = ar, ab = ar, gl = ar;
        if (has_albedo) {
            ar = fetch<Direct>(m.albedo_r.data(), t, 1.0f);
            ag = fetch<Direct>(m.albedo_g.data(), t, 1.0f);
            ab = fetch<Direct>(m.albedo_b.data(), t, 1.0f);
        }
        if (has_gloss) gl = fetch<Direct>(m.gloss.data(), t, 1.0f);
        F r = c.vamb_r * ar, g = c.vamb_g * ag, b = c.vamb_b * ab;
        // Per-pixel geometry (not for the constant case).
        Frame f{};
        if constexpr (!Constant) {
            if (c.identity) {
                f.sa = F{}, f.ca = v8::splat(1.0f), f.sb = F{}, f.cb = f.ca;
                f.ngx = F{}, f.ngy = F{}, f.ngz = f.ca;
            } else {
                f.sa = v8::splat(geo->sin_a[static_cast<std::size_t>(y)]);
                f.ca = v8::splat(geo->cos_a[static_cast<std::size_t>(y)]);
                f.sb = load_n(geo->sin_b.data() + p0, n, 0.0f);
                f.cb = load_n(geo->cos_b.data() + p0, n, 1.0f);
                f.ngx = f.ca * f.sb, f.ngy = f.sa, f.ngz = f.ca * f.cb;
            }
            if (positions) {
                if (geo->direct) {
                    f.px = load_n(geo->col_px.data() + x0, n, 0.0f);
                    f.py = v8::splat(row_py);
                    f.pz = F{};
                } else {
                    f.px = load_n(geo->px.data() + p0, n, 0.0f);
                    f.py = load_n(geo->py.data() + p0, n, 0.0f);
                    f.pz = load_n(geo->pz.data() + p0, n, 0.0f);
                }
            }
            if (c.per_pixel_v) {
                const F vx = c.vvx - f.px, vy = c.vvy - f.py, vz = c.vvz - f.pz;
                const F inv = 1.0f / v8::sqrt(dot3(vx, vy, vz, vx, vy, vz));
                f.vx = vx * inv, f.vy = vy * inv, f.vz = vz * inv;
            } else {
                f.vx = c.vvx, f.vy = c.vvy, f.vz = c.vvz;
            }
        }
        for (const LightConst& l : c.lights) {
            F d, s{};
            if constexpr (Constant) {
                if (l.lz <= 0.0f) continue;  // light below the plane: nothing
                if constexpr (K == Kind::tbn) {
                    d = v8::max0(dot3(l.vlx, l.vly, l.vlz, nx, ny, nz));
                    if (c.specular) s = v8::max0(dot3(l.vhx, l.vhy, l.vhz, nx, ny, nz));
                } else {
                    // z-form of eq. 5: L . N' = sin aL sin aN + cos aL cos aN cos(bL - bN).
                    F cdl, cdh{};
                    if constexpr (kLut) {
                        cdl = table_cos<kLinear>(c, l.vturn_bl - tb);
                        if (c.specular) cdh = table_cos<kLinear>(c, l.vturn_bh - tb);
                    } else if (c.polar_expand) {  // cos(bV - bN) = cos bV cos bN + sin bV sin bN
                        cdl = l.vcos_bl * cbn + l.vsin_bl * sbn;
                        if (c.specular) cdh = l.vcos_bh * cbn + l.vsin_bh * sbn;
                    } else {
                        cdl = v8::cos(l.vbl - bn);
                        if (c.specular) cdh = v8::cos(l.vbh - bn);
                    }
                    d = v8::max0(l.vsin_al * sn + l.vcos_al * cn * cdl);
                    if (c.specular) s = v8::max0(l.vsin_ah * sn + l.vcos_ah * cn * cdh);
                }
            } else {
                const WorldLH v = world_lh(c, l, f);
                if (c.identity) {  // tangent space = world: no transform
                    d = v8::max0(dot3(v.lx, v.ly, v.lz, nx, ny, nz));
                    if (c.specular) s = v8::max0(dot3(v.hx, v.hy, v.hz, nx, ny, nz));
                } else if constexpr (K == Kind::tbn) {
                    d = tbn_term(f, v.lx, v.ly, v.lz, nx, ny, nz);
                    if (c.specular) s = tbn_term(f, v.hx, v.hy, v.hz, nx, ny, nz);
                } else {
                    d = polar_term(f, v.lx, v.ly, v.lz, nx, ny, nz);
                    if (c.specular) s = polar_term(f, v.hx, v.hy, v.hz, nx, ny, nz);
                }
                d = v8::select(v.gate, d, F{});
                s = v8::select(v.gate, s, F{});
            }
            const F kd = c.vkd * d;
            if (c.specular) {
                const F ks = (c.vks * gl) * power(c, s);
                r += l.vr * (kd * ar + ks);
                g += l.vg * (kd * ag + ks);
                b += l.vb * (kd * ab + ks);
            } else {
                r += l.vr * (kd * ar);
                g += l.vg * (kd * ag);
                b += l.vb * (kd * ab);
            }
        }
        // Background and the no-NaN guarantee: anything non-finite stores 0.
        if constexpr (!Direct) {
            r = v8::select(background, c.vbg_r, r);
            g = v8::select(background, c.vbg_g, g);
            b = v8::select(background, c.vbg_b, b);
        }
        r = v8::select(r <= FLT_MAX, r, F{});
        g = v8::select(g <= FLT_MAX, g, F{});
        b = v8::select(b <= FLT_MAX, b, F{});
        float* p = dst + static_cast<std::ptrdiff_t>(x0) * channels;
        if (channels == 3 && c.stream) {  // staged, then streamed out per kStream pixels
            const int k = x0 % kStream;
            v8::store_rgb(staged + 3 * k, r, g, b);
            if (k + kLanes >= kStream || x0 + kLanes >= w) {
                const int x_first = x0 - k;
                stream_floats(dst + 3 * static_cast<std::ptrdiff_t>(x_first), staged,
                              3 * (std::min(w, x_first + kStream) - x_first), c.avx2);
            }
        } else if (channels == 3) {
            if (n == kLanes) {
                v8::store_rgb(p, r, g, b);
            } else {
                float tmp[3 * kLanes];
                v8::store_rgb(tmp, r, g, b);
                std::memcpy(p, tmp, sizeof(float) * 3 * static_cast<std::size_t>(n));
            }
        } else {
            const F alpha = v8::select(background, F{}, v8::splat(1.0f));
            for (int i = 0; i < n; ++i)
                p[4 * i] = r[i], p[4 * i + 1] = g[i], p[4 * i + 2] = b[i], p[4 * i + 3] = alpha[i];
        }
    }
}

template <Kind K, bool Direct>
BUMPKIT_INLINE void rows_kind(const Ctx& c, int y0, int y1) {
    if (c.identity && !c.per_pixel_l && !c.per_pixel_v)
        for (int y = y0; y < y1; ++y)
            shade_row<K, Direct, true>(c, y);
    else
        for (int y = y0; y < y1; ++y)
            shade_row<K, Direct, false>(c, y);
}
template <Kind K>
BUMPKIT_INLINE void rows_direct(const Ctx& c, int y0, int y1) {
    if (!c.geo || c.geo->direct)
        rows_kind<K, true>(c, y0, y1);
    else
        rows_kind<K, false>(c, y0, y1);
}
BUMPKIT_INLINE void shade_rows_impl(const Ctx& c, int y0, int y1) {
    switch (c.method) {
    case ShadeMethod::polar: rows_direct<Kind::polar>(c, y0, y1); break;
    case ShadeMethod::polar_lut:
        if (c.linear)
            rows_direct<Kind::lut_linear>(c, y0, y1);
        else
            rows_direct<Kind::lut_nearest>(c, y0, y1);
        break;
    default: rows_direct<Kind::tbn>(c, y0, y1); break;
    }
}
// Denormals flushed to zero (inputs and results) while a kernel runs: the
// specular power of a small base underflows through the denormal range,
// where each multiply takes a microcode assist (n = 1000 ran 10x slower).
// The values lost are below 1.2e-38; both builds flush alike, so they still
// give the same bits.
class FlushDenormals {
public:
#if defined(__x86_64__) || defined(__i386__)
    FlushDenormals() : saved_(_mm_getcsr()) {
        _mm_setcsr(saved_ | 0x8040u);
    }  // FTZ | DAZ
    ~FlushDenormals() {
        _mm_setcsr(saved_);
    }

private:
    unsigned saved_;
#endif
};

BUMPKIT_TARGET_AVX2 void shade_rows_avx2(const Ctx& c, int y0, int y1) {
    const FlushDenormals ftz;
    shade_rows_impl(c, y0, y1);
    if (c.stream) _mm_sfence();  // the streamed stores before the caller's join
}
void shade_rows_baseline(const Ctx& c, int y0, int y1) {
    const FlushDenormals ftz;
    shade_rows_impl(c, y0, y1);
    if (c.stream) _mm_sfence();
}

LightConst light_constants(const ShadeSetup& s, std::size_t i) {
    const Light& light = s.scene.lights[i];
    const Vec3 L = s.light_dirs[i];
    LightConst l;
    l.lx = static_cast<float>(L.x), l.ly = static_cast<float>(L.y), l.lz = static_cast<float>(L.z);
    const Vec3 V = s.view_dir;
    const Vec3 sum{L.x + V.x, L.y + V.y, L.z + V.z};
    l.h_degenerate = std::sqrt(sum.x * sum.x + sum.y * sum.y + sum.z * sum.z) < 1e-6;
    const Vec3 H = normalized(sum, {0, 0, 1});
    l.hx = static_cast<float>(H.x), l.hy = static_cast<float>(H.y), l.hz = static_cast<float>(H.z);
    double al, bl, ah, bh;
    polar_angles(L.x, L.y, L.z, al, bl);
    polar_angles(H.x, H.y, H.z, ah, bh);
    l.sin_al = static_cast<float>(std::sin(al)), l.cos_al = static_cast<float>(std::cos(al));
    l.sin_ah = static_cast<float>(std::sin(ah)), l.cos_ah = static_cast<float>(std::cos(ah));
    l.bl = static_cast<float>(bl), l.bh = static_cast<float>(bh);
    l.vsin_bl = v8::splat(static_cast<float>(std::sin(bl)));
    l.vcos_bl = v8::splat(static_cast<float>(std::cos(bl)));
    l.vsin_bh = v8::splat(static_cast<float>(std::sin(bh)));
    l.vcos_bh = v8::splat(static_cast<float>(std::cos(bh)));
    l.turn_bl = turn_from_radians(bl);
    l.turn_bh = turn_from_radians(bh);
    l.r = static_cast<float>(light.intensity * light.color.x);
    l.g = static_cast<float>(light.intensity * light.color.y);
    l.b = static_cast<float>(light.intensity * light.color.z);
    return l;
}

}  // namespace

Status shade_fast(const ShadeSetup& s, const MapData& map, const GeometryBuffer* geometry,
                  const SinCosTable* table, const ShadeOptions& o, Image& out) {
    Ctx c;
    c.s = &s;
    c.map = &map;
    c.geo = geometry;
    if (table) {
        c.sin_t = table->sin_data();
        c.cos_t = table->cos_data();
        c.log2_table = table->log2_size();
    }
    c.method = s.plan.method;
    c.linear = s.plan.lut_interp == LutInterp::linear;
    c.identity = s.plan.identity_frame;
    c.per_pixel_l = s.plan.light_per_pixel;
    c.per_pixel_v = s.plan.view_per_pixel;
    c.specular = s.plan.specular;
    c.polar_expand = (c.specular ? 2 : 1) * s.scene.lights.size() > 1;
    c.kd = static_cast<float>(s.scene.kd);
    c.ks = static_cast<float>(s.scene.ks);
    c.n = static_cast<float>(s.scene.shininess);
    c.n_int = s.scene.shininess == std::floor(s.scene.shininess)
                  ? static_cast<int>(s.scene.shininess)
                  : 0;
    const Vec3 v = s.plan.view_per_pixel ? Vec3{s.view_dir.x * s.scene.camera_distance,
                                                s.view_dir.y * s.scene.camera_distance,
                                                s.view_dir.z * s.scene.camera_distance}
                                         : s.view_dir;
    c.vx = static_cast<float>(v.x), c.vy = static_cast<float>(v.y), c.vz = static_cast<float>(v.z);
    c.amb_r = static_cast<float>(s.scene.ambient.x);
    c.amb_g = static_cast<float>(s.scene.ambient.y);
    c.amb_b = static_cast<float>(s.scene.ambient.z);
    c.bg_r = static_cast<float>(s.scene.background.x);
    c.bg_g = static_cast<float>(s.scene.background.y);
    c.bg_b = static_cast<float>(s.scene.background.z);
    c.transparent = s.scene.transparent_background;
    for (std::size_t i = 0; i < s.scene.lights.size(); ++i)
        c.lights.push_back(light_constants(s, i));
    c.broadcast();
    const int channels = c.transparent ? 4 : 3;
    if (out.width() != s.plan.width || out.height() != s.plan.height || out.channels() != channels)
        out = Image::uninitialized(s.plan.width, s.plan.height,
                                   channels);  // else reuse (renders in a loop)
    c.out = out.view();
    const bool avx2 = use_avx2(o.exec.simd);
    c.avx2 = avx2;
    // Streaming stores for outputs far beyond the caches (measured at 2048^2 and 4096^2,
    // see the commit that added them); BUMPKIT_SHADE_STREAM=0/1 forces it.
    const double out_bytes = 4.0 * channels * s.plan.width * static_cast<double>(s.plan.height);
    c.stream = channels == 3 && out_bytes > 16e6;
    if (const char* e = std::getenv("BUMPKIT_SHADE_STREAM"))
        c.stream = channels == 3 && e[0] == '1';
    parallel_rows(s.plan.height, s.plan.width, resolve_threads(o.exec.threads),
                  [&](int y0, int y1) {
                      if (avx2)
                          shade_rows_avx2(c, y0, y1);
                      else
                          shade_rows_baseline(c, y0, y1);
                  });
    return {};
}

}  // namespace bumpkit::detail
