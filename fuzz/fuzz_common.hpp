// Shared bits of the libFuzzer harnesses (see fuzz/README.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace bumpkit::fuzz {

/// The input as a string.
inline std::string text(const std::uint8_t* data, std::size_t size) {
    return std::string(reinterpret_cast<const char*>(data), size);
}

/// Splits at '\n' (the last piece may be empty).
inline std::vector<std::string> lines(const std::string& s) {
    std::vector<std::string> out(1);
    for (const char c : s) {
        if (c == '\n')
            out.emplace_back();
        else
            out.back() += c;
    }
    return out;
}

/// Stops the run (libFuzzer reports it as a crash with the input) when a
/// promise of the code under test is broken.
#define BUMPKIT_FUZZ_CHECK(cond)       \
    do {                               \
        if (!(cond)) __builtin_trap(); \
    } while (0)

}  // namespace bumpkit::fuzz
