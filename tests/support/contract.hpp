// Test support: the contract every failing bumpkit run is held to, and the
// file and folder helpers the CLI tests share.
//
// A failed run must
// - exit with the documented code: 2 usage (bad options or combinations),
//   3 input (missing, unreadable or bad content), 4 output (cannot write);
// - print exactly one line on stderr, "bumpkit: error: ...", naming the
//   offending file where there is one and a cause, and nothing on stdout;
// - leave the output folder exactly as it was: no output file, no
//   ".<name>.bumpkit-tmp-*" leftovers, an existing output byte-identical.
#pragma once

#include <sys/resource.h>

#include <map>
#include <string>
#include <vector>

#include "run.hpp"

namespace bumpkit::test {

using Args = std::vector<std::string>;

/// The whole file ("" when it cannot be read).
std::string read_bytes(const std::string& path);
void write_bytes(const std::string& path, const std::string& data);

/// Case-insensitive substring test.
bool contains(const std::string& haystack, const std::string& needle);

/// Every entry of a folder (hidden ones too), name -> contents ("<dir>" for
/// folders): what a failed run must leave exactly as it was.
using Snapshot = std::map<std::string, std::string>;
Snapshot snapshot(const std::string& dir);

/// "" when equal, else which names were added, removed or changed.
std::string changes(const Snapshot& before, const Snapshot& after);

/// Names of the ".<name>.bumpkit-tmp-*" files in a folder.
std::vector<std::string> temp_files(const std::string& dir);

/// Runs every command line at once (bumpkit's start-up dominates short runs).
std::vector<RunResult> run_all(const std::vector<Args>& runs);

struct Expected {
    std::vector<int> exit_codes;      ///< the documented code (or codes, when either is defensible)
    std::vector<std::string> all_of;  ///< each must appear on stderr (case-insensitive)
    std::vector<std::string> any_of;  ///< at least one must appear (the cause), if not empty
};

/// The contract violations of one failed run ("" when there are none).
std::string contract_problems(const RunResult& r, const Expected& e);

/// Checks one failed run against the contract; reports every violation of it
/// in a single failure, with the run's stdout and stderr.
void expect_clean_failure(const RunResult& r, const Expected& e);

/// Sets a soft resource limit for this process and the children it starts,
/// and restores it on destruction.
class ScopedLimit {
public:
    ScopedLimit(int resource, rlim_t soft);
    ~ScopedLimit();
    ScopedLimit(const ScopedLimit&) = delete;
    ScopedLimit& operator=(const ScopedLimit&) = delete;
    bool ok() const { return ok_; }

private:
    int resource_;
    rlimit saved_{};
    bool ok_ = false;
};

/// True when this build runs under AddressSanitizer, whose shadow memory
/// makes address-space limits (RLIMIT_AS) meaningless.
bool under_address_sanitizer();

}  // namespace bumpkit::test
