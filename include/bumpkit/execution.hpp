// bumpkit: how an algorithm may use the machine.
#pragma once

#include "bumpkit/enum_names.hpp"

namespace bumpkit {

/// Which instruction set the kernels may use. `automatic` picks AVX2 when the
/// CPU has it; `off` forces the baseline x86-64 (SSE2) build of the same
/// kernels. Both produce bit-identical results (no FMA contraction, no
/// fast-math), which the tests check.
enum class SimdMode { automatic, off };

template <>
struct EnumNames<SimdMode> {
    static constexpr std::array<std::pair<SimdMode, std::string_view>, 2> table{{
        {SimdMode::automatic, "auto"},
        {SimdMode::off, "off"},
    }};
};

/// Threads and SIMD for one call. Results are identical for every setting.
struct Execution {
    int threads = 0;  ///< 0 = all hardware threads
    SimdMode simd = SimdMode::automatic;
};

/// Threads a call with this setting will use (>= 1).
int resolve_threads(int requested) noexcept;

/// True when the running CPU supports AVX2 and the environment variable
/// BUMPKIT_SIMD is not "off".
bool simd_available() noexcept;

/// Name of the code path a call with `mode` takes here: "avx2" or "baseline".
const char* simd_path_name(SimdMode mode) noexcept;

}  // namespace bumpkit
