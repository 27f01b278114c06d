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
    std::string error;   ///< with collect_errors: the usage error, not printed
};

/// An option of a subcommand as registered (for tests generated from the
/// option lists: keys, neutrality).
struct OptionInfo {
    std::string name;  ///< "--light", or a positional's name
    bool flag = false;
    bool positional = false;
    std::string type_name;  ///< "FLOAT", "NAME", "up|down", ...
};

/// Every option of `subcommand` ("" list when there is no such subcommand).
std::vector<OptionInfo> subcommand_options(const std::string& subcommand);

/// Splits arguments (without the program name) at "then".
std::vector<std::vector<std::string>> split_chain(const std::vector<std::string>& args);

/// Parses each segment into a stage; a standalone command must stand alone.
/// Usage errors are printed, or with `collect_errors` (batch, which re-parses
/// per file and reports per file) kept in ParsedCommand::error.
ParsedCommand parse_command(const std::vector<std::vector<std::string>>& segments,
                            bool collect_errors = false);

}  // namespace bumpkit::cli
