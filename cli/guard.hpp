// Process-level safety nets of the CLI (one instance, in main).
#pragma once

namespace bumpkit::cli {

/// While alive:
/// - stderr filter: some libraries print their own diagnostics to stderr
///   (libpng: "libpng error: IDAT: CRC error") next to the error OIIO then
///   returns, which bumpkit reports as its one line. fd 2 becomes a pipe; a
///   thread forwards every line except that known library noise.
/// - SIGINT, SIGTERM, SIGHUP: temporary files of writes in progress are
///   removed, then the signal's default action runs (exit code 128 + signal).
/// - SIGXFSZ is ignored, so a file size limit makes a write fail with EFBIG,
///   reported as an output error instead of killing the process.
/// - exit() called from inside a library while a subcommand runs: temporary
///   files are removed and the exit code becomes 5 (internal) with one line.
class ProcessGuard {
public:
    ProcessGuard();
    ~ProcessGuard();
    ProcessGuard(const ProcessGuard&) = delete;
    ProcessGuard& operator=(const ProcessGuard&) = delete;

    /// Marks the subcommand as running / finished (for the exit() net).
    static void running(bool on) noexcept;
};

}  // namespace bumpkit::cli
