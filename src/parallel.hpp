// Private: row-range parallelism shared by every kernel.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace bumpkit::detail {

/// Minimum work per task, in pixels: small enough to balance two cores,
/// large enough that scheduling costs nothing (about 16k pixels).
inline constexpr long kGrainPixels = 16384;

/// Calls fn(begin, end) over [0, rows) on up to `threads` threads (the
/// caller's thread is one of them), in chunks of at least kGrainPixels and
/// about 8 chunks per thread, so per-chunk setup (scratch rows) is amortized
/// and uneven rows still balance. fn must be safe to call concurrently on
/// disjoint ranges; results then do not depend on the thread count. An
/// exception of fn on any thread (std::bad_alloc) stops the work and is
/// rethrown here, on the caller's thread; when a thread cannot be started
/// the others do its share.
template <class Fn>
void parallel_rows(int rows, int width, int threads, Fn&& fn) {
    if (rows <= 0) return;
    const int min_rows = static_cast<int>(std::max<long>(1, kGrainPixels / std::max(width, 1)));
    const int max_workers = std::clamp(threads, 1, (rows + min_rows - 1) / min_rows);
    const int grain = std::max(min_rows, (rows + 8 * max_workers - 1) / (8 * max_workers));
    const int chunks = (rows + grain - 1) / grain;
    const int workers = std::clamp(threads, 1, chunks);
    if (workers == 1) {
        fn(0, rows);
        return;
    }
    std::atomic<int> next{0};
    std::mutex failed_mutex;
    std::exception_ptr failed;  // the first exception of any thread (out of memory)
    auto work = [&] {
        try {
            for (int c = next.fetch_add(1); c < chunks; c = next.fetch_add(1)) {
                const int begin = c * grain;
                fn(begin, std::min(rows, begin + grain));
            }
        } catch (...) {
            next = chunks;  // the others stop after their current chunk
            const std::lock_guard<std::mutex> lock(failed_mutex);
            if (!failed) failed = std::current_exception();
        }
    };
    {
        std::vector<std::jthread> pool;
        try {
            pool.reserve(static_cast<std::size_t>(workers - 1));
            for (int i = 1; i < workers; ++i)
                pool.emplace_back(work);
        } catch (const std::exception&) {
            // No thread (an address-space limit): the threads that started,
            // and this one, do all the work.
        }
        work();
    }  // joins the pool
    if (failed) std::rethrow_exception(failed);
}

}  // namespace bumpkit::detail
