// Test support: run the bumpkit binary and capture what it did.
#pragma once

#include <sys/types.h>

#include <functional>
#include <string>
#include <vector>

namespace bumpkit::test {

struct RunResult {
    int exit_code = -1;  ///< exit status, or 128 + signal when killed
    std::string out;     ///< stdout
    std::string err;     ///< stderr
};

/// Runs the bumpkit executable under test (BUMPKIT_EXE) with `args`, no
/// shell involved. `stdin_data` is piped to its standard input.
RunResult run_bumpkit(const std::vector<std::string>& args, const std::string& stdin_data = {});

/// How run_bumpkit_io sets up one standard stream of the child.
enum class Stream {
    pipe,    ///< a pipe to the test (stdin: gets `stdin_data`; stdout, stderr: captured)
    closed,  ///< not open at all in the child
    broken,  ///< a pipe whose reader is already gone: every write fails with EPIPE
};

struct RunIo {
    Stream in = Stream::pipe, out = Stream::pipe, err = Stream::pipe;
    std::string stdin_data;
    long out_keep_bytes = -1;  ///< the reader closes stdout after this many bytes (head -c)
    int err_keep_lines = -1;   ///< the reader closes stderr after this many lines (head -n)
    /// An address-space limit (RLIMIT_AS, bytes) for the child alone; 0: none.
    /// (A ScopedLimit would also bind the test process, whose own threads
    /// may need more.)
    unsigned long long address_space = 0;
    /// Called once with the child's pid right after it started (from the
    /// calling thread, before any output is read).
    std::function<void(pid_t)> on_start;
};

/// run_bumpkit with the child's standard streams set up as `io` says. The
/// child starts with every signal at its default action.
RunResult run_bumpkit_io(const std::vector<std::string>& args, const RunIo& io);

/// A fresh empty directory under the test temp folder, removed at exit.
std::string temp_dir(const std::string& name);

/// Path of a file in the project's testdata/ folder.
std::string testdata(const std::string& relative);

/// Number of lines in `s` (a trailing newline does not start a line).
int line_count(const std::string& s);

}  // namespace bumpkit::test
