// Running a chain of stages (see stage.hpp).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <set>

#include <unistd.h>
#include <atomic>
#include <optional>
#include <string_view>
#include <thread>
#include "bumpkit/content_hash.hpp"
#include "bumpkit/io_timings.hpp"
#include "stage.hpp"

namespace bumpkit::cli {

const char* kind_name(const StageData& d) {
    if (d.is<Samples>()) return "an image";
    if (d.is<Normals>()) return "a normal map";
    if (d.is<Polar>()) return "a polar map";
    return "a shaded image";
}

Status Stage::load(StageData& d) {
    auto loaded = read_image(input, common.read);
    if (!loaded) return loaded.status();
    d.info = loaded.value().info;
    d.payload = Samples{std::move(loaded.value().pixels)};
    d.origin = input;
    return {};
}

Image alpha_of(const StageData& d) {
    if (!d.is<Samples>() || !d.info.attribute(kPolarVersionKey).empty()) return {};
    const Image& image = d.get<Samples>().image;
    if (image.channels() != 4) return {};
    Image alpha = Image::uninitialized(image.width(), image.height(), 1);
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x)
            alpha.view().row(y)[x] = image.view().row(y)[4 * x + 3];
    return alpha;
}

Status to_polar(StageData& d, const char* stage) {
    if (d.is<Samples>() && !d.info.attribute(kPolarVersionKey).empty()) {
        auto p = polar_from_stored(d.get<Samples>().image, d.info.type, d.info.attributes,
                                   d.info.channel_names);
        if (!p) return Status::error(p.status().code(), stage, d.origin, p.status().cause());
        d.payload = Polar{std::move(p).value()};
    }
    return {};
}

Status to_normals(StageData& d, const NormalDecodeOptions& decode, const Execution& exec,
                  const char* stage) {
    if (Status s = to_polar(d, stage); !s) return s;
    if (d.is<Polar>()) {
        const PolarMap& polar = d.get<Polar>().map;
        Image normals;
        if (Status s = polar_to_normals(polar, exec, normals); !s)
            return Status::error(s.code(), stage, d.origin, s.cause());
        const YConvention y = polar.layout.source_y;
        d.payload = Normals{std::move(normals), y, {}};
    } else if (d.is<Samples>()) {
        Image normals;
        DecodedAs decoded;
        if (Status s = decode_normals(d.get<Samples>().image.view(), d.info.type, decode, normals,
                                      exec, &decoded);
            !s)
            return Status::error(s.code(), stage, d.origin, s.cause());
        note_decoded(stage, d.origin, decoded, d.info.type);
        d.payload = Normals{std::move(normals), decode.y, {}};
    }
    if (!d.is<Normals>())
        return Status::error(ErrorCode::usage, stage, "",
                             std::string("needs a normal map, not ") + kind_name(d));
    return {};
}

std::string output_format_path(const std::string& output, const std::string& format) {
    return output == "-" ? "stdout." + (format.empty() ? std::string("png") : format) : output;
}

WriteOptions stage_write_options(const Stage& stage, const StageData& d, PixelType type) {
    WriteOptions w;
    w.type = type;
    w.threads = stage.common.exec.threads;
    const std::string given = describe_given(stage);
    const std::string here = std::string(stage.name()) + (given.empty() ? "" : " " + given);
    const std::string chain = d.history.empty() ? here : d.history;
    w.metadata = provenance(stage.name(), given);
    if (const std::string settings = stage.settings(); !settings.empty())
        w.metadata.emplace_back("bumpkit:settings", settings);
    if (chain != here) w.metadata.emplace_back("bumpkit:chain", chain);
    if (!d.hash.empty()) {
        // In the ImageDescription too: TIFF keeps only its own tags.
        for (auto& [k, v] : w.metadata)
            if (k == "ImageDescription") v += " [hash " + d.hash + "]";
        w.metadata.emplace_back("bumpkit:hash", d.hash);
    }
    w.protected_paths = {d.origin};
    for (const std::string& p : stage_file_inputs(stage))
        w.protected_paths.push_back(p);
    return w;
}

