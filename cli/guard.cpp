#include "guard.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <new>
#include <string>

#include "bumpkit/io.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit::cli {
namespace {

bool g_stdout_closed = false;
int g_real_stderr = -1;
int g_pipe_write = -1;
pthread_t g_forwarder{};
bool g_forwarder_started = false;
std::atomic<bool> g_running{false};
std::atomic<bool> g_drained{false};

std::mutex g_file_mutex;
std::string g_last_file;                  // the file any thread set last
thread_local std::string t_current_file;  // the file this thread works on

// Any of 0, 1, 2 that is closed is opened on /dev/null (open() takes the
// lowest free descriptor, so in this order each lands on its own number).
// Returns which were closed, bit k for fd k.
unsigned reopen_closed_standard_fds() {
    unsigned closed = 0;
    for (int fd = 0; fd <= 2; ++fd) {
        if (::fcntl(fd, F_GETFD) != -1 || errno != EBADF) continue;
        closed |= 1u << fd;
        const int null = ::open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
        if (null >= 0 && null != fd) {
            ::dup2(null, fd);
            ::close(null);
        }
    }
    return closed;
}

bool is_library_noise(const std::string& line) {
    return line.rfind("libpng error: ", 0) == 0 || line.rfind("libpng warning: ", 0) == 0;
}

void write_all(int fd, const char* p, std::size_t n) {
    while (n > 0) {
        const ssize_t k = ::write(fd, p, n);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return;  // a broken stderr (EPIPE): the message is lost, the run goes on
        p += k;
        n -= static_cast<std::size_t>(k);
    }
}

void forward_lines(int read_fd) {
    std::string pending;
    char buf[4096];
    for (;;) {
        const ssize_t k = ::read(read_fd, buf, sizeof buf);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) break;
        pending.append(buf, static_cast<std::size_t>(k));
        for (auto nl = pending.find('\n'); nl != std::string::npos; nl = pending.find('\n')) {
            const std::string line = pending.substr(0, nl + 1);
            pending.erase(0, nl + 1);
            if (!is_library_noise(line)) write_all(g_real_stderr, line.data(), line.size());
        }
    }
    if (!pending.empty() && !is_library_noise(pending))
        write_all(g_real_stderr, pending.data(), pending.size());
}

void* forward(void* arg) {
    const int read_fd = static_cast<int>(reinterpret_cast<std::intptr_t>(arg));
    try {
        forward_lines(read_fd);
    } catch (...) {
        // Out of memory for a line: pass the rest through unfiltered.
        char buf[4096];
        for (ssize_t k; (k = ::read(read_fd, buf, sizeof buf)) > 0;)
            write_all(g_real_stderr, buf, static_cast<std::size_t>(k));
    }
    ::close(read_fd);
    return nullptr;
}

// Starts the filter thread with a small stack (the default is the stack
// limit, often 8 MiB of address space). False when it cannot start.
bool start_forwarder(int read_fd) {
    pthread_attr_t attr;
    if (::pthread_attr_init(&attr) != 0) return false;
    ::pthread_attr_setstacksize(&attr, std::size_t{256} << 10);
    const int rc = ::pthread_create(&g_forwarder, &attr, forward,
                                    reinterpret_cast<void*>(static_cast<std::intptr_t>(read_fd)));
    ::pthread_attr_destroy(&attr);
    return rc == 0;
}

// Restores fd 2 and waits until everything written so far is forwarded.
void drain() {
    if (g_drained.exchange(true) || g_real_stderr < 0) return;
    ::dup2(g_real_stderr, 2);  // closes the pipe's last write end held as fd 2
    ::close(g_pipe_write);
    if (g_forwarder_started && !::pthread_equal(g_forwarder, ::pthread_self()))
        ::pthread_join(g_forwarder, nullptr);
}

void on_signal(int sig) {
    // SA_RESETHAND | SA_NODEFER: the default action is back, and the raise
    // below runs it at once (exit status 128 + sig).
    remove_pending_temp_files();
    ::raise(sig);
}

void on_exit() {
    if (g_running.load()) {
        remove_pending_temp_files();
        drain();
        const char msg[] = "bumpkit: error: internal: a library ended the process\n";
        write_all(2, msg, sizeof msg - 1);
        std::_Exit(5);
    }
    drain();
}

