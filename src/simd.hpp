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
