// bumpkit batch, part 3: what it says. Progress lines, the --json report and
// the --emit-ninja file.
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>
#include <vector>

#include "bumpkit/status.hpp"
#include "manifest.hpp"

namespace bumpkit::cli {

struct Outcome {
    enum class State { not_run, done, skipped, failed } state = State::not_run;
    Status status;
    double seconds = 0;
    std::vector<std::string> summaries;
};

/// One line per file on a pipe or file; a bar with a rate and ETA on a
/// terminal. Thread-safe.
class Progress {
public:
    Progress(std::size_t total, bool quiet);
    void done(const ManifestEntry& e, const Outcome& o);
    double seconds() const;

private:
    std::mutex m_;
    std::size_t total_, count_ = 0;
    bool quiet_, tty_;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

/// Per-file status, timings and stage reports.
std::string json_report(const std::vector<ManifestEntry>& entries,
                        const std::vector<Outcome>& outcomes, double seconds);

/// A word for a POSIX shell: as is when safe, else single-quoted.
std::string shell_quote(const std::string& s);

/// One Ninja edge: the output, every file the command reads, the command.
struct NinjaEdge {
    std::string output;
    std::vector<std::string> inputs;
    std::string command;
    std::vector<std::string> implicit_outputs;  ///< further files the command writes
};

/// A Ninja file with one edge per output: the files each edge reads are its
/// inputs, `binary` and `module` (the OpenImageIO module file, when not
/// empty: a rebuilt module can change the outputs) implicit inputs of every
/// edge, and `restat = 1`, so an
/// edge whose command finds its output up to date (--if-changed) leaves it
/// untouched and nothing downstream runs. Paths Ninja cannot express (a
/// newline, a carriage return or '|') are a usage error naming the path.
Result<std::string> ninja_file(const std::vector<NinjaEdge>& edges, const std::string& binary,
                               const std::string& module = {});

}  // namespace bumpkit::cli
