// bumpkit batch, part 1: the plan. Which files, which outputs, which shard:
// template expansion, the folder walk (with what it skipped and why),
// collisions, and the farm-shard filter. No file is written here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bumpkit/status.hpp"
#include "manifest.hpp"

namespace bumpkit::cli {

/// File endings a folder walk takes unless --extensions says otherwise.
inline const std::vector<std::string> kDefaultExtensions{".png", ".tif",  ".tiff", ".exr", ".tga",
                                                         ".jpg", ".jpeg", ".dds",  ".bmp", ".hdr"};

struct PlanOptions {
    std::vector<std::string> inputs;  ///< files or folders (recursive)
    std::string out_template;
    std::string manifest;
    std::vector<std::string> extensions = kDefaultExtensions;
    /// Folder walks leave out files that look like tangent-space normal maps
    /// (looks_like_normal_map: each is read once more, at planning).
    bool skip_normal_maps = false;
    int shard_index = 1;  ///< --shard K/N: 1 <= K <= N
    int shard_count = 1;
};

struct Plan {
    std::vector<ManifestEntry> entries;  ///< this shard's share, in a fixed order
    std::size_t total = 0;               ///< entries of every shard
    /// What the folder walk left out, one line per reason:
    /// "3 files skipped: .dds is not in --extensions".
    std::vector<std::string> skipped;
};

/// The output path of `input` under `tpl`: {dir} (the input's folder),
/// {reldir} (relative to `root`, the folder given), {stem}, {name}, {ext};
/// "{{" and "}}" stand for braces. Unknown fields and unclosed braces are
/// usage errors.
Result<std::string> expand_template(const std::string& tpl, const std::string& input,
                                    const std::string& root);

/// "K/N" into index and count.
Status parse_shard(const std::string& text, int& index, int& count);

/// The shard (1..count) that builds `output`: a hash of the output path, so
/// adding or removing a file moves no other file to another shard.
int shard_of(const std::string& output, int count);

/// Builds the plan: manifest lines and inputs, then (refused before any
/// work, naming both files) two inputs that map to one output and an output
/// that is an input given by name; files a folder walk finds that are
/// outputs of this plan are skipped (and said), so outputs inside the input
/// tree do not feed the next run. Then the shard filter.
Status make_plan(const PlanOptions& options, const std::vector<std::string>& stage_names,
                 Plan& plan);

}  // namespace bumpkit::cli
