// Atomic file replacement: temporary file, checked writes, rename.
#include "atomic_file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <memory>

#include "bumpkit/io.hpp"

namespace bumpkit {
namespace {

namespace fs = std::filesystem;

// Temporary files being written, for remove_pending_temp_files(), which may
// run in a signal handler: a fixed table, no locks, no allocation there.
// State 0 = free, 1 = being filled, 2 = remove `path`, 3 = restore: rename
// `path` (the old file kept aside) back to `target`.
struct Slot {
    std::atomic<int> state{0};
    char path[4096] = {};
    char target[4096] = {};
};
Slot g_slots[64];

int register_slot(const std::string& path, const std::string* target) {
    if (path.size() >= sizeof(Slot::path) || (target && target->size() >= sizeof(Slot::target)))
        return -1;
    for (int i = 0; i < 64; ++i) {
        int expected = 0;
        if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
            std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
            if (target) std::memcpy(g_slots[i].target, target->c_str(), target->size() + 1);
            g_slots[i].state.store(target ? 3 : 2);
            return i;
        }
    }
    return -1;  // table full: the file is still removed on ordinary failures
}

int register_temp(const std::string& path) {
    return register_slot(path, nullptr);
}

void unregister_temp(int slot) {
    if (slot >= 0) g_slots[slot].state.store(0);
}

constexpr char kTempMark[] = ".bumpkit-tmp-";

std::string temp_name_for(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    // Hidden, marked and unique per process and call; never a valid output name.
    std::string name(1, '.');  // (built with append: GCC 12 warns falsely on "." + string)
    name.append(target.filename().string());
    name.append(kTempMark);
    name.append(std::to_string(::getpid()));
    name.append("-");
    name.append(std::to_string(counter.fetch_add(1)));
    return name;
}

Status os_error(const std::string& path, const char* doing, int err) {
    return Status::error(ErrorCode::output, "write", path,
                         std::string(doing) + ": " + std::strerror(err));
}

// Creates the registered temporary file for `target` (write-only, never
// through a link); returns its descriptor, or -1 with errno set and nothing
// left registered.
int create_temp(const std::string& target, std::string& temp, int& slot) {
    const fs::path t(target);
    temp = (t.parent_path() / temp_name_for(t)).string();
    slot = register_temp(temp);
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) {
        const int err = errno;
        unregister_temp(slot);
        slot = -1;
        errno = err;
    }
    return fd;
}

// Writes all bytes to fd, retrying short writes and EINTR.
int write_all(int fd, const unsigned char* p, std::size_t n) {
    while (n > 0) {
        const ssize_t k = ::write(fd, p, n);
        if (k < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        if (k == 0) return EIO;
        p += k;
        n -= static_cast<std::size_t>(k);
    }
    return 0;
}

// The pid of a temp-file name ".<name>.bumpkit-tmp-<pid>-<n>", or 0 when the
// name does not match that pattern exactly.
pid_t temp_file_pid(const std::string& name) {
    const auto mark = name.rfind(kTempMark);
    if (name.size() < 2 || name[0] != '.' || mark == std::string::npos || mark < 2) return 0;
    std::size_t i = mark + sizeof kTempMark - 1;
    auto digits = [&](std::size_t& at) {
        const std::size_t from = at;
        while (at < name.size() && name[at] >= '0' && name[at] <= '9')
            ++at;
        return at > from && at - from <= 18;
    };
    const std::size_t pid_at = i;
    if (!digits(i) || i >= name.size() || name[i] != '-') return 0;
    const std::size_t pid_end = i++;
    if (!digits(i) || i != name.size()) return 0;
    const long long pid = std::stoll(name.substr(pid_at, pid_end - pid_at));
    if (pid <= 0 || pid > std::numeric_limits<pid_t>::max()) return 0;
    return static_cast<pid_t>(pid);
}

}  // namespace

