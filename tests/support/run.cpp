#include "run.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#ifndef BUMPKIT_EXE
#error "BUMPKIT_EXE must name the bumpkit binary under test"
#endif
#ifndef BUMPKIT_TESTDATA
#error "BUMPKIT_TESTDATA must name the testdata folder"
#endif

namespace bumpkit::test {
namespace fs = std::filesystem;

namespace {

// A run that takes longer than this is killed and reported, so a hang fails
// its test with the command line instead of stalling the whole suite.
// BUMPKIT_TEST_RUN_TIMEOUT (seconds) overrides it.
int run_timeout_ms() {
    if (const char* s = std::getenv("BUMPKIT_TEST_RUN_TIMEOUT")) {
        const int v = std::atoi(s);
        if (v > 0) return v * 1000;
    }
    return 300 * 1000;
}

// Reads both pipes until EOF while feeding stdin, so no pipe fills up.
// Returns false when the deadline passed first.
bool pump(int in_fd, const std::string& input, int out_fd, int err_fd, RunResult& r,
          long out_keep_bytes = -1, int err_keep_lines = -1) {
    using clock = std::chrono::steady_clock;
    const auto deadline = clock::now() + std::chrono::milliseconds(run_timeout_ms());
    std::size_t written = 0;
    if (input.empty()) {
        ::close(in_fd);
        in_fd = -1;
    }
    char buf[65536];
    while (out_fd >= 0 || err_fd >= 0 || in_fd >= 0) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now()).count();
        if (left <= 0) {
            for (int fd : {in_fd, out_fd, err_fd})
                if (fd >= 0) ::close(fd);
            return false;
        }
        pollfd fds[3];
        int n = 0;
        if (out_fd >= 0) fds[n++] = {out_fd, POLLIN, 0};
        if (err_fd >= 0) fds[n++] = {err_fd, POLLIN, 0};
        if (in_fd >= 0) fds[n++] = {in_fd, POLLOUT, 0};
        if (::poll(fds, static_cast<nfds_t>(n), static_cast<int>(std::min<long long>(left, 1000))) <
            0) {
            if (errno == EINTR) continue;
            break;
        }
        for (int i = 0; i < n; ++i) {
            if (fds[i].revents == 0) continue;
            if (fds[i].fd == in_fd) {
                const ssize_t k = ::write(in_fd, input.data() + written, input.size() - written);
                if (k > 0) written += static_cast<std::size_t>(k);
                if (k < 0 || written == input.size()) {
                    ::close(in_fd);
                    in_fd = -1;
                }
                continue;
            }
            const ssize_t k = ::read(fds[i].fd, buf, sizeof buf);
            const bool is_out = fds[i].fd == out_fd;
            std::string& dst = is_out ? r.out : r.err;
            if (k > 0) dst.append(buf, static_cast<std::size_t>(k));
            // A reader that stops early (head -c N, head -n N) closes its end.
            bool enough = false;
            if (k > 0 && is_out && out_keep_bytes >= 0 &&
                dst.size() >= static_cast<std::size_t>(out_keep_bytes)) {
                dst.resize(static_cast<std::size_t>(out_keep_bytes));
                enough = true;
            }
            if (k > 0 && !is_out && err_keep_lines >= 0) {
                std::size_t end = 0;
                int lines = 0;
                while (lines < err_keep_lines && (end = dst.find('\n', end)) != std::string::npos) {
                    ++end;
                    ++lines;
                }
                if (lines == err_keep_lines) {
                    dst.resize(lines == 0 ? 0 : end);
                    enough = true;
                }
            }
            if (k <= 0 || enough) {
                ::close(fds[i].fd);
                (fds[i].fd == out_fd ? out_fd : err_fd) = -1;
            }
        }
    }
    return true;
}

}  // namespace

// posix_spawn, not fork: tests call this from several threads at once, and a
// forked child of a multi-threaded process that allocates before exec can
// inherit a malloc lock another thread held and hang forever (seen under ASan
// in CI). The pipes are close-on-exec, so one child never holds another's
// pipe open; the dup2 file actions clear the flag on the child's 0, 1, 2.
RunResult run_bumpkit(const std::vector<std::string>& args, const std::string& stdin_data) {
    RunIo io;
    io.stdin_data = stdin_data;
    return run_bumpkit_io(args, io);
}

