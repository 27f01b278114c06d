// Tier 1: detail::AtomicFileWriter, the piecewise atomic write of streamed
// outputs: the target is untouched until commit, no temporary file outlives
// a failure, a destruction or a signal, and every write is checked.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <iterator>
#include <string>
#include <vector>

#include "atomic_file.hpp"
#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"
#include "run.hpp"

namespace fs = std::filesystem;
using namespace bumpkit;
using test::read_bytes;
using test::write_bytes;

namespace {

// How many entries a folder has (no temporary file may be among them).
long entries(const std::string& dir) {
    EXPECT_TRUE(test::temp_files(dir).empty()) << dir;
    return std::distance(fs::directory_iterator(dir), fs::directory_iterator());
}

Status append(detail::AtomicFileWriter& w, const std::string& s) {
    return w.append(reinterpret_cast<const unsigned char*>(s.data()), s.size());
}

}  // namespace

TEST(AtomicFileWriter, TheTargetChangesOnlyAtCommit) {
    const std::string dir = test::temp_dir("afw_commit");
    const std::string target = dir + "/n.png";
    write_bytes(target, "old");
    detail::AtomicFileWriter w;
    ASSERT_TRUE(w.open(target).ok());
    ASSERT_TRUE(append(w, "new ").ok());
    ASSERT_TRUE(append(w, "bytes").ok());
    EXPECT_EQ(read_bytes(target), "old");
    ASSERT_FALSE(w.temp_path().empty());
    EXPECT_EQ(fs::path(w.temp_path()).parent_path(), fs::path(dir));
    EXPECT_EQ(read_bytes(w.temp_path()), "new bytes");
    EXPECT_EQ(w.bytes_written(), 9u);
    ASSERT_TRUE(w.commit().ok());
    EXPECT_EQ(read_bytes(target), "new bytes");
    EXPECT_EQ(entries(dir), 1);
}

TEST(AtomicFileWriter, AWriterNotCommittedLeavesNothing) {
    const std::string dir = test::temp_dir("afw_discard");
    const std::string target = dir + "/n.png";
    write_bytes(target, "old");
    {
        detail::AtomicFileWriter w;
        ASSERT_TRUE(w.open(target).ok());
        ASSERT_TRUE(append(w, "half an image").ok());
    }  // a late error: the caller returns without commit
    EXPECT_EQ(read_bytes(target), "old");
    EXPECT_EQ(entries(dir), 1);
    {
        detail::AtomicFileWriter w;
        ASSERT_TRUE(w.open(dir + "/fresh.png").ok());
        w.discard();
        EXPECT_EQ(w.temp_path(), "");
    }
    EXPECT_EQ(entries(dir), 1);
}

TEST(AtomicFileWriter, ASignalRemovesTheTemporaryFile) {
    const std::string dir = test::temp_dir("afw_signal");
    detail::AtomicFileWriter w;
    ASSERT_TRUE(w.open(dir + "/n.png").ok());
    ASSERT_TRUE(append(w, "partial").ok());
    remove_pending_temp_files();  // what the CLI's signal handler calls
    EXPECT_EQ(entries(dir), 0);
}

TEST(AtomicFileWriter, RefusesFifosFoldersInputsAndMissingFolders) {
    const std::string dir = test::temp_dir("afw_refuse");
    const std::string fifo = dir + "/f.png";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    fs::create_directories(dir + "/d.png");
    write_bytes(dir + "/in.png", "input");
    struct Case {
        std::string target, cause;
    };
    for (const Case& c : std::vector<Case>{{fifo, "is a FIFO/device, not a regular file"},
                                           {dir + "/d.png", "is a directory"},
                                           {dir + "/in.png", "refusing to overwrite an input"},
                                           {dir + "/none/o.png", "cannot create a file"}}) {
        detail::AtomicFileWriter w;
        const Status s = w.open(c.target, {dir + "/in.png"});
        ASSERT_FALSE(s.ok()) << c.target;
        EXPECT_EQ(s.code(), ErrorCode::output);
        EXPECT_NE(s.message().find(c.cause), std::string::npos) << s.message();
        EXPECT_NE(s.message().find(c.target), std::string::npos) << s.message();
        // Every later call gives the same error.
        EXPECT_EQ(append(w, "x").message(), s.message());
        EXPECT_EQ(w.commit().message(), s.message());
    }
    struct stat st {};
    ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
    EXPECT_TRUE(S_ISFIFO(st.st_mode));
    EXPECT_EQ(read_bytes(dir + "/in.png"), "input");
    EXPECT_EQ(entries(dir), 3);
}

// A file size limit (as a full disk) is an error, not a short file.
TEST(AtomicFileWriter, AFailedWriteIsAnErrorAndRemovesTheTemporary) {
    const std::string dir = test::temp_dir("afw_limit");
    const std::string target = dir + "/n.png";
    write_bytes(target, "old");
    rlimit old{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
    const auto previous = ::signal(SIGXFSZ, SIG_IGN);
    rlimit small = old;
    small.rlim_cur = 4096;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    detail::AtomicFileWriter w;
    Status s = w.open(target);
    const std::string chunk(3000, 'z');
    if (s.ok()) s = append(w, chunk);
    if (s.ok()) s = append(w, chunk);
    ::setrlimit(RLIMIT_FSIZE, &old);
    ::signal(SIGXFSZ, previous);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.code(), ErrorCode::output);
    EXPECT_NE(s.message().find("writing failed"), std::string::npos) << s.message();
    EXPECT_FALSE(w.commit().ok());
    EXPECT_EQ(read_bytes(target), "old");
    EXPECT_EQ(entries(dir), 1);
}
