// bumpkit batch: the plan (see batch_plan.hpp).
#include "batch_plan.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <map>
#include <set>

#include "bumpkit/content_hash.hpp"
#include "bumpkit/io.hpp"
#include "bumpkit/validate.hpp"

namespace bumpkit::cli {
namespace {

namespace fs = std::filesystem;

Status plan_error(const std::string& file, const std::string& cause,
                  ErrorCode code = ErrorCode::usage) {
    return Status::error(code, "batch", file, cause);
}

std::string lower_extension(const fs::path& p) {
    std::string ext = p.extension().string();
    for (char& c : ext)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

// Paths the file system refuses (a component over 255 bytes, ...) keep their
// spelling; opening them later fails with the file named.
std::string canonical(const std::string& p) {
    std::error_code ec;
    const auto c = fs::weakly_canonical(p, ec);
    return ec ? p : c.string();
}

struct Found {
    ManifestEntry entry;
    bool walked = false;  ///< found by a folder walk (not named)
};

std::string plural(std::size_t n, const char* one, const char* many) {
    return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

Result<std::string> expand_template(const std::string& tpl, const std::string& input,
                                    const std::string& root) {
    const fs::path in(input);
    const fs::path dir = in.parent_path();
    std::string rel;
    if (!root.empty()) {
        std::error_code ec;
        rel = fs::relative(dir, root, ec).string();
        if (ec || rel == ".") rel.clear();
    }
    std::string ext = in.extension().string();
    if (!ext.empty()) ext.erase(0, 1);
    std::string out;
    for (std::size_t i = 0; i < tpl.size(); ++i) {
        const char c = tpl[i];
        if ((c == '{' || c == '}') && i + 1 < tpl.size() && tpl[i + 1] == c) {
            out += c;
            ++i;
            continue;
        }
        if (c == '}') return plan_error(tpl, "unmatched '}' in -o (write '}}' for a brace)");
        if (c != '{') {
            out += c;
            continue;
        }
        const auto close = tpl.find('}', i);
        if (close == std::string::npos)
            return plan_error(tpl, "unclosed '{' in -o (write '{{' for a brace)");
        const std::string key = tpl.substr(i + 1, close - i - 1);
        if (key == "dir")
            out += dir.empty() ? "." : dir.string();
        else if (key == "reldir")
            out += rel.empty() ? "." : rel;
        else if (key == "stem")
            out += in.stem().string();
        else if (key == "name")
            out += in.filename().string();
        else if (key == "ext")
            out += ext;
        else
            return plan_error(tpl, "unknown field {" + key +
                                       "} in -o (fields: {dir} {reldir} {stem} {name} {ext})");
        i = close;
    }
    return fs::path(out).lexically_normal().string();
}

Status parse_shard(const std::string& text, int& index, int& count) {
    const auto slash = text.find('/');
    auto whole = [](std::string_view s, int& v) {
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        return r.ec == std::errc() && r.ptr == s.data() + s.size();
    };
    if (slash == std::string::npos || !whole(std::string_view(text).substr(0, slash), index) ||
        !whole(std::string_view(text).substr(slash + 1), count) || count < 1 || count > 100000 ||
        index < 1 || index > count)
        return plan_error("", "--shard '" + text + "' is not K/N with 1 <= K <= N (e.g. 2/8)");
    return {};
}

int shard_of(const std::string& output, int count) {
    return 1 + static_cast<int>(content_hash(output.data(), output.size()) %
                                static_cast<std::uint64_t>(count));
}

Status make_plan(const PlanOptions& o, const std::vector<std::string>& stage_names, Plan& plan) {
    std::vector<Found> found;
    if (!o.manifest.empty()) {
        std::vector<ManifestEntry> listed;
        if (Status s = read_manifest(o.manifest, stage_names, listed); !s) return s;
        for (ManifestEntry& e : listed)
            found.push_back({std::move(e), false});
    }
    if (!o.inputs.empty() && o.out_template.empty())
        return plan_error("", "-o TEMPLATE is needed for inputs given on the command line");
    std::map<std::string, std::size_t> by_extension;  // skipped by --extensions
    std::size_t hidden = 0;
    for (const std::string& in : o.inputs) {
        std::error_code ec;
        const auto st = fs::status(in, ec);
        std::vector<fs::path> files;
        std::string root;
        const bool folder = fs::is_directory(st);
        if (folder) {
            root = in;
            for (auto it = fs::recursive_directory_iterator(in, ec);
                 !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
                if (!it->is_regular_file()) continue;
                const fs::path& p = it->path();
                if (p.filename().string()[0] == '.') {
                    ++hidden;  // temporaries of writes in progress among them
                    continue;
                }
                const std::string ext = lower_extension(p);
                if (std::find(o.extensions.begin(), o.extensions.end(), ext) ==
                    o.extensions.end()) {
                    ++by_extension[ext];
                    continue;
                }
                files.push_back(p);
            }
            std::sort(files.begin(), files.end());  // a fixed order, whatever the file system's
        } else if (fs::exists(st)) {
            files.push_back(in);
        } else {
            return plan_error(in, "no such file or folder", ErrorCode::input);
        }
        for (const fs::path& f : files) {
            Found x;
            x.walked = folder;
            x.entry.input = f.lexically_normal().string();
            auto out = expand_template(o.out_template, x.entry.input, root);
            if (!out) return out.status();
            x.entry.output = out.value();
            x.entry.origin = in;
            x.entry.extra.assign(stage_names.size(), {});
            found.push_back(std::move(x));
        }
    }
    for (const auto& [ext, n] : by_extension)
        plan.skipped.push_back(plural(n, "file", "files") +
                               " skipped: " + (ext.empty() ? std::string("no extension") : ext) +
                               " is not in --extensions");
    if (hidden)
        plan.skipped.push_back(plural(hidden, "hidden file", "hidden files") +
                               " skipped (names starting with '.')");

    // Outputs of this plan found by a folder walk are not inputs: a tree that
    // holds its own outputs builds the same set on every run.
    std::set<std::string> outputs;
    for (const Found& f : found)
        outputs.insert(canonical(f.entry.output));
    std::size_t own = 0;
    std::set<std::string> walked;  // inputs a folder walk found
    for (const Found& f : found)
        if (f.walked) walked.insert(f.entry.input);
    std::vector<ManifestEntry> entries;
    for (Found& f : found) {
        if (f.walked && outputs.count(canonical(f.entry.input))) {
            ++own;
            continue;
        }
        entries.push_back(std::move(f.entry));
    }
    if (own)
        plan.skipped.push_back(plural(own, "file", "files") + " skipped: outputs of this batch");
    if (o.skip_normal_maps) {
        // Only what a folder walk found: a file named on the command line
        // or in a manifest was asked for. Unreadable files stay (their job
        // reports why).
        std::size_t normal_maps = 0;
        std::erase_if(entries, [&](const ManifestEntry& e) {
            if (!walked.count(e.input)) return false;
            auto img = read_image(e.input);
            const bool skip = img && looks_like_normal_map(img.value().pixels.view());
            normal_maps += skip ? 1 : 0;
            return skip;
        });
        if (normal_maps)
            plan.skipped.push_back(plural(normal_maps, "file", "files") +
                                   " skipped: tangent-space normal maps (--skip-normal-maps)");
    }
    if (entries.empty()) {
        std::string why = "no inputs (give files, folders or --manifest)";
        if (!plan.skipped.empty()) why = "no inputs: " + plan.skipped.front();
        return plan_error("", why);
    }
    // Refused before any work: two inputs to one output, or an output that is
    // an input named on the command line or in the manifest.
    std::map<std::string, std::string> seen;
    std::set<std::string> inputs;
    for (const ManifestEntry& e : entries)
        inputs.insert(canonical(e.input));
    for (const ManifestEntry& e : entries) {
        const std::string key = canonical(e.output);
        if (auto it = seen.find(key); it != seen.end())
            return plan_error(e.output,
                              "both " + it->second + " and " + e.input + " map to this output");
        if (inputs.count(key))
            return plan_error(e.output, "this output is also an input", ErrorCode::output);
        seen[key] = e.input;
    }
    plan.total = entries.size();
    if (o.shard_count > 1)
        entries.erase(std::remove_if(entries.begin(), entries.end(),
                                     [&](const ManifestEntry& e) {
                                         return shard_of(e.output, o.shard_count) != o.shard_index;
                                     }),
                      entries.end());
    plan.entries = std::move(entries);
    return {};
}

}  // namespace bumpkit::cli
