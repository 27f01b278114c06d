// Private: row-range parallelism shared by every kernel.
#pragma once

#include <algorithm>
#include <atomic>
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
/// disjoint ranges; results then do not depend on the thread count.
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
    auto work = [&] {
        for (int c = next.fetch_add(1); c < chunks; c = next.fetch_add(1)) {
            const int begin = c * grain;
            fn(begin, std::min(rows, begin + grain));
        }
    };
    std::vector<std::jthread> pool;
    pool.reserve(static_cast<std::size_t>(workers - 1));
    for (int i = 1; i < workers; ++i)
        pool.emplace_back(work);
    work();
}

}  // namespace bumpkit::detail
