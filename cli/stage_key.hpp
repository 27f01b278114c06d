// What can change an output's bytes, derived from the parsed command line.
//
// Every option of a stage is in the key of its outputs unless it is declared
// output-neutral here (one table, kNeutralOptions in stage_key.cpp); options
// whose value names a file read by the run are in the key by path and by the
// content of the file. The key also holds bumpkit's version and build (the
// GNU build IDs of the binary and every library loaded) and the environment that changes bytes
// (SOURCE_DATE_EPOCH; $OCIO where a stage reads colour). Provenance metadata
// (ImageDescription, bumpkit:chain) comes from the same captured options.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace bumpkit::cli {

class Stage;

/// One option as parsed: its name ("--light", or a positional's name) and
/// the values given, in order.
struct GivenOption {
    std::string name;
    std::vector<std::string> values;
};

/// The role of an option in the key.
enum class OptionRole {
    value,    ///< changes the output: in the key and the provenance
    neutral,  ///< cannot change the output's bytes (see kNeutralOptions)
    file,     ///< names a file the stage reads: in the key by path and content
    primary,  ///< the stage's main input (the chain's input file is hashed separately)
};

/// The role of option `name` (as GivenOption::name) of subcommand `stage`.
OptionRole option_role(const std::string& stage, const std::string& name);

/// Why a neutral option cannot change the output ("" for other roles).
const char* neutral_reason(const std::string& name);

/// The name an option is known by in keys and tests: its first long name
/// ("--light"), else its first short name, else the positional's name.
std::string option_name(const CLI::Option& o);

/// Every option of a parsed subcommand that was given (count > 0), sorted by
/// name (the values of one option keep their order).
std::vector<GivenOption> capture_given(const CLI::App& sub);

/// "--light 1,0,1 --y down": the value options of a stage, for provenance
/// and summaries (values quoted where they hold spaces).
std::string describe_given(const Stage& stage);

/// Files the stage reads besides the chain's input: its file options, and
/// the colour config of $OCIO when the stage reads colour without
/// --ocio-config.
std::vector<std::string> stage_file_inputs(const Stage& stage);

/// The key text of a chain without its input file's content: version,
/// build, environment, each stage's name, value options, and the path and
/// content hash of every file input (a file that cannot be read is keyed
/// as such, so it never matches a stored key). Lines of text, for tests.
std::string chain_key_text(const std::vector<std::unique_ptr<Stage>>& stages);

/// The key stored in an output: XXH3-64 (hex) of the key text and the
/// content hash of the bytes the chain's input was read from.
std::string output_key(const std::string& key_text, std::uint64_t input_hash);

/// The GNU build ID of the running binary in hex, "+" a hash of the build IDs
/// of every object loaded at start-up (libraries included; a hash of the
/// binary's file when it has none) and of codec_module_identity() (the
/// OpenImageIO module and its libraries, from their files: the same whether
/// or not this process has loaded them).
const std::string& build_id();

/// build_id() computed anew (for tests: it must not change once the module
/// is loaded).
std::string compute_build_id();

}  // namespace bumpkit::cli
