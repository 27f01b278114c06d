#include "guard.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "bumpkit/io.hpp"

namespace bumpkit::cli {
namespace {

int g_real_stderr = -1;
int g_pipe_write = -1;
std::thread g_forwarder;
std::atomic<bool> g_running{false};
std::atomic<bool> g_drained{false};

bool is_library_noise(const std::string& line) {
    return line.rfind("libpng error: ", 0) == 0 || line.rfind("libpng warning: ", 0) == 0;
}

void write_all(int fd, const char* p, std::size_t n) {
    while (n > 0) {
        const ssize_t k = ::write(fd, p, n);
        if (k <= 0) return;
        p += k;
        n -= static_cast<std::size_t>(k);
    }
}

void forward(int read_fd) {
    std::string pending;
    char buf[4096];
    for (;;) {
        const ssize_t k = ::read(read_fd, buf, sizeof buf);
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
    ::close(read_fd);
}

// Restores fd 2 and waits until everything written so far is forwarded.
void drain() {
    if (g_drained.exchange(true) || g_real_stderr < 0) return;
    ::dup2(g_real_stderr, 2);  // closes the pipe's last write end held as fd 2
    ::close(g_pipe_write);
    if (g_forwarder.joinable()) g_forwarder.join();
}

void on_signal(int sig) {
    remove_pending_temp_files();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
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

}  // namespace

ProcessGuard::ProcessGuard() {
    std::signal(SIGXFSZ, SIG_IGN);
    for (int sig : {SIGINT, SIGTERM, SIGHUP})
        std::signal(sig, on_signal);
    int fds[2];
    g_real_stderr = ::dup(2);
    if (g_real_stderr >= 0 && ::pipe(fds) == 0) {
        ::dup2(fds[1], 2);
        g_pipe_write = fds[1];
        g_forwarder = std::thread(forward, fds[0]);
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

}  // namespace bumpkit::cli
