// Atomic file replacement: temporary file, checked writes, rename.
#include "atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "bumpkit/io.hpp"

namespace bumpkit {
namespace {

namespace fs = std::filesystem;

// Temporary files being written, for remove_pending_temp_files(), which may
// run in a signal handler: a fixed table, no locks, no allocation there.
// State 0 = free, 1 = being filled, 2 = active.
struct Slot {
    std::atomic<int> state{0};
    char path[4096] = {};
};
Slot g_slots[64];

int register_temp(const std::string& path) {
    if (path.size() >= sizeof(Slot::path)) return -1;
    for (int i = 0; i < 64; ++i) {
        int expected = 0;
        if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
            std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
            g_slots[i].state.store(2);
            return i;
        }
    }
    return -1;  // table full: the file is still removed on ordinary failures
}

void unregister_temp(int slot) {
    if (slot >= 0) g_slots[slot].state.store(0);
}

std::string temp_name_for(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    // Hidden, marked and unique per process and call; never a valid output name.
    std::string name(1, '.');  // (built with append: GCC 12 warns falsely on "." + string)
    name.append(target.filename().string());
    name.append(".bumpkit-tmp-");
    name.append(std::to_string(::getpid()));
    name.append("-");
    name.append(std::to_string(counter.fetch_add(1)));
    return name;
}

Status os_error(const std::string& path, const char* doing, int err) {
    return Status::error(ErrorCode::output, "write", path,
                         std::string(doing) + ": " + std::strerror(err));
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

}  // namespace

void remove_pending_temp_files() noexcept {
    for (Slot& s : g_slots)
        if (s.state.load() == 2) ::unlink(s.path);
}

namespace detail {

PendingFile::PendingFile(const std::string& path) : slot_(register_temp(path)) {}
PendingFile::~PendingFile() {
    unregister_temp(slot_);
}

Status write_file_atomically(const std::string& path, const unsigned char* bytes,
                             std::size_t size) {
    return write_files_atomically({{path, bytes, size}});
}

Status write_files_atomically(const std::vector<FileBytes>& files) {
    struct Pending {
        std::string temp;
        int slot;
    };
    std::vector<Pending> pending;
    auto discard = [&](std::size_t from) {
        for (std::size_t i = from; i < pending.size(); ++i) {
            ::unlink(pending[i].temp.c_str());
            unregister_temp(pending[i].slot);
        }
    };
    for (const FileBytes& f : files) {
        const fs::path target(f.path);
        const std::string temp = (target.parent_path() / temp_name_for(target)).string();
        const int slot = register_temp(temp);
        const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0) {
            const int err = errno;
            unregister_temp(slot);
            discard(0);
            return os_error(f.path, "cannot create a file in its folder", err);
        }
        pending.push_back({temp, slot});
        int err = write_all(fd, f.bytes, f.size);
        if (::close(fd) != 0 && err == 0) err = errno;
        if (err != 0) {
            discard(0);
            return os_error(f.path, "writing failed", err);
        }
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (::rename(pending[i].temp.c_str(), files[i].path.c_str()) != 0) {
            const int err = errno;
            for (std::size_t k = 0; k < i; ++k)  // all or none
                ::unlink(files[k].path.c_str());
            discard(i);
            return os_error(files[i].path, "writing failed", err);
        }
        unregister_temp(pending[i].slot);
    }
    return {};
}

}  // namespace detail
}  // namespace bumpkit
