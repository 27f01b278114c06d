#include "run.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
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

// Reads both pipes until EOF while feeding stdin, so no pipe fills up.
void pump(int in_fd, const std::string& input, int out_fd, int err_fd, RunResult& r) {
    std::size_t written = 0;
    if (input.empty()) {
        ::close(in_fd);
        in_fd = -1;
    }
    char buf[65536];
    while (out_fd >= 0 || err_fd >= 0 || in_fd >= 0) {
        pollfd fds[3];
        int n = 0;
        if (out_fd >= 0) fds[n++] = {out_fd, POLLIN, 0};
        if (err_fd >= 0) fds[n++] = {err_fd, POLLIN, 0};
        if (in_fd >= 0) fds[n++] = {in_fd, POLLOUT, 0};
        if (::poll(fds, static_cast<nfds_t>(n), -1) < 0) {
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
            std::string& dst = fds[i].fd == out_fd ? r.out : r.err;
            if (k > 0) {
                dst.append(buf, static_cast<std::size_t>(k));
            } else {
                ::close(fds[i].fd);
                (fds[i].fd == out_fd ? out_fd : err_fd) = -1;
            }
        }
    }
}

}  // namespace

RunResult run_bumpkit(const std::vector<std::string>& args, const std::string& stdin_data) {
    int in[2], out[2], err[2];
    if (::pipe(in) != 0 || ::pipe(out) != 0 || ::pipe(err) != 0) throw std::runtime_error("pipe");
    const pid_t pid = ::fork();
    if (pid < 0) throw std::runtime_error("fork");
    if (pid == 0) {
        ::dup2(in[0], 0);
        ::dup2(out[1], 1);
        ::dup2(err[1], 2);
        for (int fd : {in[0], in[1], out[0], out[1], err[0], err[1]})
            ::close(fd);
        std::vector<char*> argv;
        std::string exe = BUMPKIT_EXE;
        argv.push_back(exe.data());
        std::vector<std::string> copy = args;
        for (auto& a : copy)
            argv.push_back(a.data());
        argv.push_back(nullptr);
        ::execv(exe.c_str(), argv.data());
        ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    ::close(err[1]);
    RunResult r;
    pump(in[1], stdin_data, out[0], err[0], r);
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
