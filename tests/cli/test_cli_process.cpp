// The process around a run: closed standard streams, broken pipes, signals,
// address-space limits and out of memory (issue 12, items 4, 5 and 10).
#include <fcntl.h>
#include <poll.h>
#include <sys/inotify.h>
#include <sys/resource.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <sstream>
#include <thread>

#include "contract.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using namespace bumpkit::test;

namespace {

// A 4096x4096 flat PGM (16 MB, uncompressed: cheap to make, long to
// write): the run can be stopped while its temporary file exists.
Args big_write(const std::string& out) {
    return {"synth", "--size", "4096", "--pattern", "flat", "--threads", "1", "-o", out, "-q"};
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
        RunResult r;
        for (int attempt = 0; attempt < 5 && !caught; ++attempt)  // the write may win the race
            r = run_stopped_mid_write(
                big_write(dir + "/n.pgm"), dir, io,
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
        EXPECT_TRUE(fs::exists(dir + "/n.pgm"));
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
    ASSERT_EQ(run_bumpkit({"synth", "--size", "32", "-o", in + "/h0.png", "-q"}).exit_code, 0);
    for (int i = 1; i < 20; ++i)
        fs::copy_file(in + "/h0.png", in + "/h" + std::to_string(i) + ".png");
    RunIo io;
    io.err_keep_lines = 2;
    const auto r = run_bumpkit_io(
        {"batch", in, "--out", out + "/{stem}_n.png", "--jobs", "1", "--", "from-height"}, io);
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
    struct Outcome {
        int sig;
        bool caught = false;
        RunResult r;
        std::string dir;
    };
    std::vector<std::future<Outcome>> started;
    for (int sig : {SIGQUIT, SIGUSR1, SIGUSR2, SIGALRM, SIGVTALRM, SIGPROF, SIGXCPU})
        started.push_back(std::async(std::launch::async, [sig] {
            Outcome o{sig, false, {}, temp_dir("process_signal_" + std::to_string(sig))};
            for (int attempt = 0; attempt < 5 && !o.caught; ++attempt) {  // the write may win
                fs::remove(o.dir + "/n.pgm");
                o.r = run_stopped_mid_write(
                    big_write(o.dir + "/n.pgm"), o.dir, RunIo{},
                    [sig](pid_t pid) { ::kill(pid, sig); }, o.caught);
            }
            return o;
        }));
    for (auto& f : started) {
        const Outcome o = f.get();
        const char* name = strsignal(o.sig);
        EXPECT_TRUE(o.caught) << name << ": not stopped while writing";
        if (!o.caught) continue;
        EXPECT_EQ(o.r.exit_code, 128 + o.sig) << name << "\n" << o.r.err;
        EXPECT_TRUE(temp_files(o.dir).empty()) << name << " left a temporary file";
        // The signal may be taken by another thread of the process while the
        // main thread completes its rename (a race seen once in CI): then
        // the output is the whole image, never a part of it.
        if (fs::exists(o.dir + "/n.pgm")) {
            EXPECT_GE(fs::file_size(o.dir + "/n.pgm"), std::uintmax_t{4096} * 4096u)
                << name << ": a partial output";
        }
    }
}

// Item 10: out of memory is exit 3 (as for an image --max-memory refuses from
// its header) with one line naming the file, wherever it happens: in
// from-height's and shade's processing, and in a batch. Before: exit 5
// naming no file ("bumpkit: out of memory"). A 4096x4096
// height map reads in about 100 MB; processing needs several times that,
// more than a 700 MB address space leaves after the libraries' ~520 MB.
TEST(CliProcess, OutOfMemoryIsOneLineNamingTheFile) {
    if (under_address_sanitizer()) GTEST_SKIP() << "address-space limits mean nothing under ASan";
    const std::string dir = temp_dir("process_oom");
    const std::string h = dir + "/h.png", h2 = dir + "/h2.png", n = dir + "/n.png";
    for (const auto& m : run_all({{"synth", "--size", "6144", "--pattern", "flat", "-o", h, "-q"},
                                  {"synth", "--size", "4096", "--pattern", "flat", "--depth", "8",
                                   "-o", dir + "/flat8.png", "-q"}}))
        ASSERT_EQ(m.exit_code, 0) << m.err;
    fs::copy_file(h, h2);
    // A flat height field is a flat normal map: an 8-bit RGB input for shade.
    const std::string normals = dir + "/flat_n.png";
    ASSERT_EQ(run_bumpkit({"from-height", dir + "/flat8.png", "-o", normals, "--depth", "8", "-q"})
                  .exit_code,
              0);
    const std::string out = temp_dir("process_oom_out");
    const Snapshot before = snapshot(out);
    const std::vector<Args> runs{
        {"from-height", h, "-o", out + "/n.png"},
        {"shade", normals, "-o", out + "/s.png"},
        {"batch", h, "--out", out + "/{stem}_b.png", "--", "from-height"},
        {"batch", h2, "--jobs", "2", "--out", out + "/{stem}_j.png", "--", "from-height"}};
    std::vector<std::future<RunResult>> started;
    for (const Args& a : runs)
        started.push_back(std::async(std::launch::async, [a] {
            RunIo io;
            // Start-up takes under 40 MB of address space (OpenImageIO is
            // not loaded for PNG); these images need far more than 300 MB.
            io.address_space = 300ull << 20;
            return run_bumpkit_io(a, io);
        }));
    std::vector<RunResult> r;
    for (auto& f : started)
        r.push_back(f.get());
    expect_clean_failure(r[0], {{3}, {"out of memory", h}, {}});
    expect_clean_failure(r[1], {{3}, {normals}, {"out of memory"}});
    // A batch fails the entry (one line naming it) and goes on; its summary
    // line follows.
    for (const auto& [run, file] : {std::pair{&r[2], h}, std::pair{&r[3], h2}}) {
        EXPECT_EQ(run->exit_code, 3) << run->err;
        EXPECT_EQ(run->err.rfind("bumpkit: error: out of memory: " + file, 0), 0u) << run->err;
        EXPECT_EQ(bumpkit::test::line_count(run->err), 2) << run->err;
        EXPECT_NE(run->err.find("0 written, 0 up to date, 1 failed"), std::string::npos)
            << run->err;
    }
    EXPECT_EQ(changes(before, snapshot(out)), "");
}

// Item 10: a tight address-space limit. The libraries' own start-up (before
// main) needs about 23 MB here (it was 440 MB while OpenImageIO was linked)
// and a 64x64 run hardly more; around there, a run ends with the
// out-of-memory line (exit 3), never a signal. Before: at 440 MB the stderr
// filter's thread (8 MiB stack) could not start and std::system_error ended
// the run in SIGABRT with no message at all.
TEST(CliProcess, TightAddressSpaceLimitNeverAborts) {
    if (under_address_sanitizer()) GTEST_SKIP() << "address-space limits mean nothing under ASan";
    const std::string dir = temp_dir("process_tight");
    const std::string h = dir + "/h.png";
    ASSERT_EQ(run_bumpkit({"synth", "--size", "64", "-o", h, "-q"}).exit_code, 0);
    for (const rlim_t mb :
         {rlim_t{16}, rlim_t{20}, rlim_t{24}, rlim_t{28}, rlim_t{32}, rlim_t{40}, rlim_t{1024}}) {
        RunIo io;
        io.address_space = mb << 20;
        const RunResult r =
            run_bumpkit_io({"from-height", h, "-o", dir + "/n" + std::to_string(mb) + ".png"}, io);
        // A failure of the dynamic loader or of a library's static
        // initializers happens before bumpkit runs: not bumpkit's to report.
        if (r.exit_code == 127 || contains(r.err, "terminate called")) {
            EXPECT_LT(mb, 32u) << "start-up alone failed at " << mb << " MB:\n" << r.err;
            continue;
        }
        if (mb == 1024) {
            EXPECT_EQ(r.exit_code, 0) << r.err;
            continue;
        }
        EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3)
            << mb << " MB: exit " << r.exit_code << "\n"
            << r.err;
        if (r.exit_code == 3) {
            EXPECT_EQ(line_count(r.err), 1) << r.err;
            // Out of memory while reading names the input; in the encoder
            // (libdeflate's allocation), the output being written.
            const std::string out = dir + "/n" + std::to_string(mb) + ".png";
            EXPECT_TRUE(contains(r.err, "memory") && (contains(r.err, h) || contains(r.err, out)))
                << r.err;
        }
        EXPECT_TRUE(temp_files(dir).empty());
    }
}

// A JPEG wider than libjpeg's 65500 pixels: refused before encoding, exit 4,
// one line naming the file. Before: libjpeg printed "Maximum supported image
// dimension is 65500 pixels" and called exit(), which ended in exit 5 with
// two lines. (Reading such a JPEG was already one line, exit 3.)
TEST(CliProcess, JpegWiderThan65500IsOneOutputError) {
    const std::string dir = temp_dir("process_wide_jpeg");
    const auto before = snapshot(dir);
    const auto r = run_bumpkit(
        {"synth", "--width", "65536", "--height", "2", "--depth", "8", "-o", dir + "/w.jpg"});
    expect_clean_failure(r, {{4}, {dir + "/w.jpg", "65500"}, {}});
    EXPECT_EQ(changes(before, snapshot(dir)), "");

    // A JPEG header claiming 65535x1 (SOF0): one line, exit 3, the file named.
    const std::string in = dir + "/wide.jpg";
    std::string jpeg = "\xff\xd8";
    auto segment = [&](unsigned char marker, const std::string& body) {
        const std::size_t n = body.size() + 2;
        jpeg += '\xff';
        jpeg += static_cast<char>(marker);
        jpeg += static_cast<char>(n >> 8);
        jpeg += static_cast<char>(n & 255);
        jpeg += body;
    };
    segment(0xdb, std::string(1, '\0') + std::string(64, '\1'));
    segment(0xc0, std::string("\x08\x00\x01\xff\xff\x01\x01\x11\x00", 9));
    segment(0xda, std::string("\x01\x01\x00\x00\x3f\x00", 6));
    jpeg += std::string(64, '\0') + "\xff\xd9";
    write_bytes(in, jpeg);
    const auto read = run_bumpkit({"from-height", in, "-o", dir + "/n.png"});
    expect_clean_failure(read, {{3}, {in}, {"65500"}});
}

// --timings: one line on stderr with the read, write and other seconds that
// add up to the total; the read and write parts are real (both above zero
// when the run read and wrote a file), and a check prints it too.
TEST(CliProcess, TimingsSplitTheRunIntoReadWriteAndTheRest) {
    const std::string dir = temp_dir("timings");
    const std::string h = dir + "/h.png", n = dir + "/n.png";
    ASSERT_EQ(run_bumpkit({"synth", "--size", "256", "-o", h, "-q"}).exit_code, 0);
    for (const Args& a : {Args{"from-height", h, "-o", n, "--timings", "-q"},
                          Args{"validate", n, "--timings", "-q"}}) {
        const RunResult r = run_bumpkit(a);
        ASSERT_EQ(r.exit_code, 0) << r.err;
        double read = -1, write = -1, other = -1, total = -1;
        const auto at = r.err.find("bumpkit: timings: ");
        ASSERT_NE(at, std::string::npos) << r.err;
        ASSERT_EQ(std::sscanf(r.err.c_str() + at,
                              "bumpkit: timings: read=%lf write=%lf other=%lf total=%lf", &read,
                              &write, &other, &total),
                  4)
            << r.err;
        EXPECT_GT(read, 0.0) << a[0];
        EXPECT_EQ(write > 0.0, a[0] == "from-height") << r.err;
        EXPECT_GE(other, 0.0);
        EXPECT_NEAR(read + write + other, total, 2e-4) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    // Without the flag, nothing.
    const RunResult quiet = run_bumpkit({"validate", n, "-q"});
    EXPECT_EQ(quiet.err.find("timings"), std::string::npos) << quiet.err;
}
