// Shading: the fast methods (tbn, polar, polar-lut).
//
// Rows are processed in stages over small planar arrays, so each stage is a
// branch-free loop the compiler vectorizes (AVX2 gathers for table lookups):
//   1. fetch the texels the row needs (normals, angles or Turns)
//   2. per light: the diffuse and specular bases, computed only as the plan
//      says (identity frame: no transform; constant L and H: per image)
//   3. the specular power by repeated squaring (integer n) or pow
//   4. compose with albedo, gloss, ambient, background
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <optional>

#include "bumpkit/polar_transform.hpp"
#include "interleave.hpp"
#include "parallel.hpp"
#include "shade_internal.hpp"
#include "simd.hpp"

namespace bumpkit::detail {
namespace {

constexpr int kChunk = 256;                                // pixels per stage
constexpr float kTurnsPerRadian = 683565275.57643158978f;  // 2^32 / 2pi

struct LightConst {
    float lx = 0, ly = 0, lz = 1;  // unit L (directional), or position (point)
    float hx = 0, hy = 0, hz = 1;  // unit H (directional + ortho)
    float sin_al = 0, cos_al = 1, sin_ah = 0, cos_ah = 1;
    float bl = 0, bh = 0;  // longitudes in radians
    float sin_bl = 0, cos_bl = 1, sin_bh = 0, cos_bh = 1;
    Turn turn_bl = 0, turn_bh = 0;
    float r = 1, g = 1, b = 1;  // intensity * colour
    bool h_degenerate = false;  // L = -V: no half vector; H' = +Z (the geometric normal) per pixel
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
    bool transparent = false, specular = true, per_pixel_l = false, per_pixel_v = false,
         identity = true;
    ShadeMethod method = ShadeMethod::tbn;
    bool linear = true;
    bool stream = false;  // output far larger than the caches: non-temporal stores
};

// --- small helpers (inlined into both builds) ----------------------------------

BUMPKIT_INLINE float rsqrt_exact(float v) {
    return 1.0f / std::sqrt(v);
}

template <bool Linear>
BUMPKIT_INLINE void table_sincos(const Ctx& c, Turn t, float& s, float& co) {
    const int shift = 32 - c.log2_table;
    if constexpr (Linear) {
        const std::uint32_t i = t >> shift;
        const float f =
            static_cast<float>(static_cast<std::int32_t>(t & ((Turn{1} << shift) - 1))) *
            (1.0f / static_cast<float>(Turn{1} << shift));
        s = c.sin_t[i] + f * (c.sin_t[i + 1] - c.sin_t[i]);
        co = c.cos_t[i] + f * (c.cos_t[i + 1] - c.cos_t[i]);
    } else {
        const std::uint32_t i =
            ((t + (Turn{1} << (shift - 1))) >> shift) & ((1u << c.log2_table) - 1);
        s = c.sin_t[i];
        co = c.cos_t[i];
    }
}

// Radians (|a| <= pi) to a Turn, in float (resolution 2^-24 of a turn).
BUMPKIT_INLINE Turn turn_of(float a) {
    float t = a * kTurnsPerRadian;
    t = t < 2147483520.0f ? t : 2147483520.0f;
    return static_cast<Turn>(static_cast<std::int32_t>(t));
}

// atan2 as in polar.cpp: branch-free polynomial, ~3e-7 rad.
BUMPKIT_INLINE float atan_positive(float x) {
    const bool big = x > 2.41421356237309504880f;
    const bool mid = x > 0.41421356237309504880f;
    const float xb = -1.0f / x;
    const float xm = (x - 1.0f) / (x + 1.0f);
    const float r = big ? xb : (mid ? xm : x);
    const float base = big ? 1.57079632679489661923f : (mid ? 0.78539816339744830962f : 0.0f);
    const float z = r * r;
    return base + ((((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
                    3.33329491539e-1f) *
                       z * r +
                   r);
}
BUMPKIT_INLINE float fast_atan2(float y, float x) {
    const float ax = std::fabs(x), ay = std::fabs(y);
    float r = atan_positive(ay / ax);
    r = ax + ay == 0.0f ? 0.0f : r;
    r = x < 0.0f ? 3.14159265358979323846f - r : r;
    return y < 0.0f ? -r : r;
}

// --- per-pixel vectors ------------------------------------------------------

struct RowVec {
    float x[kChunk], y[kChunk], z[kChunk];
};

// World L (unit) and H (unit) per pixel for point lights / perspective, with
// the geometric gate (L . Ng > 0) in `gate`.
BUMPKIT_INLINE void world_lh(const Ctx& c, const LightConst& l, const float* px, const float* py,
                             const float* pz, const float* ngx, const float* ngy, const float* ngz,
                             int n, RowVec& L, RowVec& H, float* gate) {
    for (int i = 0; i < n; ++i) {
        float lx = l.lx, ly = l.ly, lz = l.lz;
        if (c.per_pixel_l) {
            lx = l.lx - px[i], ly = l.ly - py[i], lz = l.lz - pz[i];
            const float len2 = lx * lx + ly * ly + lz * lz;
            const float inv = len2 > 1e-30f ? rsqrt_exact(len2) : 0.0f;
            lx *= inv, ly *= inv, lz *= inv;
        }
        float vx = c.vx, vy = c.vy, vz = c.vz;
        if (c.per_pixel_v) {
            vx = c.vx - px[i], vy = c.vy - py[i], vz = c.vz - pz[i];
            const float inv = rsqrt_exact(vx * vx + vy * vy + vz * vz);
            vx *= inv, vy *= inv, vz *= inv;
        }
        float hx = lx + vx, hy = ly + vy, hz = lz + vz;
        const float h2 = hx * hx + hy * hy + hz * hz;
        const bool ok = h2 > 1e-12f;
        const float hinv = rsqrt_exact(ok ? h2 : 1.0f);
        // L = -V: no half vector; use the geometric normal (+Z in tangent space).
        H.x[i] = ok ? hx * hinv : ngx[i];
        H.y[i] = ok ? hy * hinv : ngy[i];
        H.z[i] = ok ? hz * hinv : ngz[i];
        L.x[i] = lx, L.y[i] = ly, L.z[i] = lz;
        gate[i] = lx * ngx[i] + ly * ngy[i] + lz * ngz[i] > 0.0f ? 1.0f : 0.0f;
    }
}

// --- stage 3: power ------------------------------------------------------------

BUMPKIT_INLINE void power(const Ctx& c, float* s, int n) {
    if (c.n_int > 0) {
        float result[kChunk], base[kChunk];
        for (int i = 0; i < n; ++i)
            result[i] = 1.0f, base[i] = s[i];
        for (int e = c.n_int; e > 0; e >>= 1) {
            if (e & 1)
                for (int i = 0; i < n; ++i)
                    result[i] *= base[i];
            if (e > 1)
                for (int i = 0; i < n; ++i)
                    base[i] *= base[i];
        }
        for (int i = 0; i < n; ++i)
            s[i] = result[i];
    } else {
        for (int i = 0; i < n; ++i)
            s[i] = std::pow(s[i], c.n);
    }
}

// --- stage 2: the methods ------------------------------------------------------

// tbn: N' normalized; L, H into the frame by a 3x3 transform (unless identity).
// Texel of chunk pixel i: direct (the plane at the map's size: texel = pixel)
// or through the geometry buffer's index, so direct rows use plain loads.
template <bool Direct>
BUMPKIT_INLINE std::size_t texel_at(const int* texel, std::size_t base, int i) {
    if constexpr (Direct)
        return base + static_cast<std::size_t>(i);
    else
        return static_cast<std::size_t>(texel[i] < 0 ? 0 : texel[i]);
}

template <bool Avx2, bool Direct>
BUMPKIT_INLINE void terms_tbn(const Ctx& c, const LightConst& l, const int* texel, std::size_t base,
                              const float* const* g, int n, int offset, float* d, float* s) {
    const MapData& m = *c.map;
    // N' is unit length already (normalized once per texel in prepare_shade).
    float nx[kChunk], ny[kChunk], nz[kChunk];
    for (int i = 0; i < n; ++i) {
        const std::size_t t = texel_at<Direct>(texel, base, i);
        nx[i] = m.nx[t], ny[i] = m.ny[t], nz[i] = m.nz[t];
    }
    if (c.identity && !c.per_pixel_l && !c.per_pixel_v) {
        for (int i = 0; i < n; ++i) {
            d[i] = std::max(0.0f, l.lx * nx[i] + l.ly * ny[i] + l.lz * nz[i]);
            s[i] = std::max(0.0f, l.hx * nx[i] + l.hy * ny[i] + l.hz * nz[i]);
        }
        if (l.lz <= 0.0f)  // light below the plane
            for (int i = 0; i < n; ++i)
                d[i] = s[i] = 0.0f;
        return;
    }
    // Frame T, B, N from the geometry's angles (identity for the plane).
    float tx[kChunk], tz[kChunk], bx[kChunk], by[kChunk], bz[kChunk], ngx[kChunk], ngy[kChunk],
        ngz[kChunk];
    for (int i = 0; i < n; ++i) {
        const float sa = c.identity ? 0.0f : g[0][offset + i],
                    ca = c.identity ? 1.0f : g[1][offset + i];
        const float sb = c.identity ? 0.0f : g[2][offset + i],
                    cb = c.identity ? 1.0f : g[3][offset + i];
        tx[i] = cb, tz[i] = -sb;
        bx[i] = -sa * sb, by[i] = ca, bz[i] = -sa * cb;
        ngx[i] = ca * sb, ngy[i] = sa, ngz[i] = ca * cb;
    }
    RowVec L, H;
    float gate[kChunk];
    world_lh(c, l, g[4] + offset, g[5] + offset, g[6] + offset, ngx, ngy, ngz, n, L, H, gate);
    for (int i = 0; i < n; ++i) {
        // [T; B; N] v, then normalize (as a renderer with interpolated frames must).
        float a0 = tx[i] * L.x[i] + tz[i] * L.z[i];
        float a1 = bx[i] * L.x[i] + by[i] * L.y[i] + bz[i] * L.z[i];
        float a2 = ngx[i] * L.x[i] + ngy[i] * L.y[i] + ngz[i] * L.z[i];
        float inv = rsqrt_exact(std::max(a0 * a0 + a1 * a1 + a2 * a2, 1e-30f));
        d[i] = gate[i] * std::max(0.0f, (a0 * nx[i] + a1 * ny[i] + a2 * nz[i]) * inv);
        a0 = tx[i] * H.x[i] + tz[i] * H.z[i];
        a1 = bx[i] * H.x[i] + by[i] * H.y[i] + bz[i] * H.z[i];
        a2 = ngx[i] * H.x[i] + ngy[i] * H.y[i] + ngz[i] * H.z[i];
        inv = rsqrt_exact(std::max(a0 * a0 + a1 * a1 + a2 * a2, 1e-30f));
        s[i] = gate[i] * std::max(0.0f, (a0 * nx[i] + a1 * ny[i] + a2 * nz[i]) * inv);
    }
}

// polar / polar-lut. Exact: libm sin/cos; Lut: table lookups on Turns.
template <bool Lut, bool Linear, bool Direct>
BUMPKIT_INLINE void terms_polar(const Ctx& c, const LightConst& l, const int* texel,
                                std::size_t base, const float* const* g, const Turn* geo_turn_b,
                                int n, int offset, float* d, float* s) {
    const MapData& m = *c.map;
    float sn[kChunk], cn[kChunk];
    Turn tb[kChunk];
    float bn[kChunk];
    for (int i = 0; i < n; ++i) {
        const std::size_t t = texel_at<Direct>(texel, base, i);
        if constexpr (Lut) {
            table_sincos<Linear>(c, m.turn_a[t], sn[i], cn[i]);
            tb[i] = m.turn_b[t];
        } else {
            sn[i] = std::sin(m.a[t]);
            cn[i] = std::cos(m.a[t]);
            bn[i] = m.b[t];
        }
    }
    if (c.identity && !c.per_pixel_l && !c.per_pixel_v) {
        // z-form of eq. 5: L . N' = sin aL sin aN + cos aL cos aN cos(bL - bN).
        for (int i = 0; i < n; ++i) {
            float cdl, cdh;
            if constexpr (Lut) {
                float unused;
                table_sincos<Linear>(c, static_cast<Turn>(l.turn_bl - tb[i]), unused, cdl);
                table_sincos<Linear>(c, static_cast<Turn>(l.turn_bh - tb[i]), unused, cdh);
            } else {
                cdl = std::cos(l.bl - bn[i]);
                cdh = std::cos(l.bh - bn[i]);
            }
            d[i] = std::max(0.0f, l.sin_al * sn[i] + l.cos_al * cn[i] * cdl);
            s[i] = std::max(0.0f, l.sin_ah * sn[i] + l.cos_ah * cn[i] * cdh);
        }
        if (l.lz <= 0.0f)
            for (int i = 0; i < n; ++i)
                d[i] = s[i] = 0.0f;
        return;
    }
    // N' as a vector from its angles: (cos aN sin bN, sin aN, cos aN cos bN).
    float nx[kChunk], ny[kChunk], nz[kChunk];
    for (int i = 0; i < n; ++i) {
        float sb, cb;
        if constexpr (Lut) {
            table_sincos<Linear>(c, tb[i], sb, cb);
        } else {
            const std::size_t t = texel_at<Direct>(texel, base, i);
            sb = std::sin(m.b[t]);
            cb = std::cos(m.b[t]);
        }
        nx[i] = cn[i] * sb, ny[i] = sn[i], nz[i] = cn[i] * cb;
    }
    // Frame angles (identity: aG = bG = 0) and world L, H per pixel.
    float ngx[kChunk], ngy[kChunk], ngz[kChunk];
    for (int i = 0; i < n; ++i) {
        const float sa = c.identity ? 0.0f : g[0][offset + i],
                    ca = c.identity ? 1.0f : g[1][offset + i];
        const float sb = c.identity ? 0.0f : g[2][offset + i],
                    cb = c.identity ? 1.0f : g[3][offset + i];
        ngx[i] = ca * sb, ngy[i] = sa, ngz[i] = ca * cb;
    }
    RowVec L, H;
    float gate[kChunk];
    world_lh(c, l, g[4] + offset, g[5] + offset, g[6] + offset, ngx, ngy, ngz, n, L, H, gate);
    for (int pass = 0; pass < 2; ++pass) {
        const RowVec& v = pass == 0 ? L : H;
        float* outp = pass == 0 ? d : s;
        // A vector that is the same for every pixel has its angles per image.
        const bool varies =
            pass == 0 ? c.per_pixel_l : (c.per_pixel_l || c.per_pixel_v || l.h_degenerate);
        const float sa_c = pass == 0 ? l.sin_al : l.sin_ah, ca_c = pass == 0 ? l.cos_al : l.cos_ah;
        const float sb_c = pass == 0 ? l.sin_bl : l.sin_bh, cb_c = pass == 0 ? l.cos_bl : l.cos_bh;
        const Turn tb_c = pass == 0 ? l.turn_bl : l.turn_bh;
        for (int i = 0; i < n; ++i) {
            float sav = sa_c, cav = ca_c, sdb, cdb;
            float av = 0, bv = 0;
            if (varies) {  // polar angles of a per-pixel vector: two atan2
                av = fast_atan2(v.y[i], std::sqrt(v.x[i] * v.x[i] + v.z[i] * v.z[i]));
                bv = fast_atan2(v.x[i], v.z[i]);
            }
            const float sg = c.identity ? 0.0f : g[2][offset + i],
                        cg = c.identity ? 1.0f : g[3][offset + i];
            if constexpr (Lut) {
                if (varies) table_sincos<Linear>(c, turn_of(av), sav, cav);
                const Turn tg = c.identity ? Turn{0} : geo_turn_b[offset + i];
                table_sincos<Linear>(c, static_cast<Turn>((varies ? turn_of(bv) : tb_c) - tg), sdb,
                                     cdb);
            } else {
                float sbv = sb_c, cbv = cb_c;
                if (varies)
                    sav = std::sin(av), cav = std::cos(av), sbv = std::sin(bv), cbv = std::cos(bv);
                sdb = sbv * cg - cbv * sg;  // sin(bv - bG)
                cdb = cbv * cg + sbv * sg;  // cos(bv - bG)
            }
            const float sa = c.identity ? 0.0f : g[0][offset + i],
                        ca = c.identity ? 1.0f : g[1][offset + i];
            // Eq. 5: v in the frame of (aG, bG).
            const float vk = cdb * cav;
            const float tx = cav * sdb;
            const float ty = sav * ca - vk * sa;
            const float tz = sav * sa + vk * ca;
            outp[i] = gate[i] * std::max(0.0f, tx * nx[i] + ty * ny[i] + tz * nz[i]);
        }
    }
}

// --- a row ------------------------------------------------------------------------

template <bool Avx2, bool Direct>
BUMPKIT_INLINE void shade_row(const Ctx& c, int y) {
    const int w = c.out.width;
    const MapData& m = *c.map;
    const bool has_albedo = !m.albedo_r.empty(), has_gloss = !m.gloss.empty();
    float* dst = c.out.row(y);
    const int channels = c.out.channels;
    const float* g[7] = {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
    const std::size_t row0 = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
    const Turn* geo_turn_b = c.geo ? c.geo->turn_b.data() + row0 : nullptr;
    if (c.geo) {
        g[0] = c.geo->sin_a.data() + row0, g[1] = c.geo->cos_a.data() + row0;
        g[2] = c.geo->sin_b.data() + row0, g[3] = c.geo->cos_b.data() + row0;
        g[4] = c.geo->px.data() + row0, g[5] = c.geo->py.data() + row0,
        g[6] = c.geo->pz.data() + row0;
    }
    for (int x0 = 0; x0 < w; x0 += kChunk) {
        const int n = std::min(kChunk, w - x0);
        const std::size_t base = row0 + static_cast<std::size_t>(x0);  // Direct: texel = pixel
        int texel[kChunk];
        if constexpr (!Direct)
            for (int i = 0; i < n; ++i)
                texel[i] = c.geo->texel[base + static_cast<std::size_t>(i)];
        float r[kChunk], gr[kChunk], b[kChunk], ar[kChunk], ag[kChunk], ab[kChunk], gl[kChunk];
        for (int i = 0; i < n; ++i) {
            const std::size_t t = texel_at<Direct>(texel, base, i);
            ar[i] = has_albedo ? m.albedo_r[t] : 1.0f;
            ag[i] = has_albedo ? m.albedo_g[t] : 1.0f;
            ab[i] = has_albedo ? m.albedo_b[t] : 1.0f;
            gl[i] = has_gloss ? m.gloss[t] : 1.0f;
            r[i] = c.amb_r * ar[i], gr[i] = c.amb_g * ag[i], b[i] = c.amb_b * ab[i];
        }
        for (const LightConst& l : c.lights) {
            float d[kChunk], s[kChunk];
            const int offset = x0;
            switch (c.method) {
            case ShadeMethod::polar:
                terms_polar<false, false, Direct>(c, l, texel, base, g, geo_turn_b, n, offset, d,
                                                  s);
                break;
            case ShadeMethod::polar_lut:
                if (c.linear)
                    terms_polar<true, true, Direct>(c, l, texel, base, g, geo_turn_b, n, offset, d,
                                                    s);
                else
                    terms_polar<true, false, Direct>(c, l, texel, base, g, geo_turn_b, n, offset, d,
                                                     s);
                break;
            default: terms_tbn<Avx2, Direct>(c, l, texel, base, g, n, offset, d, s); break;
            }
            if (c.specular) power(c, s, n);
            for (int i = 0; i < n; ++i) {
                const float kd = c.kd * d[i], ks = c.specular ? c.ks * gl[i] * s[i] : 0.0f;
                r[i] += l.r * (kd * ar[i] + ks);
                gr[i] += l.g * (kd * ag[i] + ks);
                b[i] += l.b * (kd * ab[i] + ks);
            }
        }
        // Background and the no-NaN guarantee: anything non-finite stores 0.
        for (int i = 0; i < n; ++i) {
            const bool bg = Direct ? false : texel[i] < 0;
            const float vr = bg ? c.bg_r : r[i], vg = bg ? c.bg_g : gr[i], vb = bg ? c.bg_b : b[i];
            r[i] = vr <= FLT_MAX ? vr : 0.0f;
            gr[i] = vg <= FLT_MAX ? vg : 0.0f;
            b[i] = vb <= FLT_MAX ? vb : 0.0f;
            ar[i] = bg ? 0.0f : 1.0f;  // alpha
        }
        float* p = dst + static_cast<std::ptrdiff_t>(x0) * channels;
        if (channels == 3) {
            interleave3<Avx2>(r, gr, b, p, n, c.stream);
        } else {
            for (int i = 0; i < n; ++i)
                p[4 * i] = r[i], p[4 * i + 1] = gr[i], p[4 * i + 2] = b[i], p[4 * i + 3] = ar[i];
        }
    }
}

template <bool Avx2>
BUMPKIT_INLINE void shade_rows_impl(const Ctx& c, int y0, int y1) {
    if (c.geo)
        for (int y = y0; y < y1; ++y)
            shade_row<Avx2, false>(c, y);
    else
        for (int y = y0; y < y1; ++y)
            shade_row<Avx2, true>(c, y);
}
BUMPKIT_TARGET_AVX2 void shade_rows_avx2(const Ctx& c, int y0, int y1) {
    shade_rows_impl<true>(c, y0, y1);
}
void shade_rows_baseline(const Ctx& c, int y0, int y1) {
    shade_rows_impl<false>(c, y0, y1);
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
    l.sin_bl = static_cast<float>(std::sin(bl)), l.cos_bl = static_cast<float>(std::cos(bl));
    l.sin_bh = static_cast<float>(std::sin(bh)), l.cos_bh = static_cast<float>(std::cos(bh));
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
    const int channels = c.transparent ? 4 : 3;
    if (out.width() != s.plan.width || out.height() != s.plan.height || out.channels() != channels)
        out = Image::uninitialized(s.plan.width, s.plan.height,
                                   channels);  // else reuse (renders in a loop)
    c.out = out.view();
    // Non-temporal stores were measured slower here (656 vs 700-740 Mpix/s at
    // 4096^2, tbn): the output is written by both cores at memory speed
    // either way, so plain stores stay.
    c.stream = false;
    const bool avx2 = use_avx2(o.exec.simd);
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
