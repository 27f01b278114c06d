// The process around a run: closed standard streams, broken pipes, signals,
// address-space limits and out of memory (issue 12, items 4, 5 and 10).
#include <fcntl.h>
#include <poll.h>
#include <sys/inotify.h>
#include <sys/resource.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "contract.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

// A 1024x1024 float EXR of noise (about 12 MB): its write takes long enough
// for the run to be stopped while the temporary file exists.
Args big_write(const std::string& out) {
    return {"synth", "--size", "1024", "--depth", "float", "--pattern", "noise", "-o", out, "-q"};
}

// The process state in /proc/<pid>/stat is 'T' once SIGSTOP took effect.
bool stopped(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::stringstream text;
    text << in.rdbuf();
    const std::string stat = text.str();
    const auto paren = stat.rfind(')');
    return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] == 'T';
}

// Runs bumpkit and stops it (SIGSTOP) as soon as a temporary file appears in
// `dir`; with the process stopped and the temporary file still there,
// `act(pid)` runs, then the process continues. `caught` says whether that
// happened (inotify wakes the watcher within microseconds of the create).
RunResult run_stopped_mid_write(const Args& args, const std::string& dir, RunIo io,
                                const std::function<void(pid_t)>& act, bool& caught) {
    caught = false;
    const int watch = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    EXPECT_GE(watch, 0);
    EXPECT_GE(::inotify_add_watch(watch, dir.c_str(), IN_CREATE), 0);
    std::atomic<bool> done{false};
    std::thread watcher;
    io.on_start = [&](pid_t pid) {
        watcher = std::thread([&, pid] {
            alignas(inotify_event) char buf[4096];
            while (!done) {
                pollfd p{watch, POLLIN, 0};
                if (::poll(&p, 1, 20) <= 0) continue;
                const ssize_t n = ::read(watch, buf, sizeof buf);
                bool temp = false;
                for (ssize_t i = 0; i < n;) {
                    const auto* e = reinterpret_cast<const inotify_event*>(buf + i);
                    if (e->len && std::strstr(e->name, ".bumpkit-tmp-")) temp = true;
                    i += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
                }
                if (!temp) continue;
                ::kill(pid, SIGSTOP);
                for (int i = 0; i < 2000 && !stopped(pid); ++i)
                    std::this_thread::sleep_for(std::chrono::microseconds(100));
                if (stopped(pid) && !temp_files(dir).empty()) {
                    caught = true;
                    act(pid);
                }
                ::kill(pid, SIGCONT);
                return;
            }
        });
    };
    RunResult r = run_bumpkit_io(args, io);
    done = true;
    if (watcher.joinable()) watcher.join();
    ::close(watch);
    return r;
}

std::string fd_target(pid_t pid, int fd) {
    std::error_code ec;
    return fs::read_symlink("/proc/" + std::to_string(pid) + "/fd/" + std::to_string(fd), ec)
        .string();
}

}  // namespace

// Item 4: stdout closed at start. Image data for "-" is an output error
// (before: fd 1 was the dup of stderr, the PNG went to stderr, exit 0); a
// run writing a file still works, its summary line goes nowhere.
TEST(CliProcess, ClosedStdoutIsAnOutputErrorForImageData) {
    const std::string dir = temp_dir("process_closed_stdout");
    const std::string h = dir + "/h.png";
    ASSERT_EQ(run_bumpkit({"synth", "--size", "64", "-o", h, "-q"}).exit_code, 0);
    RunIo io;
    io.out = Stream::closed;
    const auto r = run_bumpkit_io({"from-height", h, "-o", "-"}, io);
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_TRUE(contains(r.err, "bumpkit: error: write: -: standard output is closed")) << r.err;
    EXPECT_EQ(r.err.find("PNG"), std::string::npos) << "image data went to stderr";

    const auto f = run_bumpkit_io({"from-height", h, "-o", dir + "/n.png"}, io);
    EXPECT_EQ(f.exit_code, 0) << f.err;
    EXPECT_EQ(f.err, "");
    EXPECT_EQ(run_bumpkit({"validate", dir + "/n.png", "--quiet"}).exit_code, 0);
}

