// Process-level safety nets of the CLI (one instance, in main).
#pragma once

#include <string>

#include "bumpkit/status.hpp"

namespace bumpkit::cli {

/// While alive:
/// - closed standard streams: any of fds 0, 1, 2 closed at start is opened on
///   /dev/null first, so no file the run opens becomes "standard error"
///   (library messages would land inside an output image) or "standard
///   output". stdout_closed_at_start() tells a write to "-" to fail instead.
/// - stderr filter: some libraries print their own diagnostics to stderr
///   (libpng: "libpng error: IDAT: CRC error") next to the error OIIO then
///   returns, which bumpkit reports as its one line. fd 2 becomes a pipe; a
///   thread (64 KiB stack) forwards every line except that known library
///   noise. When the thread cannot start (an address-space limit), the run
///   goes on without the filter.
/// - SIGPIPE is ignored: a write to a closed pipe fails with EPIPE, reported
///   as an output error (image data to "-"), or ignored (messages: a batch
///   whose stderr reader went away still finishes every file).
/// - every terminating signal that can be caught and is not ignored at start
///   (SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM,
///   SIGPROF, SIGXCPU, SIGIO, SIGPWR, SIGSTKFLT, real-time signals, and the
///   faults SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGSYS, SIGTRAP, SIGABRT unless a
///   sanitizer handles them): temporary files of writes in progress are
///   removed, then the signal's default action runs (exit code 128 + signal).
/// - SIGXFSZ is ignored, so a file size limit makes a write fail with EFBIG,
///   reported as an output error instead of killing the process.
/// - exit() called from inside a library while a subcommand runs: temporary
///   files are removed and the exit code becomes 5 (internal) with one line.
/// - an exception escaping a thread (std::terminate): temporary files are
///   removed; out of memory is exit 3 naming current_file(), anything else
///   exit 5, each with one line.
class ProcessGuard {
public:
    ProcessGuard();
    ~ProcessGuard();
    ProcessGuard(const ProcessGuard&) = delete;
    ProcessGuard& operator=(const ProcessGuard&) = delete;

    /// Marks the subcommand as running / finished (for the exit() net).
    static void running(bool on) noexcept;
};

/// True when standard output was closed when the process started (it is
/// /dev/null now): image data for "-" has nowhere to go.
bool stdout_closed_at_start() noexcept;

/// The file this thread is working on (the first stage's input), named by
/// errors that have no file of their own: out of memory.
void set_current_file(const std::string& path);
std::string current_file();

/// Out of memory: one code everywhere, input (3), as for an image refused
/// from its header by --max-memory; names current_file().
Status out_of_memory();

}  // namespace bumpkit::cli
