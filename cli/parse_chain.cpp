// Command-line parsing shared by main and batch.
#include "parse_chain.hpp"

#include "guard.hpp"

#include <algorithm>
#include <iostream>

namespace bumpkit::cli {
namespace {

// One segment (a subcommand and its options) into a stage or an action.
// Returns an exit code when parsing ended the run, -1 otherwise.
void register_all(CLI::App& app, Registry& registry) {
    add_from_height(registry);
    add_polar(registry);
    add_convert(registry);
    add_blend(registry);
    add_to_height(registry);
    add_mip(registry);
    add_compare(registry);
    add_validate(registry);
    add_shade(registry);
    add_synth(registry);
    add_lut(registry);
    add_bench(registry);
    app.add_subcommand(
        "batch",
        "Run a chain over many files, incrementally and in parallel (see bumpkit batch --help)");
}

int parse_segment(std::vector<std::string> args, bool chained, std::unique_ptr<Stage>& stage,
                  Action& action, std::string* error) {
    CLI::App app{"bumpkit: normal maps for texture and asset pipelines", "bumpkit"};
    app.set_version_flag("--version", std::string("bumpkit ") + BUMPKIT_VERSION_STRING);
    app.require_subcommand(1);
    app.footer(
        "Chains: run several stages in one invocation, e.g.\n"
        "  bumpkit from-height h.png then polar --bits 16 then shade -o preview.png\n"
        "Every stage after the first reads the previous stage's result; -o is optional except on "
        "the last.\n"
        "Batches: bumpkit batch INPUTS... --out TEMPLATE -- STAGE [options] [then STAGE ...] "
        "(bumpkit batch --help)");
    Registry registry{app, action, stage};
    register_all(app, registry);
    if (chained && !args.empty()) args.insert(args.begin() + 1, kChained);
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
        if (error)
            *error = e.what();
        else
            std::cerr << "bumpkit: error: usage: " << e.what() << " (see bumpkit --help)\n";
        return static_cast<int>(ErrorCode::usage);
    }
    // What the key and the provenance are made of: the options as parsed.
    if (stage && !app.get_subcommands().empty())
        stage->given = capture_given(*app.get_subcommands().front());
    return -1;
}

}  // namespace

std::vector<OptionInfo> subcommand_options(const std::string& subcommand) {
    CLI::App app;
    Action action;
    std::unique_ptr<Stage> stage;
    Registry registry{app, action, stage};
    register_all(app, registry);
    std::vector<OptionInfo> list;
    const CLI::App* sub = nullptr;
    try {
        sub = app.get_subcommand(subcommand);
    } catch (const CLI::Error&) {
        return list;
    }
    for (const CLI::Option* o : sub->get_options()) {
        OptionInfo info;
        info.name = option_name(*o);
        info.flag = o->get_expected_max() == 0;
        info.positional = o->get_lnames().empty() && o->get_snames().empty();
        info.type_name = o->get_type_name();
        list.push_back(std::move(info));
    }
    return list;
}

std::vector<std::vector<std::string>> split_chain(const std::vector<std::string>& args) {
    std::vector<std::vector<std::string>> segments(1);
    for (const std::string& a : args) {
        if (a == "then")
            segments.emplace_back();
        else
            segments.back().push_back(a);
    }
    return segments;
}

ParsedCommand parse_command(const std::vector<std::vector<std::string>>& segments,
                            bool collect_errors) {
    ParsedCommand p;
    auto fail = [&](const std::string& cause) {
        if (collect_errors)
            p.error = cause;
        else
            report(Status::error(ErrorCode::usage, "usage", "", cause));
        return static_cast<int>(ErrorCode::usage);
    };
    for (std::size_t k = 0; k < segments.size(); ++k) {
        if (segments.size() > 1 && segments[k].empty()) {
            p.exit_code = fail("'then' must separate two stages");
            return p;
        }
        std::unique_ptr<Stage> stage;
        Action standalone;
        if (const int code = parse_segment(segments[k], k > 0, stage, standalone,
                                           collect_errors ? &p.error : nullptr);
            code >= 0) {
            p.exit_code = code;
            return p;
        }
        if (standalone) {
            if (segments.size() > 1) {
                p.exit_code = fail(segments[k].front() + " cannot be part of a chain");
                return p;
            }
            p.action = standalone;
        } else if (stage) {
            p.stages.push_back(std::move(stage));
        }
    }
    // The file an out-of-memory error names (a batch parses each entry's
    // chain on the thread that runs it).
    if (!p.stages.empty())
        set_current_file(p.stages.front()->input.empty() ? p.stages.back()->output
                                                         : p.stages.front()->input);
    return p;
}

}  // namespace bumpkit::cli
