// The counters behind io_timings() (include/bumpkit/io_timings.hpp): an I/O
// call holds a ScopedIoTimer for its whole duration.
#pragma once

#include <chrono>

namespace bumpkit::detail {

enum class IoKind { read, write };

class ScopedIoTimer {
public:
    explicit ScopedIoTimer(IoKind kind) noexcept
        : kind_(kind), start_(std::chrono::steady_clock::now()) {}
    ~ScopedIoTimer();
    ScopedIoTimer(const ScopedIoTimer&) = delete;
    ScopedIoTimer& operator=(const ScopedIoTimer&) = delete;

private:
    IoKind kind_;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace bumpkit::detail
