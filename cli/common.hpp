// Shared by the subcommand handlers: option helpers, error reporting, output
// provenance. No algorithm code lives in cli/.
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "bumpkit/bumpkit.hpp"

namespace bumpkit::cli {

/// What a subcommand handler runs once the command line parsed: returns the
/// process exit code.
using Action = std::function<int()>;

class Stage;
struct StageData;

/// Registers every subcommand. A chainable subcommand sets `stage` when
/// selected; a standalone one (lut, bench) sets `action`.
struct Registry {
    CLI::App& app;
    Action& action;
    std::unique_ptr<Stage>& stage;
};

void add_bench(Registry& r);
void add_from_height(Registry& r);
void add_polar(Registry& r);
void add_to_height(Registry& r);
void add_mip(Registry& r);
void add_encode(Registry& r);
void add_shade(Registry& r);
void add_lut(Registry& r);
void add_compare(Registry& r);
void add_validate(Registry& r);
void add_convert(Registry& r);
void add_blend(Registry& r);
void add_synth(Registry& r);

/// bumpkit batch (parses its own arguments: INPUTS... [options] -- CHAIN).
int run_batch(const std::vector<std::string>& args);

/// Prints "bumpkit: error: <message>" to stderr; returns the exit code.
/// A library message with its option-field names (ShadeScene::view, ...)
/// replaced by the flags that set them (--view, ...).
std::string flags_for_fields(std::string text);
/// status.message() as the CLI prints it (flags_for_fields).
std::string cli_message(const Status& status);
int report(const Status& status);

/// Prints a progress or result line unless --quiet: on stdout, or on
/// stderr once set_messages_to_stderr(true) (image data goes to stdout).
void inform(bool quiet, const std::string& line);

/// What the progress line shows: the stage and its phase ("reading",
/// "computing", "writing").
void set_phase(const char* stage, const char* phase);

/// The progress line: when on, after 1 s and every 0.25 s
/// "\rbumpkit: STAGE: PHASE 3.2 s" on stderr, erased when it is destroyed;
/// forced (--progress): a line per second, no carriage return (for logs).
class ProgressLine {
public:
    ProgressLine(bool on, bool forced);
    ~ProgressLine();
    ProgressLine(const ProgressLine&) = delete;
    ProgressLine& operator=(const ProgressLine&) = delete;

private:
    void loop(const std::stop_token& stop);
    bool forced_ = false, shown_ = false;
    int width_ = 0;
    std::jthread thread_;
};

/// A remark about how an input was read ("2 channels: Z rebuilt"), printed
/// by the chain after its summaries (not with --quiet). Per thread.
void note(const std::string& line);
std::vector<std::string> take_notes();
/// The note for a normal map read other than as signed or coded X, Y, Z
/// (two channels, DXT5nm, a float map stored 0..1).
void note_decoded(const char* stage, const std::string& file, const DecodedAs& decoded,
                  PixelType type);
void set_messages_to_stderr(bool on);

/// An option taking one of EnumNames<E>'s spellings. The help text lists the
/// choices and the default from the same table.
template <class E>
CLI::Option* add_enum(CLI::App* app, const std::string& name, E& value, const std::string& help) {
    const std::string choices = enum_choices<E>();
    auto* opt = app->add_option_function<std::string>(
        name, [&value](const std::string& s) { value = *parse_enum<E>(s); },
        help + " (" + choices + "; default " + std::string(to_string(value)) +
            (enum_aliases_text<E>().empty() ? "" : "; also " + enum_aliases_text<E>()) + ")");
    opt->type_name("NAME");
    opt->check(CLI::Validator(
        [choices](std::string& s) -> std::string {
            return parse_enum<E>(s) ? std::string() : "'" + s + "' is not one of " + choices;
        },
        ""));
    return opt;
}

/// --edge: one EdgeMode for both axes or "X,Y" (parse_edge_modes; wrap,clamp
/// for a latitude-longitude map). An overload of add_enum so every --edge
/// option takes the per-axis form.
CLI::Option* add_enum(CLI::App* app, const std::string& name, EdgeModes& value,
                      const std::string& help);

/// An enum option that stays unset unless given (--depth, --output-y):
/// `help` names what the default is.
template <class E>
CLI::Option* add_optional_enum(CLI::App* app, const std::string& name, std::optional<E>& value,
                               const std::string& help) {
    const std::string choices = enum_choices<E>();
    auto* opt = app->add_option_function<std::string>(
        name, [&value](const std::string& s) { value = parse_enum<E>(s); },
        help + (enum_aliases_text<E>().empty() ? "" : " (also " + enum_aliases_text<E>() + ")"));
    opt->type_name(choices);
    opt->check(CLI::Validator(
        [choices](std::string& s) -> std::string {
            return parse_enum<E>(s) ? std::string() : "'" + s + "' is not one of " + choices;
        },
        ""));
    return opt;
}

/// A validator accepting what `parse` accepts; the message names the form.
template <class Parse>
CLI::Validator parsed_as(Parse parse, const std::string& form) {
    return CLI::Validator(
        [parse, form](std::string& s) -> std::string {
            return parse(s) ? std::string() : "'" + s + "' is not " + form;
        },
        form);
}

/// A value that must be a finite number (NaN and Inf refused), for floating
/// options without a range.
CLI::Validator finite_number();

/// CLI::Range, and for floating bounds also refusing NaN and Inf: CLI::Range
/// lets NaN through, since every comparison with NaN is false. Every ranged
/// option of the CLI uses this one.
class Range : public CLI::Validator {
public:
    template <class T>
    Range(T lo, T hi) : CLI::Validator(CLI::Range(lo, hi)) {
        auto inner = func_;
        func_ = [inner](std::string& s) -> std::string {
            // CLI::Range says "not in range" for text that is no number at
            // all ("1/32"): say what is wrong.
            T v{};
            double any = 0;
            if (!CLI::detail::lexical_cast(s, v)) {
                if (!CLI::detail::lexical_cast(s, any)) return "'" + s + "' is not a number";
                if (!std::is_floating_point_v<T> && any == std::floor(any) && std::isfinite(any))
                    return inner(s);  // a whole number out of the type's range
                if (!std::is_floating_point_v<T>) return "'" + s + "' is not a whole number";
            }
            if constexpr (std::is_floating_point_v<T>)
                if (!std::isfinite(v)) return "'" + s + "' is not a finite number";
            return inner(s);
        };
    }
};

/// --max-memory's value in MiB: 0 (no limit) or from 1 to 1e9, finite.
CLI::Validator memory_mib();

/// --threads, --simd, --max-pixels, --quiet: the options every file-processing
/// subcommand takes.
struct CommonOptions {
    Execution exec;
    ReadOptions read;
    bool quiet = false;
    bool timings = false;   ///< --timings: print where the run's time went
    bool progress = false;  ///< --progress: the progress line even when stderr is no terminal
    std::string format;     ///< of '-' output
};
void add_common_options(CLI::App* app, CommonOptions& o);

/// The memory a subcommand needs for an image of this size: the reader's
/// estimated_memory() times the subcommand's measured working-set multiple
/// (`factor`, >= 1), in bytes.
std::uint64_t stage_memory_estimate(int width, int height, int channels, double factor);

/// Stage::load for a first stage whose working set is `factor` times the
/// reader's estimate: the reader checks the header of the bytes it read
/// against --max-memory with the stage's estimate (ReadOptions::working_set)
/// before any pixel is decoded, standard input included.
Status load_with_estimate(Stage& stage, StageData& d, double factor);

/// Refuses (ErrorCode::usage) an image the options ask to make
/// (`option` e.g. "--size", width x height) when it exceeds --max-pixels or
/// its estimate exceeds --max-memory: checked before anything is allocated.
Status check_made_size(const std::string& option, int width, int height, std::uint64_t bytes,
                       const ReadOptions& read);

/// "" when SOURCE_DATE_EPOCH is unset or valid (an integer of seconds in
/// [0, 253402300799], up to 9999-12-31T23:59:59Z), else why not.
std::string source_date_epoch_error();

/// The summary-line clause for texels clamped or zeroed before writing
/// (clamp_to_storable), e.g. ", 12 texels clamped to the largest half value";
/// "" when none were.
std::string clamp_note(const StoreClamp& c, PixelType type);
/// The same on a line of its own: "\nstored: 12 texels clamped ...".
std::string stored_note(const StoreClamp& c, PixelType type);

/// --depth for outputs: resolves the requested type (if any) against the
/// input's type and what the output format can store.
Result<PixelType> resolve_output_type(std::optional<PixelType> requested, PixelType input,
                                      const std::string& output_path);

/// False for formats that cannot store an alpha channel (JPEG), by the
/// path's extension.
bool format_stores_alpha(const std::string& path);

/// Provenance metadata for an output: Software, ImageDescription (the
/// subcommand and its parameters) and bumpkit:* attributes.
std::vector<std::pair<std::string, std::string>> provenance(const std::string& subcommand,
                                                            const std::string& parameters);

/// Reads a normal map and decodes it to signed vectors in the Y-up frame.
/// `info` receives the file's header.
Result<Image> read_normals(const std::string& path, const ReadOptions& read,
                           const NormalDecodeOptions& decode, ImageInfo* info = nullptr);

/// Checks a report path (--json) before any work: empty means no report; it
/// must not name the main output or an input, and its folder must exist.
/// "-" means standard output: refused when the image output is "-" too (or
/// another report already goes there); progress lines then go to stderr.
Status check_report_path(const std::string& report, const std::string& output,
                         const std::vector<std::string>& inputs);

/// Writes a report after the main output was written ("-": to stdout). If the report cannot
/// be written, the main output is removed too, so a failed run leaves no
/// output (the report path was checked beforehand, so this is rare: a full
/// disk).
Status write_report(const std::string& report, const std::string& text, const std::string& output,
                    const std::vector<std::string>& inputs);

/// A number for progress and summary lines (%.6g, e.g. 0.25, 1e-07); JSON
/// reports use src/json_writer.hpp.
std::string number(double v);

/// "8-bit", "16-bit", "half", "float".
std::string depth_label(PixelType t);

}  // namespace bumpkit::cli
