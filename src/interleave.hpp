// Private: planar <-> interleaved RGB, the steps the compiler does not
// vectorize well (stores fall back to one pextrw per sample, stride-3 float
// loads to 2-lane vectors).
//
// interleave3 writes out[3x + c] = plane_c[x]. The AVX2 build uses SSSE3
// byte shuffles (9 pshufb + 6 por per 8 u16 or 16 u8 pixels); the baseline
// build a plain loop. Integer copies, so both give identical bytes.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "simd.hpp"

namespace bumpkit::detail {

template <class T>
BUMPKIT_INLINE void interleave3_scalar(const T* __restrict r, const T* __restrict g,
                                       const T* __restrict b, T* __restrict out, int begin,
                                       int end) {
    for (int x = begin; x < end; ++x) {
        out[3 * x + 0] = r[x];
        out[3 * x + 1] = g[x];
        out[3 * x + 2] = b[x];
    }
}

#if defined(__x86_64__) || defined(__i386__)
// pshufb masks: for output vector v (0..2) and source plane c (0..2), byte i
// of v takes byte mask[v][c][i] of the plane's 16-byte block (0x80 = zero).
template <int SampleBytes>
constexpr std::array<std::array<std::array<std::uint8_t, 16>, 3>, 3> interleave_masks() {
    std::array<std::array<std::array<std::uint8_t, 16>, 3>, 3> m{};
    for (auto& v : m)
        for (auto& c : v)
            for (auto& byte : c)
                byte = 0x80;
    constexpr int per_vector = 16 / SampleBytes;  // samples in one 16-byte vector
    for (int k = 0; k < 3 * per_vector; ++k) {    // k-th interleaved sample
        const int pixel = k / 3, channel = k % 3, v = k / per_vector, pos = k % per_vector;
        for (int byte = 0; byte < SampleBytes; ++byte)
            m[static_cast<std::size_t>(v)][static_cast<std::size_t>(channel)]
             [static_cast<std::size_t>(pos * SampleBytes + byte)] =
                 static_cast<std::uint8_t>(pixel * SampleBytes + byte);
    }
    return m;
}

// Not inlined: GCC refuses to inline an AVX2 function into a default-target
// one, and one call per row costs nothing. With `stream`, the 16-byte blocks
// are written with non-temporal stores (no read-for-ownership, no cache
// pollution): worth it for outputs far larger than the caches.
template <class T>
BUMPKIT_TARGET_AVX2 void interleave3_avx2(const T* __restrict r, const T* __restrict g,
                                          const T* __restrict b, T* __restrict out, int w,
                                          bool stream) {
    static constexpr auto masks = interleave_masks<sizeof(T)>();
    constexpr int step = 16 / static_cast<int>(sizeof(T));
    __m128i m[3][3];
    for (std::size_t v = 0; v < 3; ++v)
        for (std::size_t c = 0; c < 3; ++c)
            m[v][c] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(masks[v][c].data()));
    int x = 0;
    if (stream) {  // scalar head up to a 16-byte aligned destination
        while (x < w && (reinterpret_cast<std::uintptr_t>(out + 3 * x) & 15) != 0)
            ++x;
        interleave3_scalar(r, g, b, out, 0, x);
    }
    for (; x + step <= w; x += step) {
        const __m128i pr = _mm_loadu_si128(reinterpret_cast<const __m128i*>(r + x));
        const __m128i pg = _mm_loadu_si128(reinterpret_cast<const __m128i*>(g + x));
        const __m128i pb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + x));
        auto* dst = reinterpret_cast<__m128i*>(out + 3 * x);
        for (std::size_t v = 0; v < 3; ++v) {
            const __m128i o = _mm_or_si128(
                _mm_or_si128(_mm_shuffle_epi8(pr, m[v][0]), _mm_shuffle_epi8(pg, m[v][1])),
                _mm_shuffle_epi8(pb, m[v][2]));
            if (stream)
                _mm_stream_si128(dst + v, o);
            else
                _mm_storeu_si128(dst + v, o);
        }
    }
    if (stream) _mm_sfence();  // order the streamed stores before any later ones
    interleave3_scalar(r, g, b, out, x, w);
}
#endif

