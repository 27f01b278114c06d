// bumpkit command line: splits a chain at "then", parses each segment into a
// stage (or a standalone subcommand), runs it, and turns every failure into
// one line on stderr and a documented exit code:
//   0 ok, 1 check failed, 2 usage, 3 input, 4 output, 5 internal.
#include <algorithm>
#include <iostream>

#include "common.hpp"
#include "guard.hpp"
#include "stage.hpp"

namespace {

using namespace bumpkit;

// Parses one segment of the command line (a subcommand and its options)
// into a stage or a standalone action. Returns an exit code when parsing
// ended the run (help, version, usage error), -1 otherwise.
int parse_segment(std::vector<std::string> args, bool chained, std::unique_ptr<cli::Stage>& stage,
                  cli::Action& action) {
    CLI::App app{"bumpkit: normal maps for texture and asset pipelines", "bumpkit"};
    app.set_version_flag("--version", std::string("bumpkit ") + BUMPKIT_VERSION_STRING);
    app.require_subcommand(1);
    app.footer(
        "Chains: run several stages in one invocation, e.g.\n"
        "  bumpkit from-height h.png then polar --bits 16 then shade -o preview.png\n"
        "Every stage after the first reads the previous stage's result; -o is optional except on "
        "the last.");
    cli::Registry registry{app, action, stage};
    cli::add_from_height(registry);
    cli::add_polar(registry);
    cli::add_shade(registry);
    cli::add_synth(registry);
    cli::add_lut(registry);
    cli::add_bench(registry);
    if (chained && args.size() >= 1) args.insert(args.begin() + 1, cli::kChained);
    std::reverse(args.begin(), args.end());  // CLI11 takes the arguments reversed
    try {
        app.parse(args);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "bumpkit: error: usage: " << e.what() << " (see bumpkit --help)\n";
        return static_cast<int>(ErrorCode::usage);
    }
    return -1;
}

int run(int argc, char** argv) {
    // Split at "then": each segment is one stage of a chain.
    std::vector<std::vector<std::string>> segments(1);
    for (int i = 1; i < argc; ++i) {
        if (std::string(argv[i]) == "then")
            segments.emplace_back();
        else
            segments.back().emplace_back(argv[i]);
    }
    std::vector<std::unique_ptr<cli::Stage>> stages;
    cli::Action action;
    for (std::size_t k = 0; k < segments.size(); ++k) {
        std::unique_ptr<cli::Stage> stage;
        cli::Action standalone;
        if (segments.size() > 1 && segments[k].empty())
            return cli::report(
                Status::error(ErrorCode::usage, "usage", "", "'then' must separate two stages"));
        if (const int code = parse_segment(segments[k], k > 0, stage, standalone); code >= 0)
            return code;
        if (standalone) {
            if (segments.size() > 1)
                return cli::report(
                    Status::error(ErrorCode::usage, "usage", "",
                                  segments[k].front() + " cannot be part of a chain"));
            action = standalone;
        } else if (stage) {
            if (k == 0 && stage->input == cli::kChained) stage->input.clear();
            stages.push_back(std::move(stage));
        }
    }
    if (action) return action();
    if (stages.empty()) return 0;
    if (stages.front()->input.empty() && std::string(stages.front()->name()) != "synth")
        return cli::report(Status::error(ErrorCode::usage, stages.front()->name(), "",
                                         "an input file is required"));
    return cli::run_chain(stages);
}

}  // namespace

int main(int argc, char** argv) {
    cli::ProcessGuard guard;
    cli::ProcessGuard::running(true);
    int code = 0;
    try {
        code = run(argc, argv);
    } catch (const std::bad_alloc&) {
        code = cli::report(Status::error(ErrorCode::internal, "bumpkit", "", "out of memory"));
    } catch (const std::exception& e) {
        code = cli::report(Status::error(ErrorCode::internal, "bumpkit", "", e.what()));
    }
    cli::ProcessGuard::running(false);
    return code;
}
