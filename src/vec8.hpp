// Private: 8-lane float / int vectors for the fused shading kernels.
//
// GCC/clang vector extensions, not intrinsics: a kernel written with these
// types is an always-inline template compiled twice (simd.hpp), and the
// compiler lowers each operation for the caller's target: one ymm operation
// in the AVX2 build, two xmm operations in the baseline build. Every
// operation is one IEEE operation per lane (no FMA: -ffp-contract=off), so
// both builds give identical bits.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>

#include "simd.hpp"

// The helpers take and return 32-byte vectors; they are always inlined, so
// the ABI note GCC gives for a baseline-target function does not apply. GCC
// reports it at the end of the translation unit, so the suppression is not
// popped: include this header only from the kernels' own .cpp files.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace bumpkit::detail::v8 {

constexpr int kLanes = 8;
// The alignment is explicit: without it a baseline translation unit gives
// these types 16-byte alignment (structs holding them, heap containers)
// while the AVX2 code in the same unit loads them with 32-byte aligned
// instructions.
typedef float F __attribute__((vector_size(32), aligned(32)));
typedef std::int32_t I __attribute__((vector_size(32), aligned(32)));
typedef std::uint32_t U __attribute__((vector_size(32), aligned(32)));
static_assert(alignof(F) == 32 && alignof(I) == 32 && alignof(U) == 32);

BUMPKIT_INLINE F splat(float x) {
    return F{x, x, x, x, x, x, x, x};
}
BUMPKIT_INLINE I splati(std::int32_t x) {
    return I{x, x, x, x, x, x, x, x};
}
BUMPKIT_INLINE U splatu(std::uint32_t x) {
    return U{x, x, x, x, x, x, x, x};
}
BUMPKIT_INLINE F load(const float* p) {
    F r;
    std::memcpy(&r, p, sizeof r);
    return r;
}
BUMPKIT_INLINE I loadi(const std::int32_t* p) {
    I r;
    std::memcpy(&r, p, sizeof r);
    return r;
}
BUMPKIT_INLINE U loadu(const std::uint32_t* p) {
    U r;
    std::memcpy(&r, p, sizeof r);
    return r;
}
BUMPKIT_INLINE void store(float* p, F v) {
    std::memcpy(p, &v, sizeof v);
}

BUMPKIT_INLINE F as_f(I v) {
    return std::bit_cast<F>(v);
}
BUMPKIT_INLINE I as_i(F v) {
    return std::bit_cast<I>(v);
}

BUMPKIT_INLINE I as_i(U v) {
    return std::bit_cast<I>(v);
}
BUMPKIT_INLINE U as_u(I v) {
    return std::bit_cast<U>(v);
}

/// m ? a : b per lane (m: all ones or all zeros, from a comparison).
BUMPKIT_INLINE F select(I m, F a, F b) {
    return as_f((as_i(a) & m) | (as_i(b) & ~m));
}
/// std::max(0.0f, x): 0 for NaN.
BUMPKIT_INLINE F max0(F x) {
    return select(x > 0.0f, x, F{});
}
/// std::max(a, b) as the standard writes it: (a < b) ? b : a.
BUMPKIT_INLINE F maxv(F a, F b) {
    return select(a < b, b, a);
}
BUMPKIT_INLINE F sqrt(F x) {
    F r;
    for (int i = 0; i < kLanes; ++i)
        r[i] = __builtin_sqrtf(x[i]);
    return r;
}
/// Truncation toward zero (static_cast<int32_t>).
BUMPKIT_INLINE I to_int(F x) {
    return __builtin_convertvector(x, I);
}
BUMPKIT_INLINE F to_float(I x) {
    return __builtin_convertvector(x, F);
}
/// t[idx[i]] per lane (scalar loads; the table is small and hot).
BUMPKIT_INLINE F gather(const float* t, I idx) {
    F r;
    for (int i = 0; i < kLanes; ++i)
        r[i] = t[idx[i]];
    return r;
}
BUMPKIT_INLINE F gather(const float* t, U idx) {
    F r;
    for (int i = 0; i < kLanes; ++i)
        r[i] = t[idx[i]];
    return r;
}

/// Reads 8 interleaved pairs (16 floats) from `in` into planes.
BUMPKIT_INLINE void load_pairs(const float* in, F& a, F& b) {
    const F v0 = load(in), v1 = load(in + 8);
#if defined(__clang__)
    a = __builtin_shufflevector(v0, v1, 0, 2, 4, 6, 8, 10, 12, 14);
    b = __builtin_shufflevector(v0, v1, 1, 3, 5, 7, 9, 11, 13, 15);
#else
    a = __builtin_shuffle(v0, v1, I{0, 2, 4, 6, 8, 10, 12, 14});
    b = __builtin_shuffle(v0, v1, I{1, 3, 5, 7, 9, 11, 13, 15});
#endif
}

