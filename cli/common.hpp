// Shared by the subcommand handlers: option helpers, error reporting, output
// provenance. No algorithm code lives in cli/.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bumpkit/bumpkit.hpp"

namespace bumpkit::cli {

/// What a subcommand handler runs once the command line parsed: returns the
/// process exit code.
using Action = std::function<int()>;

class Stage;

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
int report(const Status& status);

/// Prints a progress or result line unless --quiet: on stdout, or on
/// stderr once set_messages_to_stderr(true) (image data goes to stdout).
void inform(bool quiet, const std::string& line);
void set_messages_to_stderr(bool on);

/// An option taking one of EnumNames<E>'s spellings. The help text lists the
/// choices and the default from the same table.
template <class E>
CLI::Option* add_enum(CLI::App* app, const std::string& name, E& value, const std::string& help) {
    const std::string choices = enum_choices<E>();
    auto* opt = app->add_option_function<std::string>(
        name, [&value](const std::string& s) { value = *parse_enum<E>(s); },
        help + " (" + choices + "; default " + std::string(to_string(value)) + ")");
    opt->type_name("NAME");
    opt->check(CLI::Validator(
        [choices](std::string& s) -> std::string {
            return parse_enum<E>(s) ? std::string() : "'" + s + "' is not one of " + choices;
        },
        ""));
    return opt;
}

/// An enum option that stays unset unless given (--depth, --output-y):
/// `help` names what the default is.
template <class E>
CLI::Option* add_optional_enum(CLI::App* app, const std::string& name, std::optional<E>& value,
                               const std::string& help) {
    const std::string choices = enum_choices<E>();
    auto* opt = app->add_option_function<std::string>(
        name, [&value](const std::string& s) { value = parse_enum<E>(s); }, help);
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

/// --threads, --simd, --max-pixels, --quiet: the options every file-processing
/// subcommand takes.
struct CommonOptions {
    Execution exec;
    ReadOptions read;
    bool quiet = false;
    std::string format;  ///< of '-' output
};
void add_common_options(CLI::App* app, CommonOptions& o);

/// --depth for outputs: resolves the requested type (if any) against the
/// input's type and what the output format can store.
Result<PixelType> resolve_output_type(std::optional<PixelType> requested, PixelType input,
                                      const std::string& output_path);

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
Status check_report_path(const std::string& report, const std::string& output,
                         const std::vector<std::string>& inputs);

/// Writes a report after the main output was written. If the report cannot
/// be written, the main output is removed too, so a failed run leaves no
/// output (the report path was checked beforehand, so this is rare: a full
/// disk).
Status write_report(const std::string& report, const std::string& text, const std::string& output,
                    const std::vector<std::string>& inputs);

/// A JSON string literal (quotes and escapes included).
std::string json_string(const std::string& s);

/// A number for reports: round-trip formatting, e.g. 0.25, 1e-07.
std::string number(double v);

/// "8-bit", "16-bit", "half", "float".
std::string depth_label(PixelType t);

}  // namespace bumpkit::cli
