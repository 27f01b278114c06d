#include "bumpkit/execution.hpp"

#include <cstdlib>
#include <cstring>
#include <thread>

namespace bumpkit {

int resolve_threads(int requested) noexcept {
    if (requested > 0) return requested;
    const unsigned hw = std::thread::hardware_concurrency();
    return hw == 0 ? 1 : static_cast<int>(hw);
}

bool simd_available() noexcept {
    static const bool available = [] {
        const char* env = std::getenv("BUMPKIT_SIMD");
        if (env != nullptr && std::strcmp(env, "off") == 0) return false;
#if defined(__x86_64__) || defined(__i386__)
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") != 0;
#else
        return false;
#endif
    }();
    return available;
}

const char* simd_path_name(SimdMode mode) noexcept {
    return mode == SimdMode::automatic && simd_available() ? "avx2" : "baseline";
}

}  // namespace bumpkit
