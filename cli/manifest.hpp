// Batch manifests: one "INPUT OUTPUT [first-stage options] [@stage options ...]"
// per line; '#' starts a comment, "double quotes" group words, \ escapes.
#pragma once

#include <istream>
#include <string>
#include <vector>

#include "bumpkit/status.hpp"

namespace bumpkit::cli {

struct ManifestEntry {
    std::string input, output;
    std::vector<std::vector<std::string>> extra;  ///< per-entry options, per stage
    std::string origin;                           ///< where it came from ("list.txt:3")
};

constexpr std::size_t kMaxManifestLine = 1 << 20;  ///< 10000 options fit; a binary blob does not
constexpr std::size_t kMaxManifestPath = 4096;     ///< PATH_MAX on Linux

/// Parses a manifest read from `text`; `path` names it in errors and is the
/// folder relative paths are resolved against. `stage_names` are the chain's
/// stages, which '@name' switches to. Appends to `entries`; on the first bad
/// line returns an input error naming "path:line".
Status parse_manifest(std::istream& text, const std::string& path,
                      const std::vector<std::string>& stage_names,
                      std::vector<ManifestEntry>& entries);

/// parse_manifest of the file at `path`.
Status read_manifest(const std::string& path, const std::vector<std::string>& stage_names,
                     std::vector<ManifestEntry>& entries);

}  // namespace bumpkit::cli
