#include "manifest.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>

namespace bumpkit::cli {
namespace {

namespace fs = std::filesystem;

// Splits a manifest line into words; "double quotes" group, \" escapes.
Result<std::vector<std::string>> words(const std::string& line, const std::string& where) {
    std::vector<std::string> out;
    std::string cur;
    bool quoted = false, any = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (c == '\\' && i + 1 < line.size()) {
            cur += line[++i];
            any = true;
        } else if (c == '"') {
            quoted = !quoted;
            any = true;
        } else if (!quoted && (c == ' ' || c == '\t')) {
            if (any) out.push_back(cur);
            cur.clear();
            any = false;
        } else if (!quoted && c == '#' && !any) {
            break;  // comment
        } else {
            cur += c;
            any = true;
        }
    }
    if (quoted) return Status::error(ErrorCode::input, "batch", where, "unterminated quote");
    if (any) out.push_back(cur);
    return out;
}

}  // namespace

Status parse_manifest(std::istream& f, const std::string& path,
                      const std::vector<std::string>& stage_names,
                      std::vector<ManifestEntry>& entries) {
    const fs::path base = fs::path(path).parent_path();
    int number = 0;
    for (std::string line; std::getline(f, line);) {
        ++number;
        const std::string where = path + ":" + std::to_string(number);
        if (line.find('\0') != std::string::npos)
            return Status::error(ErrorCode::input, "batch", where,
                                 "NUL byte in the line (not a text manifest)");
        if (line.size() > kMaxManifestLine)
            return Status::error(ErrorCode::input, "batch", where,
                                 "line of " + std::to_string(line.size()) + " bytes (at most " +
                                     std::to_string(kMaxManifestLine) + ")");
        auto w = words(line, where);
        if (!w) return Status::error(ErrorCode::input, "batch", where, w.status().cause());
        if (w.value().empty()) continue;
        if (w.value().size() < 2)
            return Status::error(ErrorCode::input, "batch", where,
                                 "expected INPUT OUTPUT [options]");
        ManifestEntry e;
        auto resolve = [&](const std::string& p) {
            return fs::path(p).is_absolute() ? p : (base / p).lexically_normal().string();
        };
        for (std::size_t k = 0; k < 2; ++k)
            if (w.value()[k].size() > kMaxManifestPath)
                return Status::error(ErrorCode::input, "batch", where,
                                     std::string(k == 0 ? "input" : "output") + " path of " +
                                         std::to_string(w.value()[k].size()) + " bytes (at most " +
                                         std::to_string(kMaxManifestPath) + ")");
        e.input = resolve(w.value()[0]);
        e.output = resolve(w.value()[1]);
        e.origin = where;
        e.extra.assign(stage_names.size(), {});
        std::size_t stage = 0;
        for (std::size_t i = 2; i < w.value().size(); ++i) {
            const std::string& t = w.value()[i];
            if (t.size() > 1 && t[0] == '@') {
                const auto it = std::find(stage_names.begin(), stage_names.end(), t.substr(1));
                if (it == stage_names.end())
                    return Status::error(ErrorCode::input, "batch", where,
                                         "'" + t + "' names no stage of the chain");
                stage = static_cast<std::size_t>(it - stage_names.begin());
                continue;
            }
            e.extra[stage].push_back(t);
        }
        entries.push_back(std::move(e));
    }
    return {};
}

Status read_manifest(const std::string& path, const std::vector<std::string>& stage_names,
                     std::vector<ManifestEntry>& entries) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return Status::error(ErrorCode::input, "batch", path, "cannot read the manifest");
    return parse_manifest(f, path, stage_names, entries);
}

}  // namespace bumpkit::cli
