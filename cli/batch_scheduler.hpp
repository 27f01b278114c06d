// bumpkit batch, part 2: the scheduler. A pool of workers runs jobs in order
// of their index within a memory budget; it knows nothing of files.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace bumpkit::cli {

struct JobCost {
    std::uint64_t bytes = 0;  ///< estimated peak memory of the job
    bool exclusive = false;   ///< runs alone (a large image gets every thread)
};

struct SchedulerOptions {
    int workers = 1;           ///< jobs at once
    std::uint64_t budget = 0;  ///< bytes of the running jobs at most (0 = no limit)
};

/// Starts jobs in index order, at most `workers` at once; a job waits until
/// the bytes of the running jobs plus its own fit the budget (a job alone
/// always runs, so one larger than the budget is not starved: the caller
/// refuses those from the header), and an exclusive job runs alone. `work`
/// returns false to stop: jobs not yet started are not started. Returns the
/// number of jobs started.
std::size_t run_jobs(const std::vector<JobCost>& jobs, const SchedulerOptions& options,
                     const std::function<bool(std::size_t)>& work);

}  // namespace bumpkit::cli
