// bumpkit command line: splits a chain at "then", parses each segment into a
// stage (or a standalone subcommand), runs it, and turns every failure into
// one line on stderr and a documented exit code:
//   0 ok, 1 check failed, 2 usage, 3 input (also: out of memory), 4 output,
//   5 internal.
#include <unistd.h>

#include <algorithm>
#include <iostream>

#include "common.hpp"
#include "guard.hpp"
#include "parse_chain.hpp"
#include "stage.hpp"

namespace {

using namespace bumpkit;

int run(int argc, char** argv) {
    std::vector<std::string> args(argv + 1, argv + argc);
    // batch parses its own arguments: its chain follows "--" and may contain "then".
    if (!args.empty() && args.front() == "batch")
        return cli::run_batch(std::vector<std::string>(args.begin() + 1, args.end()));
    // Out of memory (even while the command line is parsed) names the
    // subcommand's first operand; the parsed chain names its input later.
    if (!args.empty()) {
        const auto operand = std::find_if(args.begin() + 1, args.end(), [](const std::string& a) {
            return a.rfind('-', 0) != 0;
        });
        if (operand != args.end()) cli::set_current_file(*operand);
    }
    cli::ParsedCommand p = cli::parse_command(cli::split_chain(args));
    if (p.exit_code >= 0) return p.exit_code;
    if (p.action) {
        // bench, lut, batch's own runs: the progress line on a terminal.
        const bool quiet = std::find(args.begin(), args.end(), "-q") != args.end() ||
                           std::find(args.begin(), args.end(), "--quiet") != args.end();
        const bool forced = std::find(args.begin(), args.end(), "--progress") != args.end();
        cli::set_phase(args.front().c_str(), "running");
        const cli::ProgressLine progress(forced || (!quiet && ::isatty(2) == 1), forced);
        return p.action();
    }
    if (p.stages.empty()) return 0;
    // fd 1 was closed at start and is /dev/null now: image data would vanish.
    if (cli::stdout_closed_at_start())
        for (const auto& stage : p.stages)
            if (stage->output == "-")
                return cli::report(
                    Status::error(ErrorCode::output, "write", "-", "standard output is closed"));
    if (p.stages.front()->input.empty() && std::string(p.stages.front()->name()) != "synth")
        return cli::report(Status::error(ErrorCode::usage, p.stages.front()->name(), "",
                                         "an input file is required"));
    return cli::run_chain(p.stages);
}

}  // namespace

int main(int argc, char** argv) {
    cli::ProcessGuard guard;
    cli::ProcessGuard::running(true);
    int code = 0;
    try {
        code = run(argc, argv);
    } catch (const std::bad_alloc&) {
        code = cli::report(cli::out_of_memory());
    } catch (const std::exception& e) {
        code = cli::report(Status::error(ErrorCode::internal, "bumpkit", "", e.what()));
    }
    cli::ProcessGuard::running(false);
    return code;
}
