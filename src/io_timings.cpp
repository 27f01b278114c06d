// Process-wide I/O time counters (see io_timings.hpp).
#include "bumpkit/io_timings.hpp"

#include <atomic>

#include "io_timings.hpp"

namespace bumpkit {
namespace {

// Nanoseconds and call counts; relaxed: they are totals, read at the end.
std::atomic<std::uint64_t> read_ns{0}, write_ns{0}, read_calls{0}, write_calls{0};

}  // namespace

detail::ScopedIoTimer::~ScopedIoTimer() {
    const auto ns = static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                   std::chrono::steady_clock::now() - start_)
                                                   .count());
    if (kind_ == IoKind::read) {
        read_ns.fetch_add(ns, std::memory_order_relaxed);
        read_calls.fetch_add(1, std::memory_order_relaxed);
    } else {
        write_ns.fetch_add(ns, std::memory_order_relaxed);
        write_calls.fetch_add(1, std::memory_order_relaxed);
    }
}

IoTimings io_timings() noexcept {
    IoTimings t;
    t.read_seconds = static_cast<double>(read_ns.load(std::memory_order_relaxed)) * 1e-9;
    t.write_seconds = static_cast<double>(write_ns.load(std::memory_order_relaxed)) * 1e-9;
    t.reads = read_calls.load(std::memory_order_relaxed);
    t.writes = write_calls.load(std::memory_order_relaxed);
    return t;
}

}  // namespace bumpkit