void remove_pending_temp_files() noexcept {
    // Old files of a multi-file write back in place, then the temporary
    // files, then the private scratch folders that held them.
    for (Slot& s : g_slots)
        if (s.state.load() == 3) {
            ::rename(s.path, s.target);
            ::unlink(s.path);  // rename does nothing when both are links to one file
        }
    for (Slot& s : g_slots)
        if (s.state.load() == 2) ::unlink(s.path);
    for (Slot& s : g_slots)
        if (s.state.load() == 2) ::rmdir(s.path);
}

std::size_t remove_stale_temp_files(const std::string& folder, long min_age_seconds) noexcept {
    std::size_t removed = 0;
    const std::time_t now = std::time(nullptr);
    try {
        DIR* dir = ::opendir(folder.empty() ? "." : folder.c_str());
        if (dir == nullptr) return 0;
        const int dfd = ::dirfd(dir);
        while (const dirent* e = ::readdir(dir)) {
            const std::string name = e->d_name;
            const pid_t pid = temp_file_pid(name);
            if (pid == 0 || pid == ::getpid()) continue;
            if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
            struct stat st {};
            if (::fstatat(dfd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode))
                continue;
            // A process of another host (a shard on a shared folder) is not
            // seen by kill(): its files are in use while they change. ctime
            // moves with every write and with the hard link a multi-file
            // write keeps of an old target, so a recent one is left alone.
            if (now - st.st_ctime < min_age_seconds) continue;
            if (::unlinkat(dfd, name.c_str(), 0) == 0) ++removed;
        }
        ::closedir(dir);
    } catch (...) {  // std::bad_alloc from a name: stop, report what was removed
    }
    return removed;
}

namespace detail {

PendingFile::PendingFile(const std::string& path) : slot_(register_temp(path)) {}
PendingFile::~PendingFile() {
    unregister_temp(slot_);
}

PendingRestore::PendingRestore(const std::string& kept, const std::string& target)
    : slot_(register_slot(kept, &target)) {}
PendingRestore::~PendingRestore() {
    unregister_temp(slot_);
}

AtomicFileWriter::~AtomicFileWriter() {
    discard();
}

void AtomicFileWriter::discard() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    if (!temp_.empty()) ::unlink(temp_.c_str());
    temp_.clear();
    unregister_temp(slot_);
    slot_ = -1;
}

Status AtomicFileWriter::fail(Status s) {
    discard();
    error_ = s;
    return s;
}

Status AtomicFileWriter::open(const std::string& target,
                              const std::vector<std::string>& protected_paths) {
    if (!error_) return error_;
    if (fd_ >= 0 || !target_.empty())
        return fail(Status::error(ErrorCode::internal, "write", target, "opened twice"));
    target_ = target;
    for (const std::string& p : protected_paths)
        if (same_file(p, target))
            return fail(Status::error(ErrorCode::output, "write", target,
                                      "refusing to overwrite an input file"));
    struct stat st {};
    if (::stat(target.c_str(), &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return fail(Status::error(ErrorCode::output, "write", target, "is a directory"));
        if (!S_ISREG(st.st_mode))
            return fail(Status::error(ErrorCode::output, "write", target,
                                      "is a FIFO/device, not a regular file"));
    }
    fd_ = create_temp(target, temp_, slot_);
    if (fd_ < 0) {
        const int err = errno;
        temp_.clear();
        return fail(os_error(target, "cannot create a file in its folder", err));
    }
    return {};
}

Status AtomicFileWriter::append(const unsigned char* bytes, std::size_t size) {
    if (!error_) return error_;
    if (fd_ < 0) return fail(Status::error(ErrorCode::internal, "write", target_, "not open"));
    if (const int err = write_all(fd_, bytes, size); err != 0)
        return fail(os_error(target_, "writing failed", err));
    written_ += size;
    return {};
}

Status AtomicFileWriter::commit() {
    if (!error_) return error_;
    if (fd_ < 0) return fail(Status::error(ErrorCode::internal, "write", target_, "not open"));
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) return fail(os_error(target_, "writing failed", errno));
    if (::rename(temp_.c_str(), target_.c_str()) != 0)
        return fail(os_error(target_, "writing failed", errno));
    temp_.clear();
    unregister_temp(slot_);
    slot_ = -1;
    return {};
}