void add_stage_io(CLI::App* sub, Stage& stage, const std::string& output_help,
                  StdoutOutput to_stdout) {
    if (to_stdout == StdoutOutput::refused) {
        sub->add_option("-o,--output", stage.output, output_help);
    } else {
        sub->add_option("-o,--output", stage.output, output_help + " ('-' for standard output)");
        sub->add_option("--format", stage.common.format,
                        "Format of '-' output: png, exr, tif (default png)")
            ->check(CLI::IsMember({"png", "exr", "tif"}));
    }
    sub->add_flag("--if-changed", stage.if_changed,
                  "Skip the run when every output already holds the key of these inputs, "
                  "options and build (content hashes; what batch and --emit-ninja edges use)");
    add_common_options(sub, stage.common);
}

Status check_chain(const std::vector<std::unique_ptr<Stage>>& stages) {
    const Stage& last = *stages.back();
    if (last.output.empty() && last.writes_output())
        return Status::error(ErrorCode::usage, last.name(), "",
                             "--output (-o) is required on the last stage");
    for (std::size_t k = 0; k + 1 < stages.size(); ++k)
        if (!stages[k]->writes_output())
            return Status::error(ErrorCode::usage, stages[k]->name(), "",
                                 "a check ends a chain: nothing can follow it");
    std::vector<std::string> inputs{stages.front()->input};
    for (const auto& s : stages)
        for (const std::string& p : stage_file_inputs(*s))
            inputs.push_back(p);
    std::vector<std::string> outputs;
    for (const auto& s : stages) {
        if (s->output.empty()) continue;
        for (const std::string& written : s->claimed_outputs())
            for (const std::string& in : inputs)
                if (written != "-" && in != "-" && !in.empty() && same_file(in, written))
                    return Status::error(ErrorCode::output, s->name(), written,
                                         "refusing to overwrite an input file");
        for (const std::string& o : outputs)
            if (o == s->output && o != "-")
                return Status::error(ErrorCode::usage, s->name(), o,
                                     "two stages write the same output");
            else if (o == "-" && s->output == "-")
                return Status::error(ErrorCode::usage, s->name(), "-",
                                     "only one stage can write standard output");
        outputs.push_back(s->output);
    }
    return {};
}

Status execute_chain(std::vector<std::unique_ptr<Stage>>& stages, const std::string& key_text,
                     std::vector<std::string>& summaries) {
    StageData d;
    // Known before the load: a stage with none after it may stream its input.
    for (std::size_t k = 0; k < stages.size(); ++k)
        stages[k]->downstream = k + 1 < stages.size();
    set_phase(stages.front()->name(),
              std::string_view(stages.front()->name()) == "synth" ? "generating" : "reading");
    if (Status s = stages.front()->load(d); !s) return s;
    // The key holds the hash of the bytes the input was decoded from, not of
    // the file as it is before or after: an input replaced during the run
    // gives an output that the next run finds out of date.
    d.hash = output_key(key_text, d.info.content_hash);
    for (std::size_t k = 0; k < stages.size(); ++k) {
        Stage& stage = *stages[k];
        const std::string given = describe_given(stage);
        const std::string step = std::string(stage.name()) + (given.empty() ? "" : " " + given);
        d.history = d.history.empty() ? step : d.history + " | " + step;
        set_phase(stage.name(), "computing");
        if (Status s = stage.run(d); !s) return s;
        if (stage.output.empty()) continue;
        set_phase(stage.name(), "writing");
        auto summary = stage.write(d);
        if (!summary) return summary.status();
        summaries.push_back(summary.value());
    }
    return {};
}

std::string current_output_key(const std::vector<std::unique_ptr<Stage>>& stages,
                               const std::string& key_text) {
    const std::string& input = stages.front()->input;
    if (input == "-") return {};
    std::uint64_t h = 0;
    if (!input.empty() && input != kChained) {
        auto hashed = hash_file(input);
        if (!hashed) return {};
        h = hashed.value();
    }
    return output_key(key_text, h);
}

