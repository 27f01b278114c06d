// One-channel blocks: bc4 (both modes) and BC3's green colour block, one
// endpoint search for both (see include/bumpkit/bcn.hpp).
//
// Errors are exact integers: with the texels scaled by S (35 for bc4, whose
// palettes divide by 7 and 5; 3 for green), every palette value is an
// integer, so |S v - S p| is exact in int16 and the summed square in int32.
// The nearest palette value of each texel is a minimum of absolute
// differences, 16 texels in two SSE2 registers.
#include <emmintrin.h>

#include <algorithm>
#include <cmath>

#include "bcn_internal.hpp"

namespace bumpkit::detail::bcn {
namespace {

// A palette model: N + 1 evenly spaced values between the endpoints
// (t = 0..N), optionally the values 0 and 255 (t = N + 1, N + 2), endpoint
// codes 0..kMaxCode expanded to 8 bits by value().
struct Bc4Eight {
    static constexpr int N = 7, S = 35, kMaxCode = 255;
    static constexpr bool kExtras = false;
    static int value(int c) noexcept { return c; }
};
struct Bc4Six {
    static constexpr int N = 5, S = 35, kMaxCode = 255;
    static constexpr bool kExtras = true;
    static int value(int c) noexcept { return c; }
};
struct Green {
    static constexpr int N = 3, S = 3, kMaxCode = 63;
    static constexpr bool kExtras = false;
    static int value(int c) noexcept { return expand6(c); }
};

struct Texels {
    __m128i s0, s1;  // S * v, texels 0-7 and 8-15
};

template <class M>
Texels scaled(const std::uint8_t v[16]) {
    const __m128i zero = _mm_setzero_si128();
    const __m128i raw = _mm_loadu_si128(reinterpret_cast<const __m128i*>(v));
    const __m128i s = _mm_set1_epi16(static_cast<short>(M::S));
    return {_mm_mullo_epi16(_mm_unpacklo_epi8(raw, zero), s),
            _mm_mullo_epi16(_mm_unpackhi_epi8(raw, zero), s)};
}

inline __m128i absdiff(__m128i x, __m128i p) {
    const __m128i d = _mm_sub_epi16(x, p);
    return _mm_max_epi16(d, _mm_sub_epi16(_mm_setzero_si128(), d));
}

inline std::uint32_t hsum_squares(__m128i m0, __m128i m1) {
    __m128i r = _mm_add_epi32(_mm_madd_epi16(m0, m0), _mm_madd_epi16(m1, m1));
    r = _mm_add_epi32(r, _mm_shuffle_epi32(r, 0x4e));
    r = _mm_add_epi32(r, _mm_shuffle_epi32(r, 0xb1));
    return static_cast<std::uint32_t>(_mm_cvtsi128_si32(r));
}

template <class M>
inline int palette_scaled(int va, int vb, int t) noexcept {
    return (M::S / M::N) * ((M::N - t) * va + t * vb);
}

template <class M>
std::uint32_t eval(const Texels& x, int a, int b) {
    const int va = M::value(a), vb = M::value(b);
    __m128i m0 = _mm_set1_epi16(0x7fff), m1 = m0;
    for (int t = 0; t <= M::N; ++t) {
        const __m128i p = _mm_set1_epi16(static_cast<short>(palette_scaled<M>(va, vb, t)));
        m0 = _mm_min_epi16(m0, absdiff(x.s0, p));
        m1 = _mm_min_epi16(m1, absdiff(x.s1, p));
    }
    if constexpr (M::kExtras) {
        const __m128i top = _mm_set1_epi16(static_cast<short>(M::S * 255));
        m0 = _mm_min_epi16(_mm_min_epi16(m0, x.s0), _mm_sub_epi16(top, x.s0));
        m1 = _mm_min_epi16(_mm_min_epi16(m1, x.s1), _mm_sub_epi16(top, x.s1));
    }
    return hsum_squares(m0, m1);
}

// Positions of the nearest palette value (the first on ties), as int16
// lanes, and the error.
struct Nearest {
    __m128i i0, i1;
    std::uint32_t err;
};

template <class M>
Nearest nearest(const Texels& x, int a, int b) {
    const int va = M::value(a), vb = M::value(b);
    __m128i m0 = _mm_set1_epi16(0x7fff), m1 = m0;
    __m128i i0 = _mm_setzero_si128(), i1 = i0;
    auto take = [&](__m128i d0, __m128i d1, int t) {
        const __m128i tv = _mm_set1_epi16(static_cast<short>(t));
        const __m128i lt0 = _mm_cmplt_epi16(d0, m0), lt1 = _mm_cmplt_epi16(d1, m1);
        i0 = _mm_or_si128(_mm_and_si128(lt0, tv), _mm_andnot_si128(lt0, i0));
        i1 = _mm_or_si128(_mm_and_si128(lt1, tv), _mm_andnot_si128(lt1, i1));
        m0 = _mm_min_epi16(m0, d0);
        m1 = _mm_min_epi16(m1, d1);
    };
    for (int t = 0; t <= M::N; ++t) {
        const __m128i p = _mm_set1_epi16(static_cast<short>(palette_scaled<M>(va, vb, t)));
        take(absdiff(x.s0, p), absdiff(x.s1, p), t);
    }
    if constexpr (M::kExtras) {
        const __m128i top = _mm_set1_epi16(static_cast<short>(M::S * 255));
        take(x.s0, x.s1, M::N + 1);
        take(_mm_sub_epi16(top, x.s0), _mm_sub_epi16(top, x.s1), M::N + 2);
    }
    return {i0, i1, hsum_squares(m0, m1)};
}

template <class M>
void positions(const Texels& x, Channel& c) {
    const Nearest n = nearest<M>(x, c.a, c.b);
    alignas(16) std::int16_t out[16];
    _mm_store_si128(reinterpret_cast<__m128i*>(out), n.i0);
    _mm_store_si128(reinterpret_cast<__m128i*>(out + 8), n.i1);
    for (int k = 0; k < 16; ++k)
        c.t[k] = static_cast<std::uint8_t>(out[k]);
    c.err = n.err;
}

inline std::int32_t hsum_madd(__m128i p0, __m128i q0, __m128i p1, __m128i q1) {
    __m128i r = _mm_add_epi32(_mm_madd_epi16(p0, q0), _mm_madd_epi16(p1, q1));
    r = _mm_add_epi32(r, _mm_shuffle_epi32(r, 0x4e));
    r = _mm_add_epi32(r, _mm_shuffle_epi32(r, 0xb1));
    return _mm_cvtsi128_si32(r);
}

struct Search {
    int a = 0, b = 0;
    std::uint32_t err = 0xffffffffu;
};

template <class M>
bool consider(const Texels& x, int a, int b, Search& best) {
    a = std::clamp(a, 0, M::kMaxCode);
    b = std::clamp(b, 0, M::kMaxCode);
    const std::uint32_t e = eval<M>(x, a, b);
    if (e < best.err) {
        best = {a, b, e};
        return true;
    }
    return false;
}

// Least squares endpoints (in 8-bit values) for the positions of (a, b):
// integer sums over the texels on the ramp (not on 0 or 255) in SSE2.
template <class M>
bool least_squares(const Texels& x, const Search& s, double& fa, double& fb) {
    const Nearest n = nearest<M>(x, s.a, s.b);
    const __m128i limit = _mm_set1_epi16(static_cast<short>(M::N + 1));
    const __m128i on0 = _mm_cmplt_epi16(n.i0, limit), on1 = _mm_cmplt_epi16(n.i1, limit);
    const __m128i one = _mm_set1_epi16(1);
    const __m128i t0 = _mm_and_si128(n.i0, on0), t1 = _mm_and_si128(n.i1, on1);
    const __m128i x0 = _mm_and_si128(x.s0, on0), x1 = _mm_and_si128(x.s1, on1);
    const double cnt = hsum_madd(_mm_and_si128(on0, one), one, _mm_and_si128(on1, one), one);
    const double st = hsum_madd(t0, one, t1, one), stt = hsum_madd(t0, t0, t1, t1);
    const double sx = hsum_madd(x0, one, x1, one), stx = hsum_madd(t0, x0, t1, x1);
    constexpr double N = M::N;
    // Weights u = (N - t) / N of a, w = t / N of b; values sx / S.
    const double aa = cnt * N * N - 2 * N * st + stt, ab = N * st - stt, bb = stt;
    const double av = (N * sx - stx) * N / M::S, bv = stx * N / M::S;
    const double det = aa * bb - ab * ab;
    if (!(std::abs(det) > 1e-9)) return false;
    fa = (av * bb - bv * ab) / det;
    fb = (bv * aa - av * ab) / det;
    return std::isfinite(fa) && std::isfinite(fb);
}

template <class M>
int code_floor(double value) {
    const double c = value * M::kMaxCode / 255.0;
    return static_cast<int>(std::floor(std::clamp(c, 0.0, static_cast<double>(M::kMaxCode))));
}

// Least-squares refinement: re-fit the endpoints to the positions they
// give, try the four roundings, until nothing improves.
template <class M>
void refine(const std::uint8_t* /*v*/, const Texels& x, Search& best, int iterations) {
    for (int it = 0; it < iterations; ++it) {
        double fa = 0, fb = 0;
        if (!least_squares<M>(x, best, fa, fb)) return;
        const int a0 = code_floor<M>(fa), b0 = code_floor<M>(fb);
        bool improved = false;
        for (int da = 0; da <= 1; ++da)
            for (int db = 0; db <= 1; ++db)
                improved |= consider<M>(x, a0 + da, b0 + db, best);
        if (!improved) return;
    }
}

// Moves each endpoint by up to `radius` codes while that lowers the error.
template <class M>
void climb(const Texels& x, Search& best, int radius, int rounds) {
    for (int r = 0; r < rounds; ++r) {
        const Search centre = best;
        for (int da = -radius; da <= radius; ++da)
            for (int db = -radius; db <= radius; ++db)
                if (da != 0 || db != 0) consider<M>(x, centre.a + da, centre.b + db, best);
        if (best.err == centre.err) return;
    }
}

template <class M>
void window(const Texels& x, Search& best, int radius) {
    const Search centre = best;
    for (int a = centre.a - radius; a <= centre.a + radius; ++a)
        for (int b = centre.b - radius; b <= centre.b + radius; ++b)
            if (a >= 0 && b >= 0 && a <= M::kMaxCode && b <= M::kMaxCode)
                consider<M>(x, a, b, best);
}

struct Range {
    int lo = 255, hi = 0, lo_inner = 255, hi_inner = 0;  // inner: without 0 and 255
};

Range range_of(const std::uint8_t v[16]) {
    Range r;
    for (int k = 0; k < 16; ++k) {
        r.lo = std::min<int>(r.lo, v[k]);
        r.hi = std::max<int>(r.hi, v[k]);
        if (v[k] != 0 && v[k] != 255) {
            r.lo_inner = std::min<int>(r.lo_inner, v[k]);
            r.hi_inner = std::max<int>(r.hi_inner, v[k]);
        }
    }
    if (r.lo_inner > r.hi_inner) r.lo_inner = r.hi_inner = r.lo;
    return r;
}

Channel finish_bc4(const std::uint8_t v[16], const Texels& x35, const Search& s, bool six) {
    Channel c;
    c.a = s.a;
    c.b = s.b;
    c.six = six;
    if (six)
        positions<Bc4Six>(x35, c);
    else
        positions<Bc4Eight>(x35, c);
    (void)v;
    return c;
}

struct Effort {
    int reach, iterations, radius, rounds;
    bool every_split;  ///< every k1 of a spacing, not just the centred one
    int window;        ///< exhaustive window around the result (0: none)
};

// Starts that put the block's lowest and highest values k1 and k2 steps
// inside the palette's ends, m = N - k1 - k2 steps apart, for m from N down
// to N - reach (the optimum's spacing often differs from the range's), each
// refined by least squares; the best then climbs.
template <class M>
Search all_starts(const std::uint8_t v[16], const Texels& x, int lo, int hi, const Effort& e) {
    Search best;
    const double vlo = M::value(lo), vhi = M::value(hi);
    const int min_m = std::max(1, M::N - e.reach);
    for (int m = M::N; m >= min_m; --m) {
        const int spare = M::N - m;
        for (int k1 = 0; k1 <= spare; ++k1) {
            const int k2 = spare - k1;
            if (!e.every_split && spare > 1 && k1 != spare / 2) continue;
            const double d = (vhi - vlo) / m;
            Search start;
            const int a = code_floor<M>(vlo - k1 * d + 0.5 * 255.0 / M::kMaxCode);
            const int b = code_floor<M>(vhi + k2 * d + 0.5 * 255.0 / M::kMaxCode);
            consider<M>(x, a, b, start);
            refine<M>(v, x, start, e.iterations);
            if (start.err < best.err) best = start;
        }
    }
    climb<M>(x, best, e.radius, e.rounds);
    if (e.window > 0) {
        window<M>(x, best, e.window);
        refine<M>(v, x, best, e.iterations);
        climb<M>(x, best, 1, e.rounds);
    }
    return best;
}

// Six-value starts: the ramp spans the values left when the lowest `lo_cut`
// go to the extra 0 and the highest `hi_cut` to 255, for the cuts at the
// widest gaps of the sorted values (the extras serve outliers near 0 and
// 255 while the ramp covers the rest).
template <class M>
Search cut_starts(const std::uint8_t v[16], const Texels& x, const Effort& e, int cuts) {
    std::uint8_t sorted[16];
    std::copy(v, v + 16, sorted);
    std::sort(sorted, sorted + 16);
    // Candidate cut counts per side: 0, then the largest gaps.
    int top[4] = {0, 0, 0, 0}, bottom[4] = {0, 0, 0, 0};
    int ntop = 1, nbottom = 1;
    auto pick = [&](bool upper, int* out, int& n) {
        int gap_at[16], gaps = 0;
        for (int c = 1; c < 16; ++c) {
            // c texels on that side excluded: they must sit in the outer half.
            const int inner = upper ? sorted[15 - c] : sorted[c];
            const int outer = upper ? sorted[16 - c] : sorted[c - 1];
            if (inner == outer) continue;
            if (M::kExtras && (upper ? outer < 128 : outer > 127)) continue;
            gap_at[gaps++] = c;
        }
        std::sort(gap_at, gap_at + gaps, [&](int p, int q) {
            const int gp = upper ? sorted[16 - p] - sorted[15 - p] : sorted[p] - sorted[p - 1];
            const int gq = upper ? sorted[16 - q] - sorted[15 - q] : sorted[q] - sorted[q - 1];
            return gp != gq ? gp > gq : p < q;
        });
        for (int i = 0; i < gaps && n < 1 + cuts; ++i)
            out[n++] = gap_at[i];
    };
    pick(true, top, ntop);
    pick(false, bottom, nbottom);
    Search best;
    for (int i = 0; i < nbottom; ++i)
        for (int j = 0; j < ntop; ++j) {
            if (bottom[i] + top[j] >= 16) continue;
            int lo = sorted[bottom[i]], hi = sorted[15 - top[j]];
            if (M::kExtras && bottom[i] == 0 && top[j] == 0) {
                // No cut: leave out exact 0 and 255 only.
                int k0 = 0, k1 = 15;
                while (k0 < 15 && sorted[k0] == 0)
                    ++k0;
                while (k1 > k0 && sorted[k1] == 255)
                    --k1;
                lo = sorted[k0];
                hi = sorted[k1];
            }
            const Search s = all_starts<M>(v, x, lo, hi, e);
            if (s.err < best.err) best = s;
        }
    return best;
}

Channel searched(const std::uint8_t v[16], const Texels& x, const Range& r, const Effort& e,
                 int cuts, int eight_cuts, int six_gate) {
    const Search eight = eight_cuts > 0 ? cut_starts<Bc4Eight>(v, x, e, eight_cuts)
                                        : all_starts<Bc4Eight>(v, x, r.lo, r.hi, e);
    // The six-value mode only for blocks within six_gate of 0 or 255 (255:
    // every block).
    if (eight.err == 0 || (r.lo > six_gate && r.hi < 255 - six_gate))
        return finish_bc4(v, x, eight, false);
    const Search six = cut_starts<Bc4Six>(v, x, e, cuts);
    return six.err < eight.err ? finish_bc4(v, x, six, true) : finish_bc4(v, x, eight, false);
}

}  // namespace

std::uint32_t bc4_eval(const std::uint8_t v[16], int a, int b, bool six) {
    const Texels x = scaled<Bc4Eight>(v);
    return six ? eval<Bc4Six>(x, a, b) : eval<Bc4Eight>(x, a, b);
}

void bc4_positions(const std::uint8_t v[16], Channel& c) {
    const Texels x = scaled<Bc4Eight>(v);
    if (c.six)
        positions<Bc4Six>(x, c);
    else
        positions<Bc4Eight>(x, c);
}

Channel bc4_search(const std::uint8_t v[16], BcQuality quality) {
    if (quality != BcQuality::best) return bc4_search_quick(v, quality);
    // best: every spacing and split, cuts in both modes, a wider climb and an
    // exhaustive window (measured: docs/accuracy.md).
    const Texels x = scaled<Bc4Eight>(v);
    const Range r = range_of(v);
    if (r.lo == r.hi) return finish_bc4(v, x, {r.lo, r.lo, 0}, true);
    return searched(v, x, r, {7, 8, 2, 32, true, 4}, 3, 2, 255);
}

Channel bc4_optimum(const std::uint8_t v[16]) {
    const Texels x = scaled<Bc4Eight>(v);
    Search eight, six;
    for (int a = 0; a < 256; ++a) {
        for (int b = 0; b < a; ++b)
            consider<Bc4Eight>(x, a, b, eight);
        for (int b = a; b < 256; ++b)
            consider<Bc4Six>(x, a, b, six);
    }
    return six.err <= eight.err ? finish_bc4(v, x, six, true) : finish_bc4(v, x, eight, false);
}

void bc4_candidates(const std::uint8_t v[16], BcQuality quality, std::vector<Channel>& out,
                    int count) {
    out.clear();
    const Channel best = bc4_search(v, quality);
    out.push_back(best);
    const Texels x = scaled<Bc4Eight>(v);
    // The neighbours of the best pair in its mode, by their own error.
    std::vector<Channel> near;
    for (int da = -1; da <= 1; ++da)
        for (int db = -1; db <= 1; ++db) {
            if (da == 0 && db == 0) continue;
            Channel c;
            c.a = std::clamp(best.a + da, 0, 255);
            c.b = std::clamp(best.b + db, 0, 255);
            c.six = best.six;
            if (c.six)
                positions<Bc4Six>(x, c);
            else
                positions<Bc4Eight>(x, c);
            near.push_back(c);
        }
    std::stable_sort(near.begin(), near.end(),
                     [](const Channel& p, const Channel& q) { return p.err < q.err; });
    for (const Channel& c : near)
        if (static_cast<int>(out.size()) < count) out.push_back(c);
}

void bc4_pack(const Channel& c, std::uint8_t out[8]) {
    int r0 = c.a, r1 = c.b;
    std::uint8_t code[16];
    if (!c.six) {
        // r0 > r1 selects 8 values; position t of (a, b) is t from r0.
        const bool swap = c.a < c.b;
        if (swap) std::swap(r0, r1);
        for (int k = 0; k < 16; ++k) {
            const int t = swap ? 7 - c.t[k] : c.t[k];
            code[k] = static_cast<std::uint8_t>(t == 0 ? 0 : t == 7 ? 1 : t + 1);
        }
        if (r0 == r1) {
            // Equal endpoints: every 8-value position is that value; the
            // 6-value mode holds it at code 0.
            for (int k = 0; k < 16; ++k)
                code[k] = 0;
        }
    } else {
        const bool swap = c.a > c.b;
        if (swap) std::swap(r0, r1);
        for (int k = 0; k < 16; ++k) {
            int t = c.t[k];
            if (t <= 5 && swap) t = 5 - t;
            // 0 and 5 are r0 and r1, 1..4 codes 2..5, 6 (the value 0) and
            // 7 (255) their own codes.
            code[k] = static_cast<std::uint8_t>(t == 0 ? 0 : t == 5 ? 1 : t <= 4 ? t + 1 : t);
        }
    }
    out[0] = static_cast<std::uint8_t>(r0);
    out[1] = static_cast<std::uint8_t>(r1);
    std::uint64_t bits = 0;
    for (int k = 0; k < 16; ++k)
        bits |= static_cast<std::uint64_t>(code[k] & 7) << (3 * k);
    for (int i = 0; i < 6; ++i)
        out[2 + i] = static_cast<std::uint8_t>(bits >> (8 * i));
}

void bc4_palette(const std::uint8_t block[8], double palette[8]) {
    const double r0 = block[0], r1 = block[1];
    palette[0] = r0;
    palette[1] = r1;
    if (block[0] > block[1]) {
        for (int i = 1; i <= 6; ++i)
            palette[i + 1] = ((7 - i) * r0 + i * r1) / 7.0;
    } else {
        for (int i = 1; i <= 4; ++i)
            palette[i + 1] = ((5 - i) * r0 + i * r1) / 5.0;
        palette[6] = 0.0;
        palette[7] = 255.0;
    }
}

void bc4_decode_block(const std::uint8_t block[8], std::uint8_t out[16], int stride) {
    // As OpenImageIO's DDS reader (bcdec): (w0 r0 + w1 r1 + 1) / 7 (or / 5).
    const int r7 = 1, r5 = 1;
    const int r0 = block[0], r1 = block[1];
    std::uint8_t p[8];
    p[0] = block[0];
    p[1] = block[1];
    if (r0 > r1) {
        for (int i = 1; i <= 6; ++i)
            p[i + 1] = static_cast<std::uint8_t>(((7 - i) * r0 + i * r1 + r7) / 7);
    } else {
        for (int i = 1; i <= 4; ++i)
            p[i + 1] = static_cast<std::uint8_t>(((5 - i) * r0 + i * r1 + r5) / 5);
        p[6] = 0;
        p[7] = 255;
    }
    std::uint64_t bits = 0;
    for (int i = 0; i < 6; ++i)
        bits |= static_cast<std::uint64_t>(block[2 + i]) << (8 * i);
    for (int k = 0; k < 16; ++k)
        out[k * stride] = p[(bits >> (3 * k)) & 7];
}

Channel green_search(const std::uint8_t v[16], BcQuality quality) {
    if (quality != BcQuality::best) return green_search_quick(v, quality);
    const Texels x = scaled<Green>(v);
    const Range r = range_of(v);
    const int lo = code_floor<Green>(r.lo), hi = std::min(63, code_floor<Green>(r.hi) + 1);
    Search s = all_starts<Green>(v, x, lo, hi, {1, 4, 1, 2, false, 0});
    window<Green>(x, s, 63);  // 4096 pairs: exhaustive
    Channel c;
    c.a = s.a;
    c.b = s.b;
    positions<Green>(x, c);
    return c;
}

Channel green_optimum(const std::uint8_t v[16]) {
    const Texels x = scaled<Green>(v);
    Search s;
    for (int a = 0; a < 64; ++a)
        for (int b = 0; b <= a; ++b)
            consider<Green>(x, a, b, s);
    Channel c;
    c.a = s.a;
    c.b = s.b;
    positions<Green>(x, c);
    return c;
}

void green_positions(const std::uint8_t v[16], Channel& c) {
    positions<Green>(scaled<Green>(v), c);
}

void green_candidates(const std::uint8_t v[16], BcQuality quality, std::vector<Channel>& out,
                      int count) {
    out.clear();
    const Channel best = green_search(v, quality);
    out.push_back(best);
    const Texels x = scaled<Green>(v);
    std::vector<Channel> near;
    for (int da = -1; da <= 1; ++da)
        for (int db = -1; db <= 1; ++db) {
            if (da == 0 && db == 0) continue;
            Channel c;
            c.a = std::clamp(best.a + da, 0, 63);
            c.b = std::clamp(best.b + db, 0, 63);
            positions<Green>(x, c);
            near.push_back(c);
        }
    std::stable_sort(near.begin(), near.end(),
                     [](const Channel& p, const Channel& q) { return p.err < q.err; });
    for (const Channel& c : near)
        if (static_cast<int>(out.size()) < count) out.push_back(c);
}

void green_pack(const Channel& c, std::uint8_t out[8]) {
    // c0 > c1 where the endpoints differ, so even a decoder that reads BC3's
    // colour block as BC1 (3 colours when c0 <= c1) sees 4 colours.
    int g0 = c.a, g1 = c.b;
    const bool swap = g0 < g1;
    if (swap) std::swap(g0, g1);
    const int c0 = g0 << 5, c1 = g1 << 5;
    out[0] = static_cast<std::uint8_t>(c0 & 0xff);
    out[1] = static_cast<std::uint8_t>(c0 >> 8);
    out[2] = static_cast<std::uint8_t>(c1 & 0xff);
    out[3] = static_cast<std::uint8_t>(c1 >> 8);
    std::uint32_t bits = 0;
    for (int k = 0; k < 16; ++k) {
        int t = swap ? 3 - c.t[k] : c.t[k];
        if (g0 == g1) t = 0;
        const std::uint32_t code = t == 0 ? 0u : t == 3 ? 1u : static_cast<std::uint32_t>(t + 1);
        bits |= code << (2 * k);
    }
    for (int i = 0; i < 4; ++i)
        out[4 + i] = static_cast<std::uint8_t>(bits >> (8 * i));
}

}  // namespace bumpkit::detail::bcn
