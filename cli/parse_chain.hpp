// Parsing a command line into a chain of stages or a standalone command.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "stage.hpp"

namespace bumpkit::cli {

struct ParsedCommand {
    std::vector<std::unique_ptr<Stage>> stages;  ///< a chain (possibly one stage)
    Action action;                               ///< a standalone command
    int exit_code = -1;  ///< >= 0: parsing ended the run (help, usage error)
};

/// Splits arguments (without the program name) at "then".
std::vector<std::vector<std::string>> split_chain(const std::vector<std::string>& args);

/// Parses each segment into a stage; a standalone command must stand alone.
/// `quiet_errors` suppresses CLI11's help output (batch re-parses per file).
ParsedCommand parse_command(const std::vector<std::vector<std::string>>& segments);

}  // namespace bumpkit::cli
