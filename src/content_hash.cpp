// Content hashes (XXH3-64 through libxxhash).
#include "bumpkit/content_hash.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <xxhash.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace bumpkit {

std::uint64_t content_hash(const void* data, std::size_t size) noexcept {
    return XXH3_64bits(data, size);
}

ContentHasher::ContentHasher() : state_(XXH3_createState()) {
    if (state_) XXH3_64bits_reset(static_cast<XXH3_state_t*>(state_));
}

ContentHasher::~ContentHasher() {
    XXH3_freeState(static_cast<XXH3_state_t*>(state_));
}

void ContentHasher::update(const void* data, std::size_t size) noexcept {
    if (state_) XXH3_64bits_update(static_cast<XXH3_state_t*>(state_), data, size);
}

std::uint64_t ContentHasher::digest() const noexcept {
    return state_ ? XXH3_64bits_digest(static_cast<const XXH3_state_t*>(state_)) : 0;
}

Result<std::uint64_t> hash_file(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Status::error(ErrorCode::input, "hash", path, std::strerror(errno));
    ContentHasher hasher;
    std::vector<unsigned char> block(1 << 20);
    for (;;) {
        const ssize_t n = ::read(fd, block.data(), block.size());
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            const int err = errno;
            ::close(fd);
            return Status::error(ErrorCode::input, "hash", path, std::strerror(err));
        }
        if (n == 0) break;
        hasher.update(block.data(), static_cast<std::size_t>(n));
    }
    ::close(fd);
    return hasher.digest();
}

std::string hash_hex(std::uint64_t h) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

}  // namespace bumpkit
