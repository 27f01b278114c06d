// bumpkit: how long this process spent reading and writing image files.
//
// Every read_image* and write_image* call adds its wall time (reading the
// bytes, checking and decoding them; encoding, writing and renaming) to
// process-wide counters, so a tool can say how a run's time divides between
// its I/O and the rest (`bumpkit ... --timings`, docs/performance.md).
// Calls made at the same time from several threads add up: the read time can
// exceed the wall time then.
#pragma once

#include <cstdint>

namespace bumpkit {

struct IoTimings {
    double read_seconds = 0;   ///< inside read_image, read_image_info, read_image_subimages
    double write_seconds = 0;  ///< inside write_image, write_images, write_file
    std::uint64_t reads = 0;   ///< completed read calls (successful or not)
    std::uint64_t writes = 0;  ///< completed write calls (successful or not)
};

/// The counters since the process started. Thread-safe.
[[nodiscard]] IoTimings io_timings() noexcept;

}  // namespace bumpkit
