// Chainable subcommands: each is a Stage that loads its input file (when it
// is first), transforms the data in memory, and writes its output (when it
// has one). A chain `A ... then B ... then C -o OUT` passes float data from
// stage to stage; its result is the same as running the stages one by one
// through float files.
#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "common.hpp"
#include "stage_key.hpp"

namespace bumpkit::cli {

/// The input placeholder of every stage after the first.
inline constexpr const char* kChained = "<previous stage>";

/// Samples not yet interpreted: a file as read (heights, or a map still to
/// decode), or heights a stage made (to-height: what from-height reads).
struct Samples {
    Image image;
};
/// 3 channels, signed, in the Y-up frame; `y` is the convention they came in.
struct Normals {
    Image image;
    YConvention y = YConvention::up;
    /// The MIP chain a `mip` stage made of `image` (null before one ran);
    /// `encode` stores these levels instead of making its own.
    std::shared_ptr<const MipChain> mips;
};
/// A polar map (its layout holds the source map's Y convention).
struct Polar {
    PolarMap map;
};
/// Linear RGB(A), a shaded preview.
struct Shaded {
    Image image;
};

/// What passes from stage to stage: one of the kinds above, with the chain's
/// input header, provenance and key.
struct StageData {
    std::variant<Samples, Normals, Polar, Shaded> payload;
    ImageInfo info;       ///< header of the chain's input file
    std::string origin;   ///< the chain's input path
    std::string history;  ///< "from-height --y down | polar ..." (provenance)
    std::string hash;     ///< the output key (stage_key.hpp), stored in every output

    template <class T>
    bool is() const {
        return std::holds_alternative<T>(payload);
    }
    template <class T>
    T& get() {
        return std::get<T>(payload);
    }
    template <class T>
    const T& get() const {
        return std::get<T>(payload);
    }
};

/// "an image", "a normal map", "a polar map", "a shaded image".
const char* kind_name(const StageData& d);

class Stage {
public:
    virtual ~Stage() = default;
    virtual const char* name() const = 0;
    /// The settings the stage ran with, resolved (auto choices, defaults), for
    /// summary lines and the bumpkit:settings attribute; called after run().
    /// Not part of the key: that comes from `given` (stage_key.hpp).
    virtual std::string settings() const { return {}; }
    /// Reads `input` when the stage is first. Default: the file as samples.
    virtual Status load(StageData& d);
    /// Transforms the data; `first` when no stage ran before.
    virtual Status run(StageData& d) = 0;
    /// Writes `output` (only called when it is set); returns the summary line.
    virtual Result<std::string> write(const StageData& d) = 0;
    /// Image files this stage writes, each of which must hold the key for the
    /// stage to be up to date (default: -o). Called before the run.
    virtual std::vector<std::string> written_images() const {
        return output.empty() ? std::vector<std::string>{} : std::vector<std::string>{output};
    }
    /// Every name the stage may write its images to, for the check that no
    /// output names an input (before anything is read; default: -o).
    virtual std::vector<std::string> claimed_outputs() const {
        return output.empty() ? std::vector<std::string>{} : std::vector<std::string>{output};
    }
    /// Report files this stage writes (--json): each must exist.
    virtual std::vector<std::string> written_reports() const { return {}; }
    /// False for checks (compare, validate): they end a chain without -o,
    /// print their report from run() and set `verdict`.
    virtual bool writes_output() const { return true; }

    /// A check's result: 0 passed (or no check), 1 failed. The chain exits
    /// with the largest verdict when nothing else failed.
    int verdict = 0;

    std::string input, output;
    CommonOptions common;
    /// Every option given on the command line, as parsed (stage_key.hpp).
    std::vector<GivenOption> given;
    /// --if-changed: skip the run when every output already holds its key.
    bool if_changed = false;
    /// Set by execute_chain: a later stage reads this stage's data.
    bool downstream = false;
};

/// Checks a chain: the last stage writes an output, no output is an input or
/// another stage's output, at most one writes standard output.
Status check_chain(const std::vector<std::unique_ptr<Stage>>& stages);

/// Runs a checked chain; collects the summary line of every write. Every
/// output stores output_key(key_text, hash of the input bytes as read).
Status execute_chain(std::vector<std::unique_ptr<Stage>>& stages, const std::string& key_text,
                     std::vector<std::string>& summaries);

/// Runs stages in order and prints their summaries; returns the exit code.
int run_chain(std::vector<std::unique_ptr<Stage>>& stages);

/// The key every output of the chain holds when it was made from the files
/// as they are now ("" when the input is standard input or unreadable).
std::string current_output_key(const std::vector<std::unique_ptr<Stage>>& stages,
                               const std::string& key_text);

/// True when every output of the chain exists and stores `key`.
bool outputs_hold_key(const std::vector<std::unique_ptr<Stage>>& stages, const std::string& key);

/// The hash stored in an output by a chain, or "" (read from the header).
std::string stored_hash(const ImageInfo& info);

/// The path whose extension picks the output format ("-" is "stdout.<format>").
std::string output_format_path(const std::string& output, const std::string& format);

/// Turns the data into Normals (Y-up, with the convention they came in): a file's
/// samples are decoded with `decode` (a polar map, known by its metadata,
/// through its angles), a polar map through its angles; a shaded image is a
/// usage error. Errors name `stage` and the chain's input.
Status to_normals(StageData& d, const NormalDecodeOptions& decode, const Execution& exec,
                  const char* stage);

/// A file's samples that are a polar map (known by its metadata) become
/// Polar; anything else is left as it is. Errors name `stage` and the input.
Status to_polar(StageData& d, const char* stage);

/// The alpha (fourth) channel of a file's samples not yet decoded, or an
/// empty image (no alpha, a polar map, or data a stage already made).
Image alpha_of(const StageData& d);

/// Writes the Polar data to stage.output (PNG for quantized angles, EXR for float,
/// with the layout metadata).
Status write_polar_map(const Stage& stage, const StageData& d);

/// WriteOptions with provenance for a stage's output.
WriteOptions stage_write_options(const Stage& stage, const StageData& d, PixelType type);

/// Registers the options every chainable stage shares: -o, --format,
/// --if-changed, --threads, --simd, --max-pixels, --max-memory, --quiet.
/// Whether -o can be '-' (then --format names the stream's format).
enum class StdoutOutput { allowed, refused };
void add_stage_io(CLI::App* sub, Stage& stage, const std::string& output_help,
                  StdoutOutput to_stdout = StdoutOutput::allowed);

}  // namespace bumpkit::cli