bool outputs_hold_key(const std::vector<std::unique_ptr<Stage>>& stages, const std::string& key) {
    if (key.empty()) return false;
    bool any = false;
    for (const auto& s : stages) {
        // A check's verdict is not stored: it runs every time.
        if (!s->writes_output()) return false;
        for (const std::string& path : s->written_images()) {
            if (path == "-") return false;
            auto info = read_image_info(path);
            if (!info || stored_hash(info.value()) != key) return false;
            any = true;
        }
        for (const std::string& path : s->written_reports()) {
            std::error_code ec;
            if (path == "-" || !std::filesystem::is_regular_file(path, ec)) return false;
        }
    }
    return any;
}

namespace {

// The process's peak resident memory so far in MiB (VmHWM of
// /proc/self/status), 0 where it cannot be read.
double peak_rss_mib() {
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (f == nullptr) return 0;
    char line[256];
    long kib = 0;
    while (std::fgets(line, sizeof line, f) != nullptr)
        if (std::sscanf(line, "VmHWM: %ld kB", &kib) == 1) break;
    std::fclose(f);
    return static_cast<double>(kib) / 1024.0;
}

// --timings: one line on stderr, seconds and the peak resident memory,
// parsed by scripts/bench-e2e.sh and the memory-estimate test.
void print_timings(std::chrono::steady_clock::time_point start) {
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const IoTimings io = io_timings();
    std::fprintf(stderr,
                 "bumpkit: timings: read=%.4f write=%.4f other=%.4f total=%.4f "
                 "peak_rss_mib=%.1f\n",
                 io.read_seconds, io.write_seconds,
                 std::max(0.0, total - io.read_seconds - io.write_seconds), total, peak_rss_mib());
}

int run_chain_untimed(std::vector<std::unique_ptr<Stage>>& stages) {
    if (Status s = check_chain(stages); !s) return report(s);
    const bool to_stdout =
        std::any_of(stages.begin(), stages.end(), [](auto& s) { return s->output == "-"; });
    set_messages_to_stderr(to_stdout);  // nothing but image data on stdout then
    const std::string key_text = chain_key_text(stages);
    const bool quiet = stages.back()->common.quiet;
    const bool if_changed =
        std::any_of(stages.begin(), stages.end(), [](const auto& s) { return s->if_changed; });
    if (if_changed && outputs_hold_key(stages, current_output_key(stages, key_text))) {
        inform(quiet, "bumpkit: up to date: " + stages.back()->output);
        return 0;
    }
    std::vector<std::string> summaries;
    take_notes();  // a run's own notes only
    const bool forced =
        std::any_of(stages.begin(), stages.end(), [](const auto& s) { return s->common.progress; });
    std::optional<ProgressLine> progress;
    progress.emplace(forced || (!quiet && ::isatty(2) == 1), forced);
    // Every output carries its key, so a batch or a Ninja edge with
    // --if-changed later finds it up to date.
    const Status s = execute_chain(stages, key_text, summaries);
    progress.reset();  // the line erased before anything else is printed
    for (const std::string& line : summaries)
        inform(quiet, line);
    for (const std::string& line : take_notes())
        inform(quiet, line);
    if (!s) return report(s);
    int verdict = 0;
    for (const auto& stage : stages)
        verdict = std::max(verdict, stage->verdict);
    return verdict;
}

}  // namespace

int run_chain(std::vector<std::unique_ptr<Stage>>& stages) {
    const auto start = std::chrono::steady_clock::now();
    const bool timings =
        std::any_of(stages.begin(), stages.end(), [](const auto& s) { return s->common.timings; });
    const int code = run_chain_untimed(stages);
    if (timings) print_timings(start);
    return code;
}

std::string stored_hash(const ImageInfo& info) {
    if (const std::string h = info.attribute("bumpkit:hash"); !h.empty()) return h;
    const std::string desc = info.attribute("ImageDescription");
    const auto at = desc.rfind("[hash ");
    if (at == std::string::npos || desc.size() < at + 23) return {};
    return desc.substr(at + 6, 16);
}

}  // namespace bumpkit::cli