#if defined(__x86_64__) || defined(__i386__)
// Floats, 8 pixels per step: the inverse of deinterleave3_avx2 (permute each
// plane into place, then two blends per output vector).
BUMPKIT_TARGET_AVX2 inline void interleave3_f32_avx2(const float* __restrict r,
                                                     const float* __restrict g,
                                                     const float* __restrict b,
                                                     float* __restrict out, int w, bool stream) {
    // Output vector k lane j holds sample 8k + j of the interleaved sequence:
    // pixel (8k + j) / 3, channel (8k + j) % 3.
    const __m256i pr = _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5);
    const __m256i pg = _mm256_setr_epi32(5, 0, 3, 6, 1, 4, 7, 2);
    const __m256i pb = _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7);
    int x = 0;
    if (stream) {  // scalar head up to a 32-byte aligned destination
        while (x < w && (reinterpret_cast<std::uintptr_t>(out + 3 * x) & 31) != 0)
            ++x;
        interleave3_scalar(r, g, b, out, 0, x);
    }
    for (; x + 8 <= w; x += 8) {
        const __m256 vr = _mm256_permutevar8x32_ps(_mm256_loadu_ps(r + x), pr);
        const __m256 vg = _mm256_permutevar8x32_ps(_mm256_loadu_ps(g + x), pg);
        const __m256 vb = _mm256_permutevar8x32_ps(_mm256_loadu_ps(b + x), pb);
        const __m256 o0 = _mm256_blend_ps(_mm256_blend_ps(vr, vg, 0x92), vb, 0x24);
        const __m256 o1 = _mm256_blend_ps(_mm256_blend_ps(vb, vr, 0x92), vg, 0x24);
        const __m256 o2 = _mm256_blend_ps(_mm256_blend_ps(vg, vb, 0x92), vr, 0x24);
        if (stream) {
            _mm256_stream_ps(out + 3 * x, o0);
            _mm256_stream_ps(out + 3 * x + 8, o1);
            _mm256_stream_ps(out + 3 * x + 16, o2);
        } else {
            _mm256_storeu_ps(out + 3 * x, o0);
            _mm256_storeu_ps(out + 3 * x + 8, o1);
            _mm256_storeu_ps(out + 3 * x + 16, o2);
        }
    }
    interleave3_scalar(r, g, b, out, x, w);  // callers fence after the last streamed row
}
#endif

/// out[3x + c] = plane_c[x] for x in [0, w). `stream` is a hint (AVX2 build).
template <bool Avx2, class T>
BUMPKIT_INLINE void interleave3(const T* r, const T* g, const T* b, T* out, int w, bool stream) {
#if defined(__x86_64__) || defined(__i386__)
    if constexpr (Avx2 && std::is_same_v<T, float>) {
        interleave3_f32_avx2(r, g, b, out, w, stream);
        return;
    } else if constexpr (Avx2) {
        interleave3_avx2(r, g, b, out, w, stream);
        return;
    }
#endif
    (void)stream;
    interleave3_scalar(r, g, b, out, 0, w);
}

// --- interleaved float RGB -> planes -----------------------------------------

BUMPKIT_INLINE void deinterleave3_scalar(const float* __restrict in, float* __restrict x,
                                         float* __restrict y, float* __restrict z, int begin,
                                         int end) {
    for (int i = begin; i < end; ++i) {
        x[i] = in[3 * i];
        y[i] = in[3 * i + 1];
        z[i] = in[3 * i + 2];
    }
}

#if defined(__x86_64__) || defined(__i386__)
// 8 pixels per step: two blends gather each plane's lanes, one permute
// orders them (GCC only uses 2-lane vectors for stride-3 loads).
BUMPKIT_TARGET_AVX2 inline void deinterleave3_avx2(const float* __restrict in, float* __restrict x,
                                                   float* __restrict y, float* __restrict z,
                                                   int n) {
    const __m256i px = _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5);
    const __m256i py = _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6);
    const __m256i pz = _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7);
    int i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256 v0 = _mm256_loadu_ps(in + 3 * i);
        const __m256 v1 = _mm256_loadu_ps(in + 3 * i + 8);
        const __m256 v2 = _mm256_loadu_ps(in + 3 * i + 16);
        const __m256 tx = _mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x92), v2, 0x24);
        const __m256 ty = _mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x24), v2, 0x49);
        const __m256 tz = _mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x49), v2, 0x92);
        _mm256_storeu_ps(x + i, _mm256_permutevar8x32_ps(tx, px));
        _mm256_storeu_ps(y + i, _mm256_permutevar8x32_ps(ty, py));
        _mm256_storeu_ps(z + i, _mm256_permutevar8x32_ps(tz, pz));
    }
    deinterleave3_scalar(in, x, y, z, i, n);
}
#endif

/// plane_c[i] = in[3i + c] for i in [0, n).
template <bool Avx2>
BUMPKIT_INLINE void deinterleave3(const float* in, float* x, float* y, float* z, int n) {
#if defined(__x86_64__) || defined(__i386__)
    if constexpr (Avx2) {
        deinterleave3_avx2(in, x, y, z, n);
        return;
    }
#endif
    deinterleave3_scalar(in, x, y, z, 0, n);
}

}  // namespace bumpkit::detail
