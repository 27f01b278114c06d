// bumpkit synth -o OUT: deterministic synthetic height maps for tests,
// benchmarks and demos (a stage that can start a chain).
#include "stage.hpp"

namespace bumpkit::cli {
namespace {

class SynthStage final : public Stage {
public:
    SynthOptions options;
    PixelType depth = PixelType::u16;
    int size = 0;

    const char* name() const override { return "synth"; }

    SynthOptions resolved() const {
        SynthOptions o = options;
        if (size > 0) o.width = o.height = size;
        return o;
    }

    std::string settings() const override {
        const SynthOptions o = resolved();
        return "pattern=" + std::string(to_string(o.pattern)) +
               " width=" + std::to_string(o.width) + " height=" + std::to_string(o.height) +
               " seed=" + std::to_string(o.seed);
    }

    Status load(StageData& d) override {
        if (!input.empty())
            return Status::error(ErrorCode::usage, name(), input, "synth takes no input file");
        // The size options make the image: refused (usage) past --max-pixels
        // or --max-memory before it is allocated. Peak RSS over start-up at
        // 2048x2048: 21 MiB (16-bit PNG), 56 MiB (float EXR); the estimate is
        // the reader's for one channel (160 MiB).
        const SynthOptions o = resolved();
        if (Status s =
                check_made_size(size > 0 ? "--size" : "--width x --height", o.width, o.height,
                                stage_memory_estimate(o.width, o.height, 1, 1.0), common.read);
            !s)
            return s;
        d.payload = Samples{synth_height(o)};
        const Image& image = d.get<Samples>().image;
        d.info.width = image.width();
        d.info.height = image.height();
        d.info.channels = 1;
        d.info.type = depth;  // downstream depth defaults follow --depth
        d.origin.clear();
        return {};
    }

    Status run(StageData&) override {
        if (input == kChained)
            return Status::error(ErrorCode::usage, name(), "", "synth can only start a chain");
        return {};
    }

    Result<std::string> write(const StageData& d) override {
        const std::string target = output_format_path(output, common.format);
        auto type = resolve_output_type(depth, depth, target);
        if (!type) return type.status();
        WriteOptions w = stage_write_options(*this, d, type.value());
        w.format = common.format.empty() ? "png" : common.format;
        const Image& image = d.get<Samples>().image;
        if (Status s = write_image(output, quantize(image.view(), w.type), w); !s) return s;
        return "bumpkit: synth: wrote " + output + " (" + std::to_string(image.width()) + "x" +
               std::to_string(image.height()) + ", " + depth_label(w.type) + " " +
               std::string(to_string(resolved().pattern)) + ")";
    }
};

// CLI11 2.1 prints a hidden operand as "[]" in the usage line.
class NoHiddenOperandFormatter final : public CLI::Formatter {
public:
    std::string make_usage(const CLI::App* app, std::string name) const override {
        std::string usage = CLI::Formatter::make_usage(app, std::move(name));
        if (const auto at = usage.find(" []"); at != std::string::npos) usage.erase(at, 3);
        return usage;
    }
};

}  // namespace

void add_synth(Registry& r) {
    auto stage = std::make_shared<SynthStage>();
    CLI::App* sub =
        r.app.add_subcommand("synth", "Write a synthetic height map (tests, benchmarks, demos)");
    sub->add_option("input", stage->input, "(none: synth starts a chain)")->group("");
    // The hidden operand (there only to refuse one) stays out of the usage line.
    sub->formatter(std::make_shared<NoHiddenOperandFormatter>());
    sub->footer("synth starts a chain, e.g. bumpkit synth --size 512 then from-height -o n.png");
    add_stage_io(sub, *stage, "Height map to write");
    add_enum(sub, "--pattern", stage->options.pattern, "Height pattern");
    sub->add_option("--width", stage->options.width, "Width in texels")
        ->check(Range(1, 65536))
        ->capture_default_str();
    sub->add_option("--height", stage->options.height, "Height in texels")
        ->check(Range(1, 65536))
        ->capture_default_str();
    sub->add_option("--size", stage->size, "Width and height in texels")->check(Range(1, 65536));
    sub->add_option("--seed", stage->options.seed, "Random seed")->capture_default_str();
    add_enum(sub, "--depth", stage->depth, "Stored samples");
    sub->callback([stage, &r] { r.stage = std::make_unique<SynthStage>(*stage); });
}

}  // namespace bumpkit::cli
