#ifndef BUMPKIT_BCN_SEARCH_BODY
// The fast and default searches of the one-channel blocks (bc4, BC3's green)
// and the row encoder of bc4, bc5 and bc3n, on 16 int16 lanes, in two builds
// picked per call by Execution::simd (simd.hpp): integer arithmetic only,
// so both give the same bytes.
//
// The body below (#else branch) is compiled twice: this file includes
// itself once inside a target("avx2") region, the 16 lanes in one ymm
// register, and once for baseline x86-64, in two xmm registers. Only
// pointers and scalars cross into either build (clang refuses 32-byte
// vectors across target boundaries), and everything inside has internal
// linkage, so no AVX2 code can be merged into a baseline function.
//
// A block is 16 texels scaled by S (35 for bc4, whose palettes divide by 7
// and 5; 3 for green): every palette value is then an integer, each texel's
// nearest palette position an integer division (by a 16-bit reciprocal and
// one correction: exact, ties to the lower value), and errors exact int32
// sums.
//
// Search (per mode, `Effort`): four starts that put the block's lowest and
// highest values k1 and k2 steps inside the palette's ends, evaluated
// together, each refined in lockstep by least squares against the positions
// it chose (rounded to the nearest codes; the four starts' pairs evaluated
// in one call, four pairs sharing one reduction), then a climb of each
// endpoint from the best (only the neighbours not seen yet). Early-outs:
// blocks whose range fits 8 consecutive values are exact at once; the
// six-value mode (0 and 255 added) is searched only for blocks within 32 of
// 0 or 255, and there only from the most promising of its starts.
#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "bcn_internal.hpp"
#include "simd.hpp"

#define BUMPKIT_BCN_SEARCH_BODY
// The searches' larger steps are calls (inlined everywhere, the code outgrows
// the caches); only references and scalars cross them, within one target.
#define BUMPKIT_BCN_CALL [[gnu::noinline]]
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
namespace bumpkit::detail::bcn::avx2 {
namespace {
// 16 int16 lanes in one ymm register.
struct V {
    __m256i v;
};
BUMPKIT_INLINE V splat(int x) {
    return {_mm256_set1_epi16(static_cast<short>(x))};
}
BUMPKIT_INLINE V lanes() {
    return {_mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)};
}
BUMPKIT_INLINE V load_u8(const std::uint8_t* p) {
    return {_mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)))};
}
BUMPKIT_INLINE void store(std::int16_t* p, V a) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), a.v);
}
BUMPKIT_INLINE V add(V a, V b) {
    return {_mm256_add_epi16(a.v, b.v)};
}
BUMPKIT_INLINE V sub(V a, V b) {
    return {_mm256_sub_epi16(a.v, b.v)};
}
BUMPKIT_INLINE V mul(V a, V b) {
    return {_mm256_mullo_epi16(a.v, b.v)};
}
BUMPKIT_INLINE V mulhi_u(V a, V b) {
    return {_mm256_mulhi_epu16(a.v, b.v)};
}
BUMPKIT_INLINE V gt(V a, V b) {
    return {_mm256_cmpgt_epi16(a.v, b.v)};
}
BUMPKIT_INLINE V eq(V a, V b) {
    return {_mm256_cmpeq_epi16(a.v, b.v)};
}
BUMPKIT_INLINE V band(V a, V b) {
    return {_mm256_and_si256(a.v, b.v)};
}
BUMPKIT_INLINE V bor(V a, V b) {
    return {_mm256_or_si256(a.v, b.v)};
}
BUMPKIT_INLINE V bandnot(V a, V b) {  // ~a & b
    return {_mm256_andnot_si256(a.v, b.v)};
}
BUMPKIT_INLINE V select(V m, V a, V b) {
    return {_mm256_blendv_epi8(b.v, a.v, m.v)};
}
BUMPKIT_INLINE V vmin(V a, V b) {
    return {_mm256_min_epi16(a.v, b.v)};
}
BUMPKIT_INLINE V vmax(V a, V b) {
    return {_mm256_max_epi16(a.v, b.v)};
}
BUMPKIT_INLINE std::int32_t reduce(__m256i s) {
    __m128i r = _mm_add_epi32(_mm256_castsi256_si128(s), _mm256_extracti128_si256(s, 1));
    r = _mm_add_epi32(r, _mm_shuffle_epi32(r, 0x4e));
    r = _mm_add_epi32(r, _mm_shuffle_epi32(r, 0xb1));
    return _mm_cvtsi128_si32(r);
}
BUMPKIT_INLINE std::int32_t dot(V a, V b) {
    return reduce(_mm256_madd_epi16(a.v, b.v));
}
BUMPKIT_INLINE std::uint32_t sum_squares(V d) {
    return static_cast<std::uint32_t>(dot(d, d));
}
BUMPKIT_INLINE std::int32_t sum(V a) {
    return dot(a, splat(1));
}
/// The four dot products a_i . b_i at once.
BUMPKIT_INLINE void dot4(V a0, V b0, V a1, V b1, V a2, V b2, V a3, V b3, std::int32_t out[4]) {
    const __m256i p =
        _mm256_hadd_epi32(_mm256_madd_epi16(a0.v, b0.v), _mm256_madd_epi16(a1.v, b1.v));
    const __m256i q =
        _mm256_hadd_epi32(_mm256_madd_epi16(a2.v, b2.v), _mm256_madd_epi16(a3.v, b3.v));
    const __m256i r = _mm256_hadd_epi32(p, q);
    const __m128i s = _mm_add_epi32(_mm256_castsi256_si128(r), _mm256_extracti128_si256(r, 1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), s);
}
BUMPKIT_INLINE int lane_min(V a) {
    __m128i m = _mm_min_epi16(_mm256_castsi256_si128(a.v), _mm256_extracti128_si256(a.v, 1));
    m = _mm_min_epi16(m, _mm_shuffle_epi32(m, 0x4e));
    m = _mm_min_epi16(m, _mm_shuffle_epi32(m, 0xb1));
    m = _mm_min_epi16(m, _mm_shufflelo_epi16(m, 0xb1));
    return static_cast<std::int16_t>(_mm_cvtsi128_si32(m));
}
BUMPKIT_INLINE int lane_max(V a) {
    return -lane_min(sub(splat(0), a));
}
}  // namespace
#include "bcn_search.cpp"  // NOLINT(bugprone-suspicious-include): the body, AVX2 build
}  // namespace bumpkit::detail::bcn::avx2
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