// An exception that left a thread: one line and a documented code, never
// SIGABRT.
[[noreturn]] void on_terminate() {
    remove_pending_temp_files();
    int code = static_cast<int>(ErrorCode::internal);
    std::string line = "bumpkit: error: internal: unexpected failure\n";
    try {
        if (const auto e = std::current_exception()) std::rethrow_exception(e);
    } catch (const std::bad_alloc&) {
        const Status s = out_of_memory();
        code = static_cast<int>(s.code());
        line = "bumpkit: error: " + s.message() + "\n";
    } catch (const std::exception& e) {
        line = "bumpkit: error: internal: " + std::string(e.what()) + "\n";
    } catch (...) {
    }
    drain();
    write_all(2, line.data(), line.size());
    std::_Exit(code);
}

// Signals whose default action ends the process and that can be caught
// (SIGPIPE and SIGXFSZ are ignored instead); real-time signals come on top.
constexpr int kTerminatingSignals[] = {
    SIGHUP,    SIGINT,  SIGQUIT, SIGILL,  SIGTRAP, SIGABRT,   SIGBUS,  SIGFPE, SIGUSR1,
    SIGSEGV,   SIGUSR2, SIGALRM, SIGTERM, SIGXCPU, SIGVTALRM, SIGPROF, SIGIO,  SIGSYS,
#ifdef SIGSTKFLT
    SIGSTKFLT,
#endif
#ifdef SIGPWR
    SIGPWR,
#endif
};

void install_signal_handlers() {
    struct sigaction ignore {};
    ignore.sa_handler = SIG_IGN;
    ::sigemptyset(&ignore.sa_mask);
    ::sigaction(SIGXFSZ, &ignore, nullptr);
    ::sigaction(SIGPIPE, &ignore, nullptr);

    struct sigaction clean {};
    clean.sa_handler = on_signal;
    ::sigemptyset(&clean.sa_mask);
    clean.sa_flags = static_cast<int>(SA_RESETHAND | SA_NODEFER);
    auto install = [&](int sig) {
        struct sigaction old {};
        // Only over the default action: a signal ignored at start (nohup)
        // stays ignored, and a sanitizer's fault handlers stay in place.
        if (::sigaction(sig, nullptr, &old) == 0 && !(old.sa_flags & SA_SIGINFO) &&
            old.sa_handler == SIG_DFL)
            ::sigaction(sig, &clean, nullptr);
    };
    for (int sig : kTerminatingSignals)
        install(sig);
    for (int sig = SIGRTMIN; sig <= SIGRTMAX; ++sig)
        install(sig);
}

}  // namespace

ProcessGuard::ProcessGuard() {
    // Before anything else opens a file: it must not become fd 1 or 2.
    g_stdout_closed = (reopen_closed_standard_fds() & 2u) != 0;
    install_signal_handlers();
    std::set_terminate(on_terminate);
    int fds[2];
    g_real_stderr = ::fcntl(2, F_DUPFD_CLOEXEC, 3);
    if (g_real_stderr >= 0 && ::pipe2(fds, O_CLOEXEC) == 0) {
        ::dup2(fds[1], 2);  // the copy on fd 2 is not close-on-exec
        g_pipe_write = fds[1];
        g_forwarder_started = start_forwarder(fds[0]);
        if (!g_forwarder_started) {  // no filter: stderr stays as it was
            ::dup2(g_real_stderr, 2);
            ::close(fds[0]);
            ::close(fds[1]);
            ::close(g_real_stderr);
            g_real_stderr = -1;
            g_drained = true;
        }
    } else {
        g_drained = true;  // no filter: stderr stays as it was
    }
    std::atexit(on_exit);
}

ProcessGuard::~ProcessGuard() {
    drain();
}

void ProcessGuard::running(bool on) noexcept {
    g_running.store(on);
}

bool stdout_closed_at_start() noexcept {
    return g_stdout_closed;
}

void set_current_file(const std::string& path) {
    t_current_file = path;
    const std::lock_guard<std::mutex> lock(g_file_mutex);
    g_last_file = path;
}

std::string current_file() {
    if (!t_current_file.empty()) return t_current_file;
    const std::lock_guard<std::mutex> lock(g_file_mutex);
    return g_last_file;
}

Status out_of_memory() {
    return Status::error(ErrorCode::input, "out of memory", current_file(),
                         "the image needs more memory than this process can have");
}

}  // namespace bumpkit::cli
