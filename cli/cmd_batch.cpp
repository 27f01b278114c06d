// bumpkit batch INPUTS... --out TEMPLATE [options] -- STAGE [options] [then STAGE ...]
//
// Runs one chain over many files: in parallel (--jobs) within a memory
// budget (--max-memory), incrementally (an output newer than its inputs and
// carrying the chain's hash is skipped), deterministically (every output is
// computed alone, so any job or thread count gives the same bytes), and
// without stopping at the first failure (unless --fail-fast).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "manifest.hpp"
#include "parse_chain.hpp"

namespace bumpkit::cli {
namespace {

namespace fs = std::filesystem;

struct BatchArgs {
    std::vector<std::string> inputs;
    std::string out_template, manifest, json, ninja;
    std::vector<std::string> extensions{".png", ".tif", ".tiff", ".exr", ".tga", ".jpg", ".jpeg"};
    int jobs = 0;
    double max_memory_mb = 0;
    bool force = false, fail_fast = false, quiet = false, dry_run = false;
};

using Entry = ManifestEntry;

struct Outcome {
    enum class State { done, skipped, failed } state = State::failed;
    Status status;
    double seconds = 0;
    std::vector<std::string> summaries;
};

Status batch_error(const std::string& file, const std::string& cause,
                   ErrorCode code = ErrorCode::usage) {
    return Status::error(code, "batch", file, cause);
}

// --- inputs -------------------------------------------------------------------

std::string expand(const std::string& tpl, const fs::path& input, const fs::path& root) {
    const fs::path dir = input.parent_path();
    std::string rel;
    if (!root.empty()) {
        std::error_code ec;
        rel = fs::relative(dir, root, ec).string();
        if (ec || rel == ".") rel.clear();
    }
    std::string ext = input.extension().string();
    if (!ext.empty()) ext.erase(0, 1);
    std::string out;
    for (std::size_t i = 0; i < tpl.size(); ++i) {
        if (tpl[i] != '{') {
            out += tpl[i];
            continue;
        }
        const auto close = tpl.find('}', i);
        const std::string key = close == std::string::npos ? "" : tpl.substr(i + 1, close - i - 1);
        if (key == "dir")
            out += dir.empty() ? "." : dir.string();
        else if (key == "reldir")
            out += rel.empty() ? "." : rel;
        else if (key == "stem")
            out += input.stem().string();
        else if (key == "name")
            out += input.filename().string();
        else if (key == "ext")
            out += ext;
        else {
            out += tpl[i];
            continue;
        }
        i = close;
    }
    return fs::path(out).lexically_normal().string();
}

bool wanted(const fs::path& p, const BatchArgs& a) {
    std::string ext = p.extension().string();
    for (char& c : ext)
        c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return std::find(a.extensions.begin(), a.extensions.end(), ext) != a.extensions.end();
}

Status collect(const BatchArgs& a, const std::vector<std::string>& stage_names,
               std::vector<Entry>& entries) {
    if (!a.manifest.empty())
        if (Status s = read_manifest(a.manifest, stage_names, entries); !s) return s;
    if (!a.inputs.empty() && a.out_template.empty())
        return batch_error("", "--out TEMPLATE is needed for inputs given on the command line");
    for (const std::string& in : a.inputs) {
        std::error_code ec;
        const auto st = fs::status(in, ec);
        std::vector<fs::path> files;
        fs::path root;
        if (fs::is_directory(st)) {
            root = in;
            for (auto it = fs::recursive_directory_iterator(in, ec);
                 !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
                if (it->is_regular_file() && wanted(it->path(), a) &&
                    it->path().filename().string()[0] != '.')
                    files.push_back(it->path());
            std::sort(files.begin(), files.end());  // a fixed order, whatever the file system's
        } else if (fs::exists(st)) {
            files.push_back(in);
        } else {
            return batch_error(in, "no such file or folder", ErrorCode::input);
        }
        for (const fs::path& f : files) {
            Entry e;
            e.input = f.lexically_normal().string();
            e.output = expand(a.out_template, f.lexically_normal(), root);
            e.origin = in;
            e.extra.assign(stage_names.size(), {});
            entries.push_back(std::move(e));
        }
    }
    if (entries.empty()) return batch_error("", "no inputs (give files, folders or --manifest)");
    // Refused before any work: two inputs to one output, or an output that is an input.
    std::map<std::string, std::string> seen;
    std::set<std::string> inputs;
    // Paths the file system refuses (a component over 255 bytes, ...) keep
    // their spelling here; opening them later fails with the file named.
    auto canonical = [](const std::string& p) {
        std::error_code ec;
        const auto c = fs::weakly_canonical(p, ec);
        return ec ? p : c.string();
    };
    for (const Entry& e : entries)
        inputs.insert(canonical(e.input));
    for (const Entry& e : entries) {
        const std::string key = canonical(e.output);
        if (auto it = seen.find(key); it != seen.end())
            return batch_error(e.output,
                               "both " + it->second + " and " + e.input + " map to this output");
        if (inputs.count(key)) return batch_error(e.output, "this output is also an input");
        seen[key] = e.input;
    }
    return {};
}

// --- one entry --------------------------------------------------------------------

// The chain for one entry: the user's chain with the entry's input, output
// and options; threads as the scheduler gives.
Result<std::vector<std::unique_ptr<Stage>>> chain_for(
    const std::vector<std::vector<std::string>>& segments, const Entry& e, int threads,
    double max_memory_mb) {
    std::vector<std::vector<std::string>> seg = segments;
    for (std::size_t k = 0; k < seg.size(); ++k) {
        seg[k].insert(seg[k].end(), e.extra[k].begin(), e.extra[k].end());
        seg[k].insert(seg[k].end(), {"--threads", std::to_string(threads), "--quiet"});
    }
    // The batch budget is also each file's limit: a file that alone needs more
    // is refused from its header, as a single run with --max-memory would.
    if (max_memory_mb > 0)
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

// Up to date: the output exists, is newer than every input, and carries the hash.
bool up_to_date(const Entry& e, const std::vector<std::unique_ptr<Stage>>& stages,
                const std::string& hash) {
    std::error_code ec;
    if (!fs::exists(e.output, ec)) return false;
    const auto out_time = fs::last_write_time(e.output, ec);
    if (ec) return false;
    (void)out_time;
    return outputs_hold_key(stages, current_output_key(stages, hash));
}

std::uint64_t estimated_bytes(const Entry& e) {
    auto info = read_image_info(e.input);
    if (!info) return 0;
    return estimated_memory(info.value().width, info.value().height, info.value().channels);
}

// --- progress ----------------------------------------------------------------------

class Progress {
public:
    Progress(std::size_t total, bool quiet)
        : total_(total), quiet_(quiet), tty_(::isatty(2) == 1) {}
    void done(const Entry& e, const Outcome& o) {
        std::lock_guard<std::mutex> lock(m_);
        ++count_;
        if (quiet_ && o.state != Outcome::State::failed) return;
        if (o.state == Outcome::State::failed) {
            if (tty_) std::cerr << "\r\033[K";
            std::cerr << "bumpkit: error: " << o.status.message() << "\n";
        } else if (!tty_) {
            std::cerr << "bumpkit: batch: [" << count_ << "/" << total_ << "] "
                      << (o.state == Outcome::State::skipped ? "up to date " : "wrote ") << e.output
                      << "\n";
        }
        if (tty_ && !quiet_) {
            const double elapsed = seconds();
            const double rate = elapsed > 0 ? static_cast<double>(count_) / elapsed : 0;
            const int width = 30,
                      filled = static_cast<int>(width * count_ / std::max<std::size_t>(total_, 1));
            char line[160];
            std::snprintf(
                line, sizeof line, "\r[%s%s] %zu/%zu files, %.1f files/s, ETA %.0f s\033[K",
                std::string(static_cast<std::size_t>(filled), '=').c_str(),
                std::string(static_cast<std::size_t>(width - filled), ' ').c_str(), count_, total_,
                rate, rate > 0 ? static_cast<double>(total_ - count_) / rate : 0.0);
            std::cerr << line << std::flush;
            if (count_ == total_) std::cerr << "\n";
        }
    }
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    }

private:
    std::mutex m_;
    std::size_t total_, count_ = 0;
    bool quiet_, tty_;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// --- reports -------------------------------------------------------------------------

std::string json_report(const std::vector<Entry>& entries, const std::vector<Outcome>& outcomes,
                        double seconds) {
    std::ostringstream s;
    s << "{\"seconds\": " << number(seconds) << ", \"files\": [\n";
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const Outcome& o = outcomes[i];
        const char* state = o.state == Outcome::State::done      ? "done"
                            : o.state == Outcome::State::skipped ? "skipped"
                                                                 : "failed";
        s << "  {\"input\": " << json_string(entries[i].input)
          << ", \"output\": " << json_string(entries[i].output) << ", \"status\": \"" << state
          << "\", \"seconds\": " << number(o.seconds);
        if (o.state == Outcome::State::failed)
            s << ", \"error\": " << json_string(o.status.message())
              << ", \"exit_code\": " << static_cast<int>(o.status.code());
        s << ", \"reports\": [";
        for (std::size_t k = 0; k < o.summaries.size(); ++k)
            s << (k ? ", " : "") << json_string(o.summaries[k]);
        s << "]}" << (i + 1 < entries.size() ? ",\n" : "\n");
    }
    s << "]}\n";
    return s.str();
}

std::string shell_quote(const std::string& s) {
    if (!s.empty() && s.find_first_of(" \t\"'$\\`|&;<>()*?[]{}") == std::string::npos) return s;
    std::string q = "'";
    for (char c : s)
        q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string ninja_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '$' || c == ' ' || c == ':') o += '$';
        o += c;
    }
    return o;
}

std::string ninja_file(const std::vector<Entry>& entries,
                       const std::vector<std::vector<std::string>>& segments) {
    std::error_code ec;
    const std::string exe = fs::read_symlink("/proc/self/exe", ec).string();
    std::ostringstream s;
    s << "# Generated by bumpkit batch --emit-ninja: one edge per output.\n"
      << "# Run with: ninja -f THIS_FILE -j N   (or hand it to a build system that runs Ninja "
         "files)\n\n"
      << "rule bumpkit\n  command = $cmd\n  description = bumpkit $out\n\n";
    for (const Entry& e : entries) {
        std::string cmd = shell_quote(exe.empty() ? "bumpkit" : exe);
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
        cmd.append(" -o ").append(shell_quote(e.output)).append(" --quiet");
        std::string escaped;
        for (char c : cmd)
            escaped += c == '$' ? std::string("$$") : std::string(1, c);
        s << "build " << ninja_escape(e.output) << ": bumpkit " << ninja_escape(e.input)
          << "\n  cmd = " << escaped << "\n";
    }
    return s.str();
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
                    "", "only the last stage writes in a batch (--out names its output)"));
            stage_names.push_back(st->name());
        }
    }
    std::vector<Entry> entries;
    if (Status s = collect(a, stage_names, entries); !s) return report(s);
    for (const auto& w : {a.json, a.ninja})
        if (Status s = check_report_path(w, "", {}); !s) return report(s);
    if (!a.ninja.empty()) {
        if (Status s = write_file(a.ninja, ninja_file(entries, segments)); !s) return report(s);
        inform(a.quiet, "bumpkit: batch: wrote " + a.ninja + " (" + std::to_string(entries.size()) +
                            " edges)");
        if (a.dry_run) return 0;
    }

    const int cores = resolve_threads(0);
    const int jobs = std::max(1, a.jobs > 0 ? a.jobs : cores);
    const std::uint64_t budget =
        a.max_memory_mb > 0 ? static_cast<std::uint64_t>(a.max_memory_mb * 1048576.0) : 0;
    constexpr std::uint64_t kLarge = 8u << 20;  // pixels above which one file gets every thread
    std::vector<Outcome> outcomes(entries.size());
    std::vector<std::uint64_t> bytes(entries.size());
    for (std::size_t i = 0; i < entries.size(); ++i)
        bytes[i] = estimated_bytes(entries[i]);
    Progress progress(entries.size(), a.quiet);
    std::mutex m;
    std::condition_variable cv;
    std::uint64_t in_use = 0;
    int running = 0;
    bool exclusive = false;
    std::atomic<bool> stop{false};
    std::atomic<std::size_t> next{0};

    auto work = [&] {
        for (std::size_t i = next++; i < entries.size() && !stop; i = next++) {
            const Entry& e = entries[i];
            const bool large = bytes[i] / 64 > kLarge;
            {
                // Large images run alone with every thread; others one thread each,
                // as long as the memory budget allows.
                std::unique_lock<std::mutex> lock(m);
                cv.wait(lock, [&] {
                    if (exclusive) return false;
                    if (large) return running == 0;
                    return budget == 0 || running == 0 || in_use + bytes[i] <= budget;
                });
                ++running;
                in_use += bytes[i];
                exclusive = large;
            }
            const auto t0 = std::chrono::steady_clock::now();
            Outcome& o = outcomes[i];
            auto stages =
                chain_for(segments, e, large ? cores : std::max(1, cores / jobs), a.max_memory_mb);
            if (!stages) {
                o.status = stages.status();
            } else if (!a.force && up_to_date(e, stages.value(), chain_key_text(stages.value()))) {
                o.state = Outcome::State::skipped;
            } else {
                std::error_code ec;
                const fs::path dir = fs::path(e.output).parent_path();
                if (!dir.empty()) fs::create_directories(dir, ec);  // mirror the input tree
                Status s = check_chain(stages.value());
                if (s) s = execute_chain(stages.value(), chain_key_text(stages.value()), o.summaries);
                o.status = s;
                o.state = s ? Outcome::State::done : Outcome::State::failed;
                if (!s && s.file().empty())
                    o.status = Status::error(s.code(), s.what(), e.input, s.cause());
            }
            o.seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (o.state == Outcome::State::failed && a.fail_fast) stop = true;
            progress.done(e, o);
            {
                std::lock_guard<std::mutex> lock(m);
                --running;
                in_use -= bytes[i];
                exclusive = false;
            }
            cv.notify_all();
        }
    };
    std::vector<std::thread> pool;
    for (int j = 1; j < std::min<int>(jobs, static_cast<int>(entries.size())); ++j)
        pool.emplace_back(work);
    work();
    for (auto& t : pool)
        t.join();

    std::size_t done = 0, skipped = 0, failed = 0;
    int code = 0;
    for (std::size_t i = 0; i < outcomes.size(); ++i) {
        const Outcome& o = outcomes[i];
        if (o.state == Outcome::State::done)
            ++done;
        else if (o.state == Outcome::State::skipped)
            ++skipped;
        else if (o.status.code() != ErrorCode::ok) {
            ++failed;
            if (code == 0) code = static_cast<int>(o.status.code());
        }
    }
    const std::size_t not_run = entries.size() - done - skipped - failed;
    if (!a.json.empty())
        if (Status s = write_file(a.json, json_report(entries, outcomes, progress.seconds())); !s)
            return report(s);
    if (!a.quiet || failed)
        std::cerr << "bumpkit: batch: " << done << " written, " << skipped << " up to date, "
                  << failed << " failed"
                  << (not_run ? ", " + std::to_string(not_run) + " not run (--fail-fast)"
                              : std::string())
                  << " in " << number(progress.seconds()) << " s\n";
    return code;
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
        "  bumpkit batch INPUTS... --out TEMPLATE [options] -- STAGE [options] [then STAGE ...]\n"
        "Template fields: {dir} input folder, {reldir} folder relative to the input folder given,\n"
        "{stem}, {name}, {ext}. E.g. --out 'out/{reldir}/{stem}_n.png' mirrors the tree.",
        "bumpkit batch"};
    app.add_option("inputs", a->inputs, "Files or folders (recursive)");
    app.add_option("--out", a->out_template, "Output path template");
    app.add_option(
        "--manifest", a->manifest,
        "Lines 'INPUT OUTPUT [options] [@stage options]' (paths relative to the manifest)");
    app.add_option("--extensions", a->extensions, "File endings taken from folders")
        ->delimiter(',');
    app.add_option("--jobs", a->jobs, "Files processed at once (0 = cores)")
        ->check(CLI::Range(0, 1024));
    app.add_option("--max-memory", a->max_memory_mb,
                   "Memory budget in MiB for files in flight (0 = no limit)")
        ->check(CLI::Range(0.0, 1e9));
    app.add_flag("--force", a->force, "Rebuild outputs that are up to date");
    app.add_flag("--fail-fast", a->fail_fast, "Stop at the first failure");
    app.add_flag("-q,--quiet", a->quiet, "Print only failures");
    app.add_option("--json", a->json, "Per-file status, timings and stage reports as JSON");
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
    if (dash == args.end())
        return report(batch_error(
            "", "give the chain after --, e.g. -- from-height --strength 0.05 then shade"));
    return run(*a, split_chain(chain_args));
}

}  // namespace bumpkit::cli
