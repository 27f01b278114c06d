// Private: atomic file replacement with checked writes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bumpkit/status.hpp"

namespace bumpkit::detail {

/// Writes `bytes` to a hidden temporary file in the target's folder
/// (".<name>.bumpkit-tmp-<pid>-<n>"), checking every write and the close
/// (so a full disk or a file size limit is an error, not a short file), then
/// renames it over `path`. On any failure the temporary file is removed and
/// an existing `path` is untouched. While the write is in progress the
/// temporary file is registered for remove_pending_temp_files().
Status write_file_atomically(const std::string& path, const unsigned char* bytes, std::size_t size);

/// Registers a scratch file, or an empty scratch folder, for
/// remove_pending_temp_files() while alive (removed by a signal or an
/// unexpected exit); the owner removes it.
class PendingFile {
public:
    explicit PendingFile(const std::string& path);
    ~PendingFile();
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;

private:
    int slot_;
};

/// Registers an old file kept aside (`kept`) for remove_pending_temp_files()
/// to rename back over `target` while alive (a signal during a multi-file
/// write restores the old set); the owner renames or removes it.
class PendingRestore {
public:
    PendingRestore(const std::string& kept, const std::string& target);
    ~PendingRestore();
    PendingRestore(const PendingRestore&) = delete;
    PendingRestore& operator=(const PendingRestore&) = delete;
    bool registered() const noexcept { return slot_ >= 0; }

private:
    int slot_;
};

/// A file written piece by piece, atomically: open() creates the hidden
/// temporary file of write_file_atomically (same name, registered for
/// remove_pending_temp_files() so a signal removes it), append() writes with
/// the same checks (short writes retried, EINTR, a full disk or a file size
/// limit an error), commit() closes (checked) and renames it over the
/// target. Until commit() succeeds the target is untouched; a writer
/// destroyed or failed before that removes its temporary file. After the
/// first error every call returns that error. For outputs too large to
/// encode in memory first (streamed from-height).
class AtomicFileWriter {
public:
    AtomicFileWriter() = default;
    ~AtomicFileWriter();
    AtomicFileWriter(const AtomicFileWriter&) = delete;
    AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

    /// Refuses a target that is one of `protected_paths`, a folder, or
    /// exists as anything but a regular file (a FIFO, a device: a rename
    /// would replace it); then creates the temporary file beside it.
    Status open(const std::string& target, const std::vector<std::string>& protected_paths = {});
    Status append(const unsigned char* bytes, std::size_t size);
    Status commit();
    /// Removes the temporary file now (what the destructor does).
    void discard() noexcept;

    std::uint64_t bytes_written() const noexcept { return written_; }
    /// The temporary file while open ("" before open and after commit).
    const std::string& temp_path() const noexcept { return temp_; }

private:
    Status fail(Status s);
    std::string target_, temp_;
    int fd_ = -1;
    int slot_ = -1;
    std::uint64_t written_ = 0;
    Status error_;
};

/// One file of write_files_atomically.
struct FileBytes {
    std::string path;
    const unsigned char* bytes = nullptr;
    std::size_t size = 0;
};

/// Writes several files, all or none: every file to its temporary first
/// (any failure removes them all and leaves the targets untouched), then
/// keeps each existing target as a hard link beside it, renames the new
/// files in order and only then drops the old ones. Should a rename fail
/// (rare: the temporaries sit in the targets' folders), the old files are
/// renamed back and the new ones removed: the targets are byte for byte what
/// they were, and none that did not exist before is left. A signal during the
/// renames (remove_pending_temp_files) restores the old set the same way.
Status write_files_atomically(const std::vector<FileBytes>& files);

}  // namespace bumpkit::detail