Status write_file_atomically(const std::string& path, const unsigned char* bytes,
                             std::size_t size) {
    return write_files_atomically({{path, bytes, size}});
}

Status write_files_atomically(const std::vector<FileBytes>& files) {
    struct Pending {
        std::string temp;
        int slot;
        std::string backup;  // hard link to the old target ("" when there was none)
        int backup_slot = -1;
    };
    std::vector<Pending> pending;
    auto discard = [&](std::size_t from) {
        for (std::size_t i = from; i < pending.size(); ++i) {
            ::unlink(pending[i].temp.c_str());
            unregister_temp(pending[i].slot);
        }
    };
    auto drop_backups = [&] {
        for (Pending& p : pending) {
            if (p.backup.empty()) continue;
            ::unlink(p.backup.c_str());
            unregister_temp(p.backup_slot);
        }
    };
    for (const FileBytes& f : files) {
        std::string temp;
        int slot = -1;
        const int fd = create_temp(f.path, temp, slot);
        if (fd < 0) {
            const int err = errno;
            discard(0);
            return os_error(f.path, "cannot create a file in its folder", err);
        }
        pending.push_back({temp, slot, {}, -1});
        int err = write_all(fd, f.bytes, f.size);
        if (::close(fd) != 0 && err == 0) err = errno;
        if (err != 0) {
            discard(0);
            return os_error(f.path, "writing failed", err);
        }
    }
    // All or none: an old target is kept as a hard link beside it until every
    // new file is in place, so a failed rename puts the old set back exactly.
    if (files.size() > 1) {
        for (std::size_t i = 0; i < files.size(); ++i) {
            struct stat st {};
            if (::lstat(files[i].path.c_str(), &st) != 0 || S_ISDIR(st.st_mode)) continue;
            const fs::path target(files[i].path);
            std::string backup = (target.parent_path() / temp_name_for(target)).string();
            const int slot = register_temp(backup);
            if (::link(files[i].path.c_str(), backup.c_str()) != 0) {
                const int err = errno;
                unregister_temp(slot);
                drop_backups();
                discard(0);
                return os_error(files[i].path,
                                "cannot keep the old file until the new set is written", err);
            }
            pending[i].backup = std::move(backup);
            pending[i].backup_slot = slot;
        }
    }
    // A signal from here on puts the old set back too: before each rename, a
    // kept old file is registered to be renamed back, and a target that did
    // not exist to be removed (harmless if the signal comes first).
    std::vector<std::unique_ptr<PendingRestore>> restore(files.size());
    std::vector<std::unique_ptr<PendingFile>> remove_new(files.size());
    auto drop_undo = [&] {
        restore.clear();
        remove_new.clear();
    };
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (files.size() > 1) {
            if (pending[i].backup.empty()) {
                remove_new[i] = std::make_unique<PendingFile>(files[i].path);
            } else {
                restore[i] = std::make_unique<PendingRestore>(pending[i].backup, files[i].path);
                if (restore[i]->registered()) {  // it now owns the kept file
                    unregister_temp(pending[i].backup_slot);
                    pending[i].backup_slot = -1;
                }
            }
        }
        if (::rename(pending[i].temp.c_str(), files[i].path.c_str()) != 0) {
            const int err = errno;
            for (std::size_t k = 0; k < i; ++k) {  // back to the old set
                if (pending[k].backup.empty()) {
                    ::unlink(files[k].path.c_str());
                } else if (::rename(pending[k].backup.c_str(), files[k].path.c_str()) == 0) {
                    pending[k].backup.clear();
                }
            }
            drop_undo();
            drop_backups();
            discard(i);
            return os_error(files[i].path, "writing failed", err);
        }
        unregister_temp(pending[i].slot);
    }
    drop_undo();
    drop_backups();
    return {};
}

}  // namespace detail
}  // namespace bumpkit
