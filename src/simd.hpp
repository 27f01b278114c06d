// Private: run-time SIMD dispatch.
//
// A kernel body is written once as an always-inline template and compiled
// twice: once for baseline x86-64 (SSE2) and once with target("avx2"); the
// dispatcher picks one per call. Helpers called from a body must be
// BUMPKIT_INLINE so they are compiled with the caller's target. No FMA and no
// fast-math (see cmake/warnings.cmake), so both builds give identical bits.
#pragma once

#include "bumpkit/execution.hpp"

#define BUMPKIT_INLINE [[gnu::always_inline]] inline
#if defined(__x86_64__) || defined(__i386__)
#define BUMPKIT_TARGET_AVX2 __attribute__((target("avx2")))
#else
#define BUMPKIT_TARGET_AVX2
#endif

namespace bumpkit::detail {

inline bool use_avx2(SimdMode mode) noexcept {
    return mode == SimdMode::automatic && simd_available();
}

}  // namespace bumpkit::detail

#include "parallel.hpp"

/// For a lambda whose body must be compiled with its caller's target (the
/// row bodies parallel_rows_simd runs).
#define BUMPKIT_LAMBDA_INLINE __attribute__((always_inline))

namespace bumpkit::detail {

template <class Body>
BUMPKIT_TARGET_AVX2 void run_rows_avx2(const Body& body, int y0, int y1) {
    body(y0, y1);
}
template <class Body>
void run_rows_baseline(const Body& body, int y0, int y1) {
    body(y0, y1);
}

/// parallel_rows over `rows` rows of `width` pixels with the threads of
/// `exec`, the body (a BUMPKIT_LAMBDA_INLINE lambda) compiled twice,
/// baseline and AVX2, and picked by use_avx2(exec.simd). Plain loops in the
/// body are vectorized by the compiler; both builds give identical bits.
template <class Body>
void parallel_rows_simd(int rows, int width, const Execution& exec, const Body& body) {
    const bool avx2 = use_avx2(exec.simd);
    parallel_rows(rows, width, resolve_threads(exec.threads), [&](int y0, int y1) {
        if (avx2)
            run_rows_avx2(body, y0, y1);
        else
            run_rows_baseline(body, y0, y1);
    });
}

}  // namespace bumpkit::detail