/// Reads 8 RGB pixels interleaved (24 floats) from `in` into planes.
BUMPKIT_INLINE void load_rgb(const float* in, F& r, F& g, F& b) {
    const F v0 = load(in), v1 = load(in + 8), v2 = load(in + 16);
#if defined(__clang__)
    r = __builtin_shufflevector(__builtin_shufflevector(v0, v1, 0, 3, 6, 9, 12, 15, 0, 0), v2, 0, 1,
                                2, 3, 4, 5, 10, 13);
    g = __builtin_shufflevector(__builtin_shufflevector(v0, v1, 1, 4, 7, 10, 13, 0, 0, 0), v2, 0, 1,
                                2, 3, 4, 8, 11, 14);
    b = __builtin_shufflevector(__builtin_shufflevector(v0, v1, 2, 5, 8, 11, 14, 0, 0, 0), v2, 0, 1,
                                2, 3, 4, 9, 12, 15);
#else
    r = __builtin_shuffle(__builtin_shuffle(v0, v1, I{0, 3, 6, 9, 12, 15, 0, 0}), v2,
                          I{0, 1, 2, 3, 4, 5, 10, 13});
    g = __builtin_shuffle(__builtin_shuffle(v0, v1, I{1, 4, 7, 10, 13, 0, 0, 0}), v2,
                          I{0, 1, 2, 3, 4, 8, 11, 14});
    b = __builtin_shuffle(__builtin_shuffle(v0, v1, I{2, 5, 8, 11, 14, 0, 0, 0}), v2,
                          I{0, 1, 2, 3, 4, 9, 12, 15});
#endif
}

/// Writes 8 RGB pixels interleaved (24 floats) to `out`.
BUMPKIT_INLINE void store_rgb(float* out, F r, F g, F b) {
#if defined(__clang__)
    const F o0 = __builtin_shufflevector(__builtin_shufflevector(r, g, 0, 8, 0, 1, 9, 0, 2, 10), b,
                                         0, 1, 8, 3, 4, 9, 6, 7);
    const F o1 = __builtin_shufflevector(__builtin_shufflevector(r, g, 0, 3, 11, 0, 4, 12, 0, 5), b,
                                         10, 1, 2, 11, 4, 5, 12, 7);
    const F o2 = __builtin_shufflevector(__builtin_shufflevector(r, g, 13, 0, 6, 14, 0, 7, 15, 0),
                                         b, 0, 13, 2, 3, 14, 5, 6, 15);
#else
    // Lane j of output vector k is sample 8k + j: pixel (8k + j) / 3,
    // channel (8k + j) % 3.
    const F rg0 = __builtin_shuffle(r, g, I{0, 8, 0, 1, 9, 0, 2, 10});
    const F o0 = __builtin_shuffle(rg0, b, I{0, 1, 8, 3, 4, 9, 6, 7});
    const F rg1 = __builtin_shuffle(r, g, I{0, 3, 11, 0, 4, 12, 0, 5});
    const F o1 = __builtin_shuffle(rg1, b, I{10, 1, 2, 11, 4, 5, 12, 7});
    const F rg2 = __builtin_shuffle(r, g, I{13, 0, 6, 14, 0, 7, 15, 0});
    const F o2 = __builtin_shuffle(rg2, b, I{0, 13, 2, 3, 14, 5, 6, 15});
#endif
    store(out, o0);
    store(out + 8, o1);
    store(out + 16, o2);
}

// 4 doubles (the geometry buffer's exact-enough double path): one ymm
// register in the AVX2 build.
typedef double D4 __attribute__((vector_size(32), aligned(32)));
typedef std::int64_t L4 __attribute__((vector_size(32), aligned(32)));

typedef float F4 __attribute__((vector_size(16), aligned(16)));
typedef std::int32_t I4 __attribute__((vector_size(16)));
/// D4 to 4 floats (rounded) or to 4 int32 (truncated).
BUMPKIT_INLINE F4 to_f4(D4 x) {
    return __builtin_convertvector(x, F4);
}
BUMPKIT_INLINE I4 to_i4(D4 x) {
    return __builtin_convertvector(x, I4);
}
BUMPKIT_INLINE D4 dsplat(double x) {
    return D4{x, x, x, x};
}
BUMPKIT_INLINE D4 dselect(L4 m, D4 a, D4 b) {
    return std::bit_cast<D4>((std::bit_cast<L4>(a) & m) | (std::bit_cast<L4>(b) & ~m));
}
BUMPKIT_INLINE D4 dsqrt(D4 x) {
    D4 r;
    for (int i = 0; i < 4; ++i)
        r[i] = __builtin_sqrt(x[i]);
    return r;
}
BUMPKIT_INLINE D4 dfloor(D4 x) {
    D4 r;
    for (int i = 0; i < 4; ++i)
        r[i] = __builtin_floor(x[i]);
    return r;
}
BUMPKIT_INLINE D4 dabs(D4 x) {
    return std::bit_cast<D4>(std::bit_cast<L4>(x) & ~std::bit_cast<L4>(dsplat(-0.0)));
}

}  // namespace bumpkit::detail::v8
