#include "contract.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <future>

namespace fs = std::filesystem;

namespace bumpkit::test {

std::string read_bytes(const std::string& path) {
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    if (ec) return {};
    std::string data(static_cast<std::size_t>(size), '\0');
    std::ifstream f(path, std::ios::binary);
    f.read(data.data(), static_cast<std::streamsize>(data.size()));
    data.resize(static_cast<std::size_t>(f.gcount()));
    return data;
}

void write_bytes(const std::string& path, const std::string& data) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(data.data(), static_cast<std::streamsize>(data.size()));
}

namespace {

std::string lower(std::string s) {
    for (char& c : s)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string quoted_list(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v)
        out += (out.empty() ? "'" : ", '") + s + "'";
    return out;
}

}  // namespace

bool contains(const std::string& haystack, const std::string& needle) {
    return lower(haystack).find(lower(needle)) != std::string::npos;
}

Snapshot snapshot(const std::string& dir) {
    Snapshot s;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
        s[e.path().filename().string()] =
            e.is_directory() ? std::string("<dir>") : read_bytes(e.path().string());
    return s;
}

std::string changes(const Snapshot& before, const Snapshot& after) {
    std::string out;
    for (const auto& [name, data] : after) {
        const auto it = before.find(name);
        if (it == before.end())
            out += " added '" + name + "' (" + std::to_string(data.size()) + " bytes)" +
                   (name.find(".bumpkit-tmp-") != std::string::npos ? " [leftover temp file]" : "");
        else if (it->second != data)
            out += " changed '" + name + "' (" + std::to_string(it->second.size()) + " -> " +
                   std::to_string(data.size()) + " bytes)";
    }
    for (const auto& [name, data] : before)
        if (!after.count(name)) out += " removed '" + name + "'";
    return out;
}

std::vector<std::string> temp_files(const std::string& dir) {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
        if (e.path().filename().string().find(".bumpkit-tmp-") != std::string::npos)
            out.push_back(e.path().filename().string());
    return out;
}

std::vector<RunResult> run_all(const std::vector<Args>& runs) {
    std::vector<std::future<RunResult>> pending;
    pending.reserve(runs.size());
    for (const Args& a : runs)
        pending.push_back(std::async(std::launch::async, [a] { return run_bumpkit(a); }));
    std::vector<RunResult> results;
    results.reserve(runs.size());
    for (auto& p : pending)
        results.push_back(p.get());
    return results;
}

std::string contract_problems(const RunResult& r, const Expected& e) {
    std::vector<std::string> problems;
    if (std::find(e.exit_codes.begin(), e.exit_codes.end(), r.exit_code) == e.exit_codes.end())
        problems.push_back(
            "exit code " + std::to_string(r.exit_code) + ", documented " +
            (e.exit_codes.empty() ? std::string("?") : std::to_string(e.exit_codes.front())));
    if (const int n = line_count(r.err); n != 1)
        problems.push_back("stderr has " + std::to_string(n) + " lines, not 1");
    if (r.err.rfind("bumpkit: error: ", 0) != 0)
        problems.push_back("stderr does not start with 'bumpkit: error: '");
    else if (r.err.back() != '\n')
        problems.push_back("stderr does not end with a newline");
    if (!r.out.empty()) problems.push_back("stdout is not empty");
    for (const auto& s : e.all_of)
        if (!contains(r.err, s)) problems.push_back("stderr does not name '" + s + "'");
    if (!e.any_of.empty() && std::none_of(e.any_of.begin(), e.any_of.end(),
                                          [&](const std::string& s) { return contains(r.err, s); }))
        problems.push_back("stderr names no cause among " + quoted_list(e.any_of));
    std::string list;
    for (const auto& p : problems)
        list += "\n  - " + p;
    return list;
}

void expect_clean_failure(const RunResult& r, const Expected& e) {
    const std::string list = contract_problems(r, e);
    if (list.empty()) return;
    ADD_FAILURE() << "failed run breaks the contract:" << list << "\n  stdout: " << r.out
                  << (r.out.empty() || r.out.back() != '\n' ? "\n" : "") << "  stderr: " << r.err;
}

ScopedLimit::ScopedLimit(int resource, rlim_t soft) : resource_(resource) {
    ok_ = ::getrlimit(resource_, &saved_) == 0;
    if (!ok_) return;
    rlimit l = saved_;
    l.rlim_cur = std::min(soft, saved_.rlim_max);
    ok_ = ::setrlimit(resource_, &l) == 0;
}

ScopedLimit::~ScopedLimit() {
    if (ok_) ::setrlimit(resource_, &saved_);
}

bool under_address_sanitizer() {
#if defined(__SANITIZE_ADDRESS__)  // GCC
    return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)  // clang
    return true;
#else
    return false;
#endif
#else
    return false;
#endif
}

}  // namespace bumpkit::test
