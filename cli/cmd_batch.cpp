// bumpkit batch INPUTS... -o TEMPLATE [options] -- STAGE [options] [then STAGE ...]
//
// Runs one chain over many files: in parallel (--jobs) within a memory
// budget (--max-memory), incrementally (an output that holds the key of its
// inputs' content, options and build is skipped: stage_key.hpp),
// deterministically (every output is computed alone, so any job or thread
// count gives the same bytes), in farm shards (--shard K/N), and without
// stopping at the first failure (unless --fail-fast). The plan is
// batch_plan.cpp, the job pool batch_scheduler.cpp, the reports
// batch_report.cpp; this file joins them to the command line.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <set>

#include "batch_plan.hpp"
#include "batch_report.hpp"
#include "batch_scheduler.hpp"
#include "guard.hpp"
#include "parse_chain.hpp"

namespace bumpkit::cli {
namespace {

namespace fs = std::filesystem;

struct BatchArgs {
    PlanOptions plan;
    std::string json, ninja, shard;
    int jobs = 0;
    double max_memory_mb = 0;
    bool force = false, fail_fast = false, quiet = false, dry_run = false;
};

using Entry = ManifestEntry;

Status batch_error(const std::string& file, const std::string& cause,
                   ErrorCode code = ErrorCode::usage) {
    return Status::error(code, "batch", file, cause);
}

// --- one entry --------------------------------------------------------------------

// The chain for one entry: the user's chain with the entry's input, output
// and options; threads as the scheduler gives.
Result<std::vector<std::unique_ptr<Stage>>> chain_for(
    const std::vector<std::vector<std::string>>& segments, const Entry& e, int threads,
    double max_memory_mb) {
    std::vector<std::vector<std::string>> seg = segments;
    auto has = [](const std::vector<std::string>& v, std::initializer_list<const char*> names) {
        return std::any_of(v.begin(), v.end(), [&](const std::string& t) {
            return std::any_of(names.begin(), names.end(), [&](const char* n) {
                return t == n || t.rfind(std::string(n) + "=", 0) == 0;
            });
        });
    };
    for (std::size_t k = 0; k < seg.size(); ++k) {
        seg[k].insert(seg[k].end(), e.extra[k].begin(), e.extra[k].end());
        // What the user gave in the chain or the manifest line stands.
        if (!has(seg[k], {"--threads"}))
            seg[k].insert(seg[k].end(), {"--threads", std::to_string(threads)});
        if (!has(seg[k], {"-q", "--quiet"})) seg[k].emplace_back("--quiet");
    }
    // The batch budget is also each file's limit: a file that alone needs more
    // is refused from its header, as a single run with --max-memory would.
    if (max_memory_mb > 0 && !has(seg.front(), {"--max-memory"}))
        seg.front().insert(seg.front().end(), {"--max-memory", std::to_string(max_memory_mb)});
    seg.front().insert(seg.front().begin() + 1, e.input);
    seg.back().insert(seg.back().end(), {"-o", e.output});
    ParsedCommand p = parse_command(seg, true);
    if (p.exit_code >= 0)
        return Status::error(static_cast<ErrorCode>(p.exit_code), "batch", e.origin,
                             "bad options for this entry: " +
                                 (p.error.empty() ? std::string("see bumpkit --help") : p.error));
    return std::move(p.stages);
}

std::uint64_t estimated_bytes(const Entry& e) {
    auto info = read_image_info(e.input);
    if (!info) return 0;
    return estimated_memory(info.value().width, info.value().height, info.value().channels);
}

// The command an edge runs for one entry (--if-changed: an edge whose output
// already holds its key exits at once and leaves the file untouched).
std::string edge_command(const std::string& exe,
                         const std::vector<std::vector<std::string>>& segments, const Entry& e) {
    // The environment that is part of the key is pinned to what it was when
    // the file was made, so Ninja and batch agree on what is up to date.
    std::string cmd = "env";
    for (const char* var : {"SOURCE_DATE_EPOCH", "OCIO"}) {
        const char* v = std::getenv(var);
        cmd.append(v ? " " + shell_quote(std::string(var) + "=" + v) : std::string(" -u ") + var);
    }
    cmd.append(" ").append(shell_quote(exe));
    for (std::size_t k = 0; k < segments.size(); ++k) {
        if (k) cmd += " then";
        // (append, not " " + string: GCC 12 warns falsely on the latter)
        for (std::size_t t = 0; t < segments[k].size(); ++t) {
            cmd.append(" ").append(shell_quote(segments[k][t]));
            if (k == 0 && t == 0) cmd.append(" ").append(shell_quote(e.input));
        }
        for (const std::string& x : e.extra[k])
            cmd.append(" ").append(shell_quote(x));
    }
    return cmd.append(" -o ").append(shell_quote(e.output)).append(" --if-changed --quiet");
}

Status write_ninja(const BatchArgs& a, const std::vector<Entry>& entries,
                   const std::vector<std::vector<std::string>>& segments) {
    std::error_code ec;
    std::string exe = fs::read_symlink("/proc/self/exe", ec).string();
    if (exe.empty()) exe = "bumpkit";
    std::vector<NinjaEdge> edges;
    for (const Entry& e : entries) {
        auto stages = chain_for(segments, e, 1, 0);
        if (!stages) return stages.status();
        NinjaEdge edge{e.output, {e.input}, edge_command(exe, segments, e), {}};
        // Every file the edge writes is an output (mip levels and gloss, reports):
        // the first image is the one Ninja checks.
        std::vector<std::string> written;
        for (const auto& st : stages.value()) {
            for (const std::string& p : st->written_images())
                written.push_back(p);
            for (const std::string& p : st->written_reports())
                written.push_back(p);
            for (const std::string& p : stage_file_inputs(*st))
                if (std::find(edge.inputs.begin(), edge.inputs.end(), p) == edge.inputs.end())
                    edge.inputs.push_back(p);
        }
        if (!written.empty()) {
            edge.output = written.front();
            edge.implicit_outputs.assign(written.begin() + 1, written.end());
        }
        edges.push_back(std::move(edge));
    }
    auto text = ninja_file(edges, exe, codec_module_file());
    if (!text) return text.status();
    return write_file(a.ninja, text.value());
}

Status write_json(const std::string& path, const std::string& text) {
    if (path != "-") return write_file(path, text);
    std::cout << text << std::flush;
    return std::cout
               ? Status{}
               : Status::error(ErrorCode::output, "--json", "-", "cannot write standard output");
}

// --- the run ---------------------------------------------------------------------------

int run(BatchArgs& a, const std::vector<std::vector<std::string>>& segments) {
    if (segments.empty() || segments.front().empty())
        return report(batch_error(
            "", "give the chain after --, e.g. -- from-height --strength 0.05 then shade"));
    // The chain itself must parse (once, with placeholders) before any work.
    for (const char* check : {"compare", "validate"})
        if (segments.back().front() == check)
            return report(batch_error(
                "", std::string(check) +
                        " cannot end a batch chain: a batch writes one output per input (run "
                        "the check per file, e.g. with xargs)"));
    std::vector<std::string> stage_names;
    {
        std::vector<std::vector<std::string>> seg = segments;
        seg.front().insert(seg.front().begin() + 1, "placeholder.png");
        seg.back().insert(seg.back().end(), {"-o", "placeholder.png"});
        ParsedCommand p = parse_command(seg);
        if (p.exit_code >= 0) return p.exit_code;
        if (p.action)
            return report(batch_error("", segments.front().front() + " cannot run in a batch"));
        for (const auto& st : p.stages) {
            if (!st->output.empty() && st.get() != p.stages.back().get())
                return report(batch_error(
                    "", "only the last stage writes in a batch (batch -o names its output)"));
            stage_names.push_back(st->name());
        }
    }
    if (!a.shard.empty())
        if (Status s = parse_shard(a.shard, a.plan.shard_index, a.plan.shard_count); !s)
            return report(s);
    if (a.json == "-" && a.ninja == "-")
        return report(batch_error("-", "--json and --emit-ninja cannot both be standard output"));
    Plan plan;
    if (Status s = make_plan(a.plan, stage_names, plan); !s) return report(s);
    const std::vector<Entry>& entries = plan.entries;
    // Beside the progress lines, on stderr: stdout may carry --json -.
    if (!a.quiet) {
        for (const std::string& line : plan.skipped)
            std::cerr << "bumpkit: batch: " << line << "\n";
        if (a.plan.shard_count > 1)
            std::cerr << "bumpkit: batch: shard " << a.shard << ": " << entries.size() << " of "
                      << plan.total << " files\n";
    }
    for (const auto& w : {a.json, a.ninja})
        if (w != "-")
            if (Status s = check_report_path(w, "", {}); !s) return report(s);
    if (!a.ninja.empty()) {
        if (Status s = write_ninja(a, entries, segments); !s) return report(s);
        inform(a.quiet, "bumpkit: batch: wrote " + a.ninja + " (" + std::to_string(entries.size()) +
                            " edges)");
        if (a.dry_run) return 0;
    }

    // Temporary files that killed runs left in the folders this batch writes
    // (their processes are gone) are removed, so they do not pile up.
    {
        // Untouched for an hour (BUMPKIT_STALE_TEMP_SECONDS): a shard on
        // another host sharing the folder may still own a recent one.
        const char* age = std::getenv("BUMPKIT_STALE_TEMP_SECONDS");
        const long stale_age = age != nullptr ? std::atol(age) : 3600;
        std::set<std::string> folders;
        for (const Entry& e : entries)
            folders.insert(fs::path(e.output).parent_path().string());
        std::size_t stale = 0;
        for (const std::string& dir : folders)
            stale += remove_stale_temp_files(dir.empty() ? "." : dir, stale_age);
        if (stale && !a.quiet)
            std::cerr << "bumpkit: batch: removed " << stale
                      << " temporary files left by runs that were killed\n";
    }
    const int cores = resolve_threads(0);
    const int jobs = std::max(1, a.jobs > 0 ? a.jobs : cores);
    SchedulerOptions sched;
    sched.workers = jobs;
    sched.budget =
        a.max_memory_mb > 0 ? static_cast<std::uint64_t>(a.max_memory_mb * 1048576.0) : 0;
    constexpr std::uint64_t kLarge = 8u << 20;  // pixels above which one file gets every thread
    std::vector<JobCost> costs(entries.size());
    for (std::size_t i = 0; i < entries.size(); ++i) {
        costs[i].bytes = estimated_bytes(entries[i]);
        costs[i].exclusive = costs[i].bytes / 64 > kLarge;
    }
    std::vector<Outcome> outcomes(entries.size());
    Progress progress(entries.size(), a.quiet);
    auto run_entry = [&](std::size_t i) {
        const Entry& e = entries[i];
        const auto t0 = std::chrono::steady_clock::now();
        Outcome& o = outcomes[i];
        auto stages = chain_for(segments, e, costs[i].exclusive ? cores : std::max(1, cores / jobs),
                                a.max_memory_mb);
        if (!stages) {
            o.status = stages.status();
            o.state = Outcome::State::failed;
        } else {
            const std::string key_text = chain_key_text(stages.value());
            if (!a.force &&
                outputs_hold_key(stages.value(), current_output_key(stages.value(), key_text))) {
                o.state = Outcome::State::skipped;
            } else {
                std::error_code ec;
                const fs::path dir = fs::path(e.output).parent_path();
                if (!dir.empty()) fs::create_directories(dir, ec);  // mirror the input tree
                Status s = check_chain(stages.value());
                if (s) s = execute_chain(stages.value(), key_text, o.summaries);
                o.status = s;
                o.state = s ? Outcome::State::done : Outcome::State::failed;
                if (!s && s.file().empty())
                    o.status = Status::error(s.code(), s.what(), e.input, s.cause());
            }
        }
        o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        progress.done(e, o);
        return !(o.state == Outcome::State::failed && a.fail_fast);
    };
    run_jobs(costs, sched, [&](std::size_t i) {
        // Out of memory anywhere in an entry fails that entry (exit 3, the
        // file named), not the batch: the other entries go on.
        try {
            return run_entry(i);
        } catch (const std::bad_alloc&) {
            set_current_file(entries[i].input);
            outcomes[i].status = out_of_memory();
            outcomes[i].state = Outcome::State::failed;
            progress.done(entries[i], outcomes[i]);
            return !a.fail_fast;
        }
    });

    std::size_t done = 0, skipped = 0, failed = 0;
    int code = 0;
    for (const Outcome& o : outcomes) {
        if (o.state == Outcome::State::done)
            ++done;
        else if (o.state == Outcome::State::skipped)
            ++skipped;
        else if (o.state == Outcome::State::failed) {
            ++failed;
            if (code == 0) code = static_cast<int>(o.status.code());
        }
    }
    const std::size_t not_run = entries.size() - done - skipped - failed;
    if (!a.json.empty())
        if (Status s = write_json(a.json, json_report(entries, outcomes, progress.seconds())); !s)
            return report(s);
    if (!a.quiet || failed)
        std::cerr << "bumpkit: batch: " << done << " written, " << skipped << " up to date, "
                  << failed << " failed"
                  << (not_run ? ", " + std::to_string(not_run) + " not run (--fail-fast)"
                              : std::string())
                  << " in " << number(progress.seconds()) << " s\n";
    return code;
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v)
        s += (s.empty() ? "" : ",") + x;
    return s;
}

}  // namespace

