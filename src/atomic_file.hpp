// Private: atomic file replacement with checked writes.
#pragma once

#include <cstddef>
#include <string>

#include "bumpkit/status.hpp"

namespace bumpkit::detail {

/// Writes `bytes` to a hidden temporary file in the target's folder
/// (".<name>.bumpkit-tmp-<pid>-<n>"), checking every write and the close
/// (so a full disk or a file size limit is an error, not a short file), then
/// renames it over `path`. On any failure the temporary file is removed and
/// an existing `path` is untouched. While the write is in progress the
/// temporary file is registered for remove_pending_temp_files().
Status write_file_atomically(const std::string& path, const unsigned char* bytes, std::size_t size);

}  // namespace bumpkit::detail
