// bumpkit: content hashes of the bytes a run reads.
//
// A build step's key is made of what can change an output's bytes, and the
// content of every file read is part of it. The hash is XXH3-64 (xxHash), at
// memory speed; it is for change detection, not for security.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "bumpkit/status.hpp"

namespace bumpkit {

/// XXH3-64 of `size` bytes (seed 0).
[[nodiscard]] std::uint64_t content_hash(const void* data, std::size_t size) noexcept;

/// Incremental form of content_hash: the same value for the same bytes,
/// however they are split across update() calls.
class ContentHasher {
public:
    ContentHasher();
    ~ContentHasher();
    ContentHasher(const ContentHasher&) = delete;
    ContentHasher& operator=(const ContentHasher&) = delete;
    void update(const void* data, std::size_t size) noexcept;
    [[nodiscard]] std::uint64_t digest() const noexcept;

private:
    void* state_;
};

/// content_hash of a whole file's bytes, read in blocks (no size limit).
Result<std::uint64_t> hash_file(const std::string& path);

/// 16 lower-case hex digits.
std::string hash_hex(std::uint64_t h);

}  // namespace bumpkit