int run_batch(const std::vector<std::string>& args) {
    // Batch options before "--", the chain after it.
    const auto dash = std::find(args.begin(), args.end(), "--");
    std::vector<std::string> own(args.begin(), dash);
    const std::vector<std::string> chain_args(dash == args.end() ? args.end() : dash + 1,
                                              args.end());
    auto a = std::make_shared<BatchArgs>();
    CLI::App app{
        "Run a chain of stages over many files, in parallel and incrementally.\n"
        "  bumpkit batch INPUTS... -o TEMPLATE [options] -- STAGE [options] [then STAGE ...]\n"
        "Template fields: {dir} input folder, {reldir} folder relative to the input folder given,\n"
        "{stem}, {name}, {ext}; {{ and }} for braces. E.g. -o 'out/{reldir}/{stem}_n.png'\n"
        "mirrors the tree. An output is up to date when it holds the key of its input's content,\n"
        "every option, every file the chain reads and the bumpkit build.",
        "bumpkit batch"};
    app.add_option("inputs", a->plan.inputs, "Files or folders (recursive)");
    // -o as every other subcommand; --out, its first name, still works.
    app.add_option("-o,--output,--out", a->plan.out_template, "Output path template");
    app.add_option(
        "--manifest", a->plan.manifest,
        "Lines 'INPUT OUTPUT [options] [@stage options]' (paths relative to the manifest)");
    app.add_option("--extensions", a->plan.extensions,
                   "File endings taken from folders (default " + joined(kDefaultExtensions) + ")")
        ->delimiter(',');
    app.add_flag("--skip-normal-maps", a->plan.skip_normal_maps,
                 "Leave out files of a folder that look like tangent-space normal maps (for "
                 "from-height over a mixed folder; each file is read once more to tell)");
    app.add_option("--jobs", a->jobs, "Files processed at once (0 = cores)")->check(Range(0, 1024));
    app.add_option("--max-memory", a->max_memory_mb,
                   "Memory budget in MiB for files in flight (0 = no limit, else at least 1)")
        ->check(memory_mib());
    app.add_option("--shard", a->shard,
                   "K/N: build only shard K of N (by a hash of the output path; for job arrays)");
    app.add_flag("--force", a->force, "Rebuild outputs that are up to date");
    app.add_flag("--fail-fast", a->fail_fast, "Stop at the first failure");
    app.add_flag("-q,--quiet", a->quiet, "Print only failures");
    app.add_option("--json", a->json,
                   "Per-file status, timings and stage reports as JSON ('-' for standard output)");
    app.add_option("--emit-ninja", a->ninja, "Write a Ninja file with one edge per output");
    app.add_flag("--dry-run", a->dry_run, "With --emit-ninja: write the Ninja file and stop");
    std::reverse(own.begin(), own.end());
    try {
        app.parse(own);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "bumpkit: error: usage: batch: " << e.what()
                  << " (see bumpkit batch --help)\n";
        return static_cast<int>(ErrorCode::usage);
    }
    for (std::string& ext : a->plan.extensions) {
        if (!ext.empty() && ext.front() != '.') ext.insert(ext.begin(), '.');
        for (char& c : ext)
            c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    if (dash == args.end())
        return report(batch_error(
            "", "give the chain after --, e.g. -- from-height --strength 0.05 then shade"));
    return run(*a, split_chain(chain_args));
}

}  // namespace bumpkit::cli