RunResult run_bumpkit_io(const std::vector<std::string>& args, const RunIo& io) {
    std::string exe = BUMPKIT_EXE;
    std::vector<std::string> copy = args;
    std::vector<char*> argv;
    argv.push_back(exe.data());
    for (auto& a : copy)
        argv.push_back(a.data());
    argv.push_back(nullptr);

    // p[k]: the pipe of fd k; for stdin the child reads p[0][0], else writes p[k][1].
    int p[3][2] = {{-1, -1}, {-1, -1}, {-1, -1}};
    const Stream kinds[3] = {io.in, io.out, io.err};
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    for (int k = 0; k < 3; ++k) {
        if (kinds[k] == Stream::closed) {
            posix_spawn_file_actions_addclose(&actions, k);
            continue;
        }
        if (::pipe2(p[k], O_CLOEXEC) != 0) throw std::runtime_error("pipe");
        posix_spawn_file_actions_adddup2(&actions, p[k][k == 0 ? 0 : 1], k);
    }
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t all;
    sigfillset(&all);
    posix_spawnattr_setsigdefault(&attr, &all);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
    pid_t pid = -1;
    int rc = 0;
    if (io.address_space == 0) {
        rc = ::posix_spawn(&pid, exe.c_str(), &actions, &attr, argv.data(), environ);
    } else {
        // posix_spawn cannot set a limit. Between fork and exec the child
        // calls only async-signal-safe functions (no allocation: see above).
        const rlimit limit{static_cast<rlim_t>(io.address_space),
                           static_cast<rlim_t>(io.address_space)};
        pid = ::fork();
        if (pid == 0) {
            for (int k = 0; k < 3; ++k) {
                if (kinds[k] == Stream::closed)
                    ::close(k);
                else
                    ::dup2(p[k][k == 0 ? 0 : 1], k);  // the copy is not close-on-exec
            }
            struct sigaction dfl {};
            dfl.sa_handler = SIG_DFL;
            for (int sig = 1; sig < NSIG; ++sig)
                ::sigaction(sig, &dfl, nullptr);
            ::sigprocmask(SIG_SETMASK, &none, nullptr);
            ::setrlimit(RLIMIT_AS, &limit);
            ::execve(exe.c_str(), argv.data(), environ);
            ::_exit(127);
        }
        rc = pid < 0 ? errno : 0;
    }
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
    // The child's ends, and the test's ends of broken pipes.
    for (int k = 0; k < 3; ++k) {
        if (kinds[k] == Stream::closed) continue;
        ::close(p[k][k == 0 ? 0 : 1]);
        int& mine = p[k][k == 0 ? 1 : 0];
        if (kinds[k] == Stream::broken || rc != 0) {
            ::close(mine);
            mine = -1;
        }
    }
    if (rc != 0) throw std::runtime_error("posix_spawn " + exe + ": " + std::strerror(rc));
    if (io.on_start) io.on_start(pid);
    RunResult r;
    const bool finished =
        pump(p[0][1], io.stdin_data, p[1][0], p[2][0], r, io.out_keep_bytes, io.err_keep_lines);
    if (!finished) {
        ::kill(pid, SIGKILL);
        std::string line = "bumpkit";
        for (const auto& a : args)
            line += " " + a;
        r.err += "[test harness: killed after " + std::to_string(run_timeout_ms() / 1000) +
                 " s: " + line + "]\n";
    }
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return r;
}

std::string temp_dir(const std::string& name) {
    static const fs::path root = [] {
        fs::path p = fs::temp_directory_path() / ("bumpkit-tests-" + std::to_string(::getpid()));
        fs::create_directories(p);
        std::atexit([] {
            std::error_code ec;
            fs::remove_all(
                fs::temp_directory_path() / ("bumpkit-tests-" + std::to_string(::getpid())), ec);
        });
        return p;
    }();
    const fs::path dir = root / name;
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir);
    return dir.string();
}

std::string testdata(const std::string& relative) {
    return (fs::path(BUMPKIT_TESTDATA) / relative).string();
}

int line_count(const std::string& s) {
    int n = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s[i] == '\n' || i + 1 == s.size()) ++n;
    return n;
}

}  // namespace bumpkit::test