// Item 4: stderr (or stdout) closed at start. No file the run opens may
// become fd 2 (library messages would land in it: before, the output's
// temporary file was fd 2) or fd 1. Checked on the run stopped mid-write.
TEST(CliProcess, ClosedStandardStreamsNeverBecomeFilesOfTheRun) {
    for (int fd : {2, 1}) {
        const std::string dir = temp_dir("process_closed_fd" + std::to_string(fd));
        RunIo io;
        (fd == 2 ? io.err : io.out) = Stream::closed;
        std::string targets;
        bool caught = false;
        const auto r = run_stopped_mid_write(
            big_write(dir + "/n.exr"), dir, io,
            [&](pid_t pid) {
                for (int k = 0; k <= 2; ++k)
                    targets += std::to_string(k) + " -> " + fd_target(pid, k) + "\n";
            },
            caught);
        ASSERT_TRUE(caught) << "the run was not stopped while writing";
        EXPECT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(targets.find(dir), std::string::npos) << "fd " << fd << " closed:\n" << targets;
        // fd 2 is the stderr filter's pipe (its thread writes to /dev/null).
        const std::string expected = fd == 1 ? "1 -> /dev/null" : "2 -> pipe:";
        EXPECT_NE(targets.find(expected), std::string::npos) << targets;
        EXPECT_TRUE(temp_files(dir).empty());
        EXPECT_TRUE(fs::exists(dir + "/n.exr"));
    }
}

// Item 5: the reader of "-" goes away (| head -c 10). Before: killed by
// SIGPIPE (exit 141), no message. Now exit 4 and one line; with stderr
// broken too there is no one to tell, the code alone says it.
TEST(CliProcess, BrokenStdoutPipeIsOneOutputError) {
    // A 512x512 16-bit noise PNG is far larger than a pipe's buffer.
    const Args args{"synth", "--size", "512", "--pattern", "noise", "-o", "-"};
    RunIo io;
    io.out_keep_bytes = 10;
    const auto r = run_bumpkit_io(args, io);
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_EQ(r.out.size(), 10u);
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_TRUE(contains(r.err, "bumpkit: error: write: -: ")) << r.err;
    EXPECT_TRUE(contains(r.err, "broken pipe")) << r.err;

    RunIo both;
    both.out = Stream::broken;
    both.err = Stream::broken;
    EXPECT_EQ(run_bumpkit_io(args, both).exit_code, 4);
}

// Item 5: a batch whose stderr reader leaves after two progress lines
// (2>&1 | head -n 2). Before: SIGPIPE killed it at file 3 (exit 141). Now
// every file is written and no temporary file is left.
TEST(CliProcess, BatchFinishesWhenItsStderrReaderLeaves) {
    const std::string in = temp_dir("process_batch_in");
    const std::string out = temp_dir("process_batch_out");
    std::vector<Args> make;
    for (int i = 0; i < 20; ++i)
        make.push_back({"synth", "--size", "32", "--seed", std::to_string(i + 1), "-o",
                        in + "/h" + std::to_string(i) + ".png", "-q"});
    for (const auto& m : run_all(make))
        ASSERT_EQ(m.exit_code, 0) << m.err;
    RunIo io;
    io.err_keep_lines = 2;
    const auto r =
        run_bumpkit_io({"batch", in, "--out", out + "/{stem}_n.png", "--jobs", "1", "--",
                        "from-height"},
                       io);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(line_count(r.err), 2) << r.err;
    int made = 0;
    for (const auto& e : fs::directory_iterator(out)) {
        (void)e;
        ++made;
    }
    EXPECT_EQ(made, 20) << "every file is written";
    EXPECT_TRUE(temp_files(out).empty());
}

// Item 5: every catchable terminating signal, delivered while an output is
// being written, removes the temporary file, and the exit status is still
// 128 + signal (the default action runs after the clean-up). Before: only
// SIGINT, SIGTERM and SIGHUP cleaned up; the others left 12 MB behind.
TEST(CliProcess, EveryTerminatingSignalRemovesTemporaryFiles) {
    for (int sig : {SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU, SIGTERM}) {
        const std::string dir = temp_dir("process_signal_" + std::to_string(sig));
        bool caught = false;
        const auto r = run_stopped_mid_write(
            big_write(dir + "/n.exr"), dir, RunIo{}, [sig](pid_t pid) { ::kill(pid, sig); },
            caught);
        ASSERT_TRUE(caught) << strsignal(sig) << ": not stopped while writing";
        EXPECT_EQ(r.exit_code, 128 + sig) << strsignal(sig) << "\n" << r.err;
        EXPECT_TRUE(temp_files(dir).empty()) << strsignal(sig) << " left a temporary file";
        EXPECT_FALSE(fs::exists(dir + "/n.exr")) << strsignal(sig);
    }
}
