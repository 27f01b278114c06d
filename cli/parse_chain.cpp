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
    add_encode(registry);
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

// Edit distance with adjacent transpositions (optimal string alignment):
// "strenght" is one edit from "strength".
std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
    for (std::size_t i = 0; i <= a.size(); ++i)
        d[i][0] = i;
    for (std::size_t j = 0; j <= b.size(); ++j)
        d[0][j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i)
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
        }
    return d[a.size()][b.size()];
}

// " (did you mean 'x'?)" for the closest candidate within a few edits, or "".
std::string suggestion(const std::string& word, const std::vector<std::string>& candidates) {
    const std::string* best = nullptr;
    std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
    for (const std::string& c : candidates)
        if (const std::size_t d = edit_distance(word, c); d < best_d) {
            best_d = d;
            best = &c;
        }
    return best ? " (did you mean '" + *best + "'?)" : std::string();
}

bool has_subcommand(const CLI::App& app, const std::string& name) {
    const auto subs = app.get_subcommands({});
    return std::any_of(subs.begin(), subs.end(),
                       [&](const CLI::App* sub) { return sub->get_name() == name; });
}

// The first argument names no subcommand: say which word, and the nearest.
std::string unknown_subcommand(const CLI::App& app, const std::string& word) {
    std::vector<std::string> names;
    std::string list;
    for (const CLI::App* sub : app.get_subcommands({})) {
        names.push_back(sub->get_name());
        list += (list.empty() ? "" : ", ") + sub->get_name();
    }
    const std::string near = suggestion(word, names);
    return "unknown subcommand '" + word + "'" +
           (near.empty() ? " (subcommands: " + list + ")" : near);
}

// Arguments CLI11 did not expect: the first that looks like an option the
// subcommand does not have gets the nearest option's name.
std::string unexpected_arguments(const CLI::App& app, const std::vector<std::string>& args,
                                 const std::string& cli11_message) {
    const auto parsed = app.get_subcommands();
    if (parsed.empty()) return cli11_message;
    const CLI::App& sub = *parsed.front();
    std::vector<std::string> names;
    for (const CLI::Option* o : sub.get_options())
        if (!o->get_lnames().empty()) names.push_back(option_name(*o));
    for (const std::string& a : args) {
        if (a.size() < 3 || a.rfind("--", 0) != 0) continue;
        const std::string name = a.substr(0, a.find('='));
        if (std::find(names.begin(), names.end(), name) != names.end()) continue;
        return sub.get_name() + " has no option '" + name + "'" + suggestion(name, names);
    }
    return cli11_message;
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
        "Batches: bumpkit batch INPUTS... -o TEMPLATE -- STAGE [options] [then STAGE ...] "
        "(bumpkit batch --help)");
    Registry registry{app, action, stage};
    register_all(app, registry);
    auto usage_error = [&](const std::string& cause) {
        if (error)
            *error = cause;
        else
            std::cerr << "bumpkit: error: usage: " << cause << " (see bumpkit --help)\n";
        return static_cast<int>(ErrorCode::usage);
    };
    if (!args.empty() && args.front().rfind('-', 0) != 0 && !has_subcommand(app, args.front()))
        return usage_error(unknown_subcommand(app, args.front()));
    const std::vector<std::string> given = args;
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
    } catch (const CLI::ExtrasError& e) {
        return usage_error(unexpected_arguments(app, given, e.what()));
    } catch (const CLI::ParseError& e) {
        return usage_error(e.what());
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
