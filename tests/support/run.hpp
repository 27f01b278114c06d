// Test support: run the bumpkit binary and capture what it did.
#pragma once

#include <string>
#include <vector>

namespace bumpkit::test {

struct RunResult {
    int exit_code = -1;  ///< exit status, or 128 + signal when killed
    std::string out;     ///< stdout
    std::string err;     ///< stderr
};

/// Runs the bumpkit executable under test (BUMPKIT_EXE) with `args`, no
/// shell involved. `stdin_data` is piped to its standard input.
RunResult run_bumpkit(const std::vector<std::string>& args, const std::string& stdin_data = {});

/// A fresh empty directory under the test temp folder, removed at exit.
std::string temp_dir(const std::string& name);

/// Path of a file in the project's testdata/ folder.
std::string testdata(const std::string& relative);

/// Number of lines in `s` (a trailing newline does not start a line).
int line_count(const std::string& s);

}  // namespace bumpkit::test