namespace bumpkit::detail::bcn::baseline {
namespace {
// 16 int16 lanes in two xmm registers.
struct V {
    __m128i lo, hi;
};
BUMPKIT_INLINE V splat(int x) {
    const __m128i s = _mm_set1_epi16(static_cast<short>(x));
    return {s, s};
}
BUMPKIT_INLINE V lanes() {
    return {_mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7), _mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15)};
}
BUMPKIT_INLINE V load_u8(const std::uint8_t* p) {
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    return {_mm_unpacklo_epi8(b, _mm_setzero_si128()), _mm_unpackhi_epi8(b, _mm_setzero_si128())};
}
BUMPKIT_INLINE void store(std::int16_t* p, V a) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), a.lo);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p + 8), a.hi);
}
#define BUMPKIT_BCN_OP(name, intrinsic)                        \
    BUMPKIT_INLINE V name(V a, V b) {                          \
        return {intrinsic(a.lo, b.lo), intrinsic(a.hi, b.hi)}; \
    }
BUMPKIT_BCN_OP(add, _mm_add_epi16)
BUMPKIT_BCN_OP(sub, _mm_sub_epi16)
BUMPKIT_BCN_OP(mul, _mm_mullo_epi16)
BUMPKIT_BCN_OP(mulhi_u, _mm_mulhi_epu16)
BUMPKIT_BCN_OP(gt, _mm_cmpgt_epi16)
BUMPKIT_BCN_OP(eq, _mm_cmpeq_epi16)
BUMPKIT_BCN_OP(band, _mm_and_si128)
BUMPKIT_BCN_OP(bor, _mm_or_si128)
BUMPKIT_BCN_OP(bandnot, _mm_andnot_si128)
BUMPKIT_BCN_OP(vmin, _mm_min_epi16)
BUMPKIT_BCN_OP(vmax, _mm_max_epi16)
#undef BUMPKIT_BCN_OP
BUMPKIT_INLINE V select(V m, V a, V b) {
    return bor(band(m, a), bandnot(m, b));
}
BUMPKIT_INLINE std::int32_t reduce(__m128i r) {
    r = _mm_add_epi32(r, _mm_shuffle_epi32(r, 0x4e));
    r = _mm_add_epi32(r, _mm_shuffle_epi32(r, 0xb1));
    return _mm_cvtsi128_si32(r);
}
BUMPKIT_INLINE std::int32_t dot(V a, V b) {
    return reduce(_mm_add_epi32(_mm_madd_epi16(a.lo, b.lo), _mm_madd_epi16(a.hi, b.hi)));
}
BUMPKIT_INLINE std::uint32_t sum_squares(V d) {
    return static_cast<std::uint32_t>(dot(d, d));
}
BUMPKIT_INLINE std::int32_t sum(V a) {
    return dot(a, splat(1));
}
/// The four dot products a_i . b_i at once.
BUMPKIT_INLINE void dot4(V a0, V b0, V a1, V b1, V a2, V b2, V a3, V b3, std::int32_t out[4]) {
    auto madd = [](V a, V b) BUMPKIT_LAMBDA_INLINE {
        return _mm_add_epi32(_mm_madd_epi16(a.lo, b.lo), _mm_madd_epi16(a.hi, b.hi));
    };
    const __m128i m0 = madd(a0, b0), m1 = madd(a1, b1), m2 = madd(a2, b2), m3 = madd(a3, b3);
    // Transpose and add: lane i of the result is the sum of m_i.
    const __m128i t0 = _mm_add_epi32(_mm_unpacklo_epi32(m0, m1), _mm_unpackhi_epi32(m0, m1));
    const __m128i t1 = _mm_add_epi32(_mm_unpacklo_epi32(m2, m3), _mm_unpackhi_epi32(m2, m3));
    const __m128i s = _mm_add_epi32(_mm_unpacklo_epi64(t0, t1), _mm_unpackhi_epi64(t0, t1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), s);
}
BUMPKIT_INLINE int lane_min(V a) {
    __m128i m = _mm_min_epi16(a.lo, a.hi);
    m = _mm_min_epi16(m, _mm_shuffle_epi32(m, 0x4e));
    m = _mm_min_epi16(m, _mm_shuffle_epi32(m, 0xb1));
    m = _mm_min_epi16(m, _mm_shufflelo_epi16(m, 0xb1));
    return static_cast<std::int16_t>(_mm_cvtsi128_si32(m));
}
BUMPKIT_INLINE int lane_max(V a) {
    return -lane_min(sub(splat(0), a));
}
}  // namespace
#include "bcn_search.cpp"  // NOLINT(bugprone-suspicious-include): the body, baseline build
}  // namespace bumpkit::detail::bcn::baseline
#undef BUMPKIT_BCN_SEARCH_BODY

