// bumpkit batch: the scheduler (see batch_scheduler.hpp).
#include "batch_scheduler.hpp"

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace bumpkit::cli {

std::size_t run_jobs(const std::vector<JobCost>& jobs, const SchedulerOptions& options,
                     const std::function<bool(std::size_t)>& work) {
    std::mutex m;
    std::condition_variable cv;
    std::uint64_t in_use = 0;
    int running = 0;
    bool exclusive = false;
    bool stop = false;
    std::size_t next = 0, started = 0;

    auto worker = [&] {
        for (;;) {
            std::size_t i;
            {
                std::unique_lock<std::mutex> lock(m);
                // Jobs start in index order: the next job waits for its room
                // and no later job overtakes it.
                cv.wait(lock, [&] {
                    if (stop || next >= jobs.size()) return true;
                    const JobCost& c = jobs[next];
                    if (exclusive) return false;
                    if (c.exclusive) return running == 0;
                    return options.budget == 0 || running == 0 ||
                           in_use + c.bytes <= options.budget;
                });
                if (stop || next >= jobs.size()) return;
                i = next++;
                ++running;
                ++started;
                in_use += jobs[i].bytes;
                exclusive = jobs[i].exclusive;
            }
            cv.notify_all();  // the next job may fit beside this one
            const bool go_on = work(i);
            {
                std::lock_guard<std::mutex> lock(m);
                --running;
                in_use -= jobs[i].bytes;
                if (jobs[i].exclusive) exclusive = false;
                if (!go_on) stop = true;
            }
            cv.notify_all();
        }
    };
    const int n = std::max(1, std::min<int>(options.workers, static_cast<int>(jobs.size())));
    std::vector<std::thread> pool;
    for (int j = 1; j < n; ++j)
        pool.emplace_back(worker);
    worker();
    for (auto& t : pool)
        t.join();
    return started;
}

}  // namespace bumpkit::cli