namespace bumpkit::detail::bcn {

Channel bc4_search_quick(const std::uint8_t v[16], BcQuality quality) {
    Channel c;
    baseline::bc4_block(v, quality, &c);
    return c;
}

Channel green_search_quick(const std::uint8_t v[16], BcQuality quality) {
    Channel c;
    baseline::green_block(v, quality, &c);
    return c;
}

void encode_rows(const RowJob& job, int by0, int by1, SimdMode simd) {
    if (use_avx2(simd))
        avx2::rows(&job, by0, by1);
    else
        baseline::rows(&job, by0, by1);
}

}  // namespace bumpkit::detail::bcn

#else  // BUMPKIT_BCN_SEARCH_BODY: the body, inside the namespace of one build

namespace {

// Palette models: N + 1 evenly spaced values between the endpoints (t =
// 0..N), optionally 0 and 255 (t = N + 1, N + 2); codes 0..kMax expand to
// 8-bit values by value().
struct Eight {
    static constexpr int N = 7, S = 35, kMax = 255;
    static constexpr bool kExtras = false;
    static constexpr bool kFourRoundings = false;
    static int value(int c) noexcept { return c; }
};
struct Six {
    static constexpr int N = 5, S = 35, kMax = 255;
    static constexpr bool kExtras = true;
    static constexpr bool kFourRoundings = false;
    static int value(int c) noexcept { return c; }
};
struct Green {
    static constexpr int N = 3, S = 3, kMax = 63;
    static constexpr bool kExtras = false;
    static constexpr bool kFourRoundings = true;
    static int value(int c) noexcept { return expand6(c); }
};

struct Block {
    V x;   ///< S * v
    V x2;  ///< 2 S v
};

template <int S>
BUMPKIT_INLINE Block scaled(V v) {
    Block b;
    b.x = mul(v, splat(S));
    b.x2 = add(b.x, b.x);
    return b;
}

/// Endpoints a <= b (codes) and the error of their best positions.
struct Fit {
    int a = 0, b = 0;
    std::uint32_t err = 0xffffffffu;
};

// 65536 / k for the doubled scaled steps k = 2 d (d at most 7 * 255), so
// that no evaluation waits on an integer division.
struct Reciprocals {
    std::uint16_t r[2 * 7 * 255 + 1];
    constexpr Reciprocals() : r() {  // r[0] = 0 (d = 0)
        for (int k = 2; k <= 2 * 7 * 255; ++k)
            r[k] = static_cast<std::uint16_t>(65536 / k);
    }
};
constexpr Reciprocals kReciprocals{};

// Each texel's nearest position for endpoints a <= b: t = floor((2 (X - Sa)
// + d - 1) / 2d) for the scaled step d (ties to the lower value), by a
// multiply with the 16-bit reciprocal, which is at most one low, and one
// correction; then 0 or 255 where nearer. Returns the texels' differences
// to their palette values (scaled), whose squares sum to the error.
template <class M>
BUMPKIT_INLINE V assign_diff(const Block& x, int a, int b, V& t) {
    const int va = M::value(a), vb = M::value(b);
    const int d = (M::S / M::N) * (vb - va);  // scaled step
    // No branch: for d = 0 the reciprocal is 0 and the cap 0 makes n = 0.
    const V num = vmax(sub(x.x2, splat(2 * M::S * va - d + 1)), splat(0));
    const V t0 = mulhi_u(num, splat(kReciprocals.r[2 * d]));
    const V one = splat(1);
    const V n =
        vmin(sub(t0, gt(add(num, one), mul(add(t0, one), splat(2 * d)))), splat(d > 0 ? M::N : 0));
    const V diff = sub(x.x, add(splat(M::S * va), mul(n, splat(d))));
    if constexpr (!M::kExtras) {
        t = n;
        return diff;
    } else {
        const V ramp = vmax(diff, sub(splat(0), diff));
        const V to_top = sub(splat(M::S * 255), x.x);
        const V extra = vmin(x.x, to_top);
        const V use = gt(ramp, extra);
        // N + 1: the value 0 (nearer than 255), N + 2: 255
        const V which = add(splat(M::N + 1), bandnot(gt(to_top, x.x), splat(1)));
        t = select(use, which, n);
        return vmin(ramp, extra);
    }
}

template <class M>
BUMPKIT_INLINE std::uint32_t assign(const Block& x, int a, int b, V& t) {
    return sum_squares(assign_diff<M>(x, a, b, t));
}

// Four pairs (clamped, ordered) at once: one reduction for the four errors.
template <class M>
BUMPKIT_BCN_CALL void evaluate4(const Block& x, const int* as, const int* bs, Fit* out,
                                V* ts = nullptr) {
    V d[4], t;
    for (int i = 0; i < 4; ++i) {
        const int a0 = std::min(std::max(as[i], 0), M::kMax),
                  b0 = std::min(std::max(bs[i], 0), M::kMax);
        const int a = std::min(a0, b0), b = std::max(a0, b0);
        out[i].a = a;
        out[i].b = b;
        d[i] = assign_diff<M>(x, a, b, t);
        if (ts) ts[i] = t;
    }
    std::int32_t e[4];
    dot4(d[0], d[0], d[1], d[1], d[2], d[2], d[3], d[3], e);
    for (int i = 0; i < 4; ++i)
        out[i].err = static_cast<std::uint32_t>(e[i]);
}

template <class M>
BUMPKIT_BCN_CALL Fit evaluate(const Block& x, int a, int b) {
    a = std::clamp(a, 0, M::kMax);
    b = std::clamp(b, 0, M::kMax);
    if (a > b) std::swap(a, b);
    V t;
    return {a, b, assign<M>(x, a, b, t)};
}

template <class M>
BUMPKIT_INLINE bool consider(const Block& x, int a, int b, Fit& best) {
    const Fit f = evaluate<M>(x, a, b);
    if (f.err < best.err) {
        best = f;
        return true;
    }
    return false;
}

// The first of `n` candidates with the lowest error, if below best's
// (evaluated before any is compared, so the evaluations overlap).
BUMPKIT_INLINE int take_best_index(const Fit* f, int n, std::uint32_t e) {
    int k = -1;
    for (int i = 0; i < n; ++i)
        if (f[i].err < e) {
            e = f[i].err;
            k = i;
        }
    return k;
}
BUMPKIT_INLINE bool take_best(const Fit* f, int n, Fit& best) {
    int k = -1;
    std::uint32_t e = best.err;
    for (int i = 0; i < n; ++i)
        if (f[i].err < e) {
            e = f[i].err;
            k = i;
        }
    if (k < 0) return false;
    best = f[k];
    return true;
}

template <class M>
BUMPKIT_INLINE int code_floor(double value) {
    const double c = M::kMax == 255 ? value : value * M::kMax / 255.0;
    return static_cast<int>(std::floor(std::clamp(c, 0.0, static_cast<double>(M::kMax))));
}

// Least-squares endpoints (8-bit values) for the positions of `f`, over the
// texels on the ramp: X = alpha + delta t with alpha = S va and delta =
// (S / N) (vb - va).
struct Effort {
    int reach;       ///< spacings N down to N - reach
    int iterations;  ///< least-squares rounds per start
    int rounds;      ///< climbing rounds
};

// The default search (measured against the exhaustive optimum:
// docs/accuracy.md): four starts (spacings 7, 6 twice, 5 centred), up to 4
// least-squares rounds each, up to 6 climbing rounds.
constexpr Effort kDefault{2, 4, 6};
// BC3's green: three starts (spacings 3, 2 twice), four roundings a round.
constexpr Effort kGreen{1, 4, 2};
constexpr int kGate = 32;  ///< six-value mode for blocks within this of 0 or 255

template <class M>
BUMPKIT_BCN_CALL bool least_squares_t(const Block& x, const V& ft, double& fa, double& fb) {
    V on = splat(-1);
    if constexpr (M::kExtras) on = gt(splat(M::N + 1), ft);
    const V t = band(ft, on), xs = band(x.x, on);
    std::int32_t sums[4];  // t, t^2, x, t x over the ramp's texels
    dot4(t, splat(1), t, t, xs, splat(1), t, xs, sums);
    const double n = M::kExtras ? -sum(on) : 16;
    const double st = sums[0], stt = sums[1], sx = sums[2], stx = sums[3];
    const double den = n * stt - st * st;
    if (!(den > 0)) return false;
    const double delta = (n * stx - st * sx) / den;
    const double alpha = (sx - delta * st) / n;
    constexpr double inv_s = 1.0 / M::S, n_over_s = static_cast<double>(M::N) / M::S;
    fa = alpha * inv_s;
    fb = fa + delta * n_over_s;
    return std::isfinite(fa) && std::isfinite(fb);
}

// Re-fits each start's endpoints to the positions they give (least
// squares), rounded to the nearest codes, until that no longer lowers the
// error or `iterations` rounds: the `n` starts (at most 4) in lockstep, the
// round's pairs evaluated together.
template <class M>
BUMPKIT_BCN_CALL void refine(const Block& x, Fit* starts, V* ts, int n, int iterations) {
    bool live[4] = {false, false, false, false};
    for (int i = 0; i < n; ++i)
        live[i] = true;
    for (int it = 0; it < iterations; ++it) {
        int as[4] = {}, bs[4] = {}, idx[4], m = 0;
        for (int i = 0; i < n; ++i) {
            if (!live[i] || starts[i].err == 0) {
                live[i] = false;
                continue;
            }
            double fa = 0, fb = 0;
            if (!least_squares_t<M>(x, ts[i], fa, fb)) {
                live[i] = false;
                continue;
            }
            const int a = code_floor<M>(fa + 0.5 * 255.0 / M::kMax),
                      b = code_floor<M>(fb + 0.5 * 255.0 / M::kMax);
            if (std::min(a, b) == starts[i].a && std::max(a, b) == starts[i].b) {
                live[i] = false;  // converged
                continue;
            }
            as[m] = a;
            bs[m] = b;
            idx[m++] = i;
        }
        if (m == 0) return;
        Fit f[4];
        V t[4];
        evaluate4<M>(x, as, bs, f, t);
        for (int k = 0; k < m; ++k) {
            const int i = idx[k];
            if (f[k].err < starts[i].err) {
                starts[i] = f[k];
                ts[i] = t[k];
            } else {
                live[i] = false;
            }
        }
    }
}

// As refine, but each round tries the four roundings of the least-squares
// pair (floor and ceiling of each endpoint), the best of them kept: BC3's
// 6-bit green codes are coarse enough that this matters (default within
// 2.9% of the optimum on wooden_planks_nm's Y, against 3.9% for nearest).
template <class M>
BUMPKIT_BCN_CALL void refine_four(const Block& x, Fit* starts, V* ts, int n, int iterations) {
    bool live[4];
    int prev[4][2];  // the last round's roundings (floors), per start
    for (int i = 0; i < n; ++i) {
        live[i] = true;
        prev[i][0] = prev[i][1] = -1;
    }
    for (int it = 0; it < iterations; ++it) {
        bool any = false;
        for (int i = 0; i < n; ++i) {
            if (!live[i] || starts[i].err == 0) {
                live[i] = false;
                continue;
            }
            double fa = 0, fb = 0;
            if (!least_squares_t<M>(x, ts[i], fa, fb)) {
                live[i] = false;
                continue;
            }
            const int a0 = code_floor<M>(fa), b0 = code_floor<M>(fb);
            if (a0 == prev[i][0] && b0 == prev[i][1]) {
                // The same four pairs as the last round, whose best this is.
                live[i] = false;
                continue;
            }
            prev[i][0] = a0;
            prev[i][1] = b0;
            const int as[4] = {a0, a0, a0 + 1, a0 + 1}, bs[4] = {b0, b0 + 1, b0, b0 + 1};
            Fit f[4];
            V t[4];
            evaluate4<M>(x, as, bs, f, t);
            const int k = take_best_index(f, 4, starts[i].err);
            live[i] = k >= 0;
            if (k >= 0) {
                starts[i] = f[k];
                ts[i] = t[k];
            }
            any = any || live[i];
        }
        if (!any) return;
    }
}

// Moves each endpoint by one code while that lowers the error.
template <class M>
BUMPKIT_BCN_CALL void climb(const Block& x, Fit& best, int rounds) {
    int pa = -1000, pb = -1000;  // the previous round's centre
    for (int r = 0; r < rounds && best.err > 0; ++r) {
        const int a = best.a, b = best.b;
        // The eight neighbours; those next to the previous centre were
        // evaluated in the previous round and none beat the present best.
        const int as[8] = {a - 1, a - 1, a - 1, a, a, a + 1, a + 1, a + 1};
        const int bs[8] = {b - 1, b, b + 1, b - 1, b + 1, b - 1, b, b + 1};
        // The others, in order, four to a call.
        int ua[8] = {}, ub[8] = {}, m = 0;
        for (int i = 0; i < 8; ++i)
            if (std::abs(as[i] - pa) > 1 || std::abs(bs[i] - pb) > 1) {
                ua[m] = as[i];
                ub[m++] = bs[i];
            }
        Fit f[8];
        for (int k = 0; k < m; k += 4)
            evaluate4<M>(x, ua + k, ub + k, f + k);
        pa = a;
        pb = b;
        if (!take_best(f, m, best)) return;
    }
}

// Starts with the values lo, hi (8-bit) k1 and k2 steps inside the ends,
// m = N - k1 - k2 steps apart (the centred split only, for spare > 1).
template <class M>
BUMPKIT_BCN_CALL Fit all_starts(const Block& x, int lo, int hi, const Effort& e) {
    const double vlo = M::value(lo), vhi = M::value(hi);
    const int min_m = std::max(1, M::N - e.reach);
    int as[4] = {}, bs[4] = {}, n = 0;
    for (int m = M::N; m >= min_m && n < 4; --m) {
        const int spare = M::N - m;
        for (int k1 = 0; k1 <= spare && n < 4; ++k1) {
            if (spare > 1 && k1 != spare / 2) continue;
            const int k2 = spare - k1;
            const double d = (vhi - vlo) / m;
            as[n] = code_floor<M>(vlo - k1 * d + 0.5 * 255.0 / M::kMax);
            bs[n++] = code_floor<M>(vhi + k2 * d + 0.5 * 255.0 / M::kMax);
        }
    }
    Fit starts[4];
    V ts[4];
    evaluate4<M>(x, as, bs, starts, ts);
    if constexpr (M::kFourRoundings)
        refine_four<M>(x, starts, ts, n, e.iterations);
    else
        refine<M>(x, starts, ts, n, e.iterations);
    Fit best;
    for (int i = 0; i < n; ++i)
        if (starts[i].err < best.err) best = starts[i];
    climb<M>(x, best, e.rounds);
    return best;
}

struct Range {
    int lo, hi, lo_inner, hi_inner;  ///< inner: without the values 0 and 255
};

BUMPKIT_INLINE Range range_of(V v) {
    Range r{lane_min(v), lane_max(v), 0, 0};
    const V ext = bor(eq(v, splat(0)), eq(v, splat(255)));
    r.lo_inner = lane_min(select(ext, splat(255), v));
    r.hi_inner = lane_max(select(ext, splat(0), v));
    if (r.lo_inner > r.hi_inner) r.lo_inner = r.hi_inner = r.lo;
    return r;
}

// Six-value starts: the ramp spans the values left when the lowest values up
// to the widest gap below 128 go to the extra 0, and (or) the highest from
// the widest gap above 127 to 255; each of these (at most 4) ranges probed
// with one least-squares round, the full search for the best.
BUMPKIT_BCN_CALL Fit six_search(const Block& x, const V& v, const Effort& e) {
    // Sorted by rank: texel k goes to the count of texels below it (ties by
    // index), computed 16 at a time.
    std::int16_t in[16], rank[16], s[16];
    store(in, v);
    V r = splat(0);
    const V index = lanes();
    for (int k = 0; k < 16; ++k) {
        // lanes above texel k, or equal and later
        const V above = bor(gt(v, splat(in[k])), band(eq(v, splat(in[k])), gt(index, splat(k))));
        r = sub(r, above);
    }
    store(rank, r);
    for (int k = 0; k < 16; ++k)
        s[rank[k]] = in[k];
    int bottom[2] = {0, 0}, top[2] = {0, 0}, nb = 1, nt = 1;
    int gap = 0;
    for (int c = 1; c < 16 && s[c - 1] <= 127; ++c)
        if (s[c] - s[c - 1] > gap) {
            gap = s[c] - s[c - 1];
            bottom[1] = c;
            nb = 2;
        }
    gap = 0;
    for (int c = 1; c < 16 && s[16 - c] >= 128; ++c)
        if (s[16 - c] - s[15 - c] > gap) {
            gap = s[16 - c] - s[15 - c];
            top[1] = c;
            nt = 2;
        }
    // Each cut's ramp probed by its range and one least-squares round; the
    // full search for the most promising.
    int los[4] = {}, his[4] = {}, count = 0;
    for (int i = 0; i < nb; ++i)
        for (int j = 0; j < nt; ++j) {
            if (bottom[i] + top[j] >= 16) continue;
            int lo = s[bottom[i]], hi = s[15 - top[j]];
            if (i == 0 && j == 0) {
                // No cut: leave out exact 0 and 255 only.
                int k0 = 0, k1 = 15;
                while (k0 < 15 && s[k0] == 0)
                    ++k0;
                while (k1 > k0 && s[k1] == 255)
                    --k1;
                lo = s[k0];
                hi = s[k1];
            }
            los[count] = lo;
            his[count++] = hi;
        }
    Fit probe[4];
    V ts[4];
    evaluate4<Six>(x, los, his, probe, ts);
    refine<Six>(x, probe, ts, count, 1);
    int c = 0;
    for (int k = 1; k < count; ++k)
        if (probe[k].err < probe[c].err) c = k;
    return all_starts<Six>(x, los[c], his[c], e);
}

template <class M>
BUMPKIT_INLINE Channel to_channel(const Block& x, const Fit& f, bool six) {
    V ft;
    assign<M>(x, f.a, f.b, ft);
    Channel c;
    c.a = f.a;
    c.b = f.b;
    c.six = six;
    c.err = f.err;
    std::int16_t t[16];
    store(t, ft);
    for (int k = 0; k < 16; ++k)
        c.t[k] = static_cast<std::uint8_t>(t[k]);
    return c;
}

/// A search's result: endpoints a <= b and the mode.
struct Found {
    Fit f;
    bool six = false;
};

// Packs 16 codes of `bits` bits each (the lanes of `codes`) into `bytes` bytes.
BUMPKIT_INLINE void pack_codes(V codes, int bits, std::uint8_t* out, int bytes) {
    std::int16_t c[16];
    store(c, codes);
    std::uint64_t word = 0;
    for (int k = 0; k < 16; ++k)
        word |= static_cast<std::uint64_t>(c[k]) << (bits * k);
    for (int i = 0; i < bytes; ++i)
        out[i] = static_cast<std::uint8_t>(word >> (8 * i));
}

// A bc4 block (as bc4_pack): eight values with r0 = b > r1 = a, position t
// of b at 7 - t from r0; six values with r0 = a <= r1 = b.
BUMPKIT_INLINE void pack_bc4(const Block& x, const Found& r, std::uint8_t out[8]) {
    V t, code;
    if (!r.six) {
        assign<Eight>(x, r.f.a, r.f.b, t);
        const V tp = sub(splat(7), t);
        code = select(eq(tp, splat(0)), splat(0),
                      select(eq(tp, splat(7)), splat(1), add(tp, splat(1))));
        if (r.f.a == r.f.b) code = splat(0);
        out[0] = static_cast<std::uint8_t>(r.f.b);
        out[1] = static_cast<std::uint8_t>(r.f.a);
    } else {
        assign<Six>(x, r.f.a, r.f.b, t);
        code = select(
            gt(t, splat(5)), t,
            select(eq(t, splat(0)), splat(0), select(eq(t, splat(5)), splat(1), add(t, splat(1)))));
        out[0] = static_cast<std::uint8_t>(r.f.a);
        out[1] = static_cast<std::uint8_t>(r.f.b);
    }
    pack_codes(code, 3, out + 2, 6);
}

// BC3's colour block (as green_pack): c0 = b << 5 > c1 = a << 5, position t
// of b at 3 - t from c0.
BUMPKIT_INLINE void pack_green(const Block& x, const Fit& f, std::uint8_t out[8]) {
    V t;
    assign<Green>(x, f.a, f.b, t);
    const V tp = sub(splat(3), t);
    V code =
        select(eq(tp, splat(0)), splat(0), select(eq(tp, splat(3)), splat(1), add(tp, splat(1))));
    if (f.a == f.b) code = splat(0);
    const int c0 = f.b << 5, c1 = f.a << 5;
    out[0] = static_cast<std::uint8_t>(c0 & 0xff);
    out[1] = static_cast<std::uint8_t>(c0 >> 8);
    out[2] = static_cast<std::uint8_t>(c1 & 0xff);
    out[3] = static_cast<std::uint8_t>(c1 >> 8);
    pack_codes(code, 2, out + 4, 4);
}

BUMPKIT_INLINE Found search_bc4(const Block& x, V v, BcQuality quality) {
    const int lo = lane_min(v), hi = lane_max(v);
    Fit eight;
    if (hi - lo <= 7) {
        // 8 consecutive values hold every texel exactly.
        const int a = std::min(lo, 255 - 7);
        consider<Eight>(x, a, a + 7, eight);
        return {eight, false};
    }
    if (quality == BcQuality::fast) {
        // The range's ends; the six-value mode for blocks holding 0 or 255.
        consider<Eight>(x, lo, hi, eight);
        if ((lo != 0 && hi != 255) || eight.err == 0) return {eight, false};
        const Range r = range_of(v);
        Fit six;
        consider<Six>(x, r.lo_inner, r.hi_inner, six);
        return six.err < eight.err ? Found{six, true} : Found{eight, false};
    }
    eight = all_starts<Eight>(x, lo, hi, kDefault);
    if (eight.err == 0 || (lo > kGate && hi < 255 - kGate)) return {eight, false};
    const Fit six = six_search(x, v, kDefault);
    return six.err < eight.err ? Found{six, true} : Found{eight, false};
}

BUMPKIT_INLINE Fit search_green(const Block& x, V v, BcQuality quality) {
    const int lo = code_floor<Green>(lane_min(v)),
              hi = std::min(63, code_floor<Green>(lane_max(v)) + 1);
    Fit f;
    if (quality == BcQuality::fast)
        consider<Green>(x, lo, hi, f);
    else
        f = all_starts<Green>(x, lo, hi, kGreen);
    return f;
}

// Rows [by0, by1) of blocks.
BUMPKIT_INLINE void rows_impl(const RowJob& j, int by0, int by1) {
    const ByteImageView& im = j.image;
    const int bw = (im.width + 3) / 4;
    const int n = j.format == BcFormat::bc4 ? 1 : 2;
    const int bytes = j.format == BcFormat::bc4 ? 8 : 16;
    for (int by = by0; by < by1; ++by) {
        const std::uint8_t* rows[4];
        for (int r = 0; r < 4; ++r)
            rows[r] = im.data + static_cast<std::ptrdiff_t>(std::min(4 * by + r, im.height - 1)) *
                                    im.row_stride;
        const int ch = im.channels;
        for (int bx = 0; bx < bw; ++bx) {
            alignas(16) std::uint8_t v[2][16];
            if (4 * bx + 3 < im.width) {
                const std::ptrdiff_t at = static_cast<std::ptrdiff_t>(4 * bx) * ch;
                for (int r = 0; r < 4; ++r)
                    for (int i = 0; i < 4; ++i)
                        for (int c = 0; c < n; ++c)
                            v[c][4 * r + i] = rows[r][at + i * ch + c];
            } else {
                // The right edge: the last column repeated.
                for (int r = 0; r < 4; ++r)
                    for (int i = 0; i < 4; ++i) {
                        const int px = std::min(4 * bx + i, im.width - 1);
                        const std::uint8_t* p = rows[r] + static_cast<std::ptrdiff_t>(px) * ch;
                        for (int c = 0; c < n; ++c)
                            v[c][4 * r + i] = p[c];
                    }
            }
            std::uint8_t* out =
                j.out + (static_cast<std::size_t>(by) * static_cast<std::size_t>(bw) +
                         static_cast<std::size_t>(bx)) *
                            static_cast<std::size_t>(bytes);
            const V x = load_u8(v[0]);
            const Block bx35 = scaled<35>(x);
            pack_bc4(bx35, search_bc4(bx35, x, j.quality), out);
            if (j.format == BcFormat::bc5) {
                const V y = load_u8(v[1]);
                const Block by35 = scaled<35>(y);
                pack_bc4(by35, search_bc4(by35, y, j.quality), out + 8);
            } else if (j.format == BcFormat::bc3n) {
                const V y = load_u8(v[1]);
                const Block by3 = scaled<3>(y);
                pack_green(by3, search_green(by3, y, j.quality), out + 8);
            }
        }
    }
}

}  // namespace

// The entry points of this build (no vector crosses them).
void rows(const RowJob* j, int by0, int by1) {
    rows_impl(*j, by0, by1);
}
void bc4_block(const std::uint8_t v[16], BcQuality quality, Channel* out) {
    const V x = load_u8(v);
    const Block b = scaled<35>(x);
    const Found r = search_bc4(b, x, quality);
    *out = r.six ? to_channel<Six>(b, r.f, true) : to_channel<Eight>(b, r.f, false);
}
void green_block(const std::uint8_t v[16], BcQuality quality, Channel* out) {
    const V x = load_u8(v);
    const Block b = scaled<3>(x);
    *out = to_channel<Green>(b, search_green(b, x, quality), false);
}

#endif  // BUMPKIT_BCN_SEARCH_BODY
