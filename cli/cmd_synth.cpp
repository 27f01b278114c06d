// bumpkit synth -o OUT: deterministic synthetic height maps for tests,
// benchmarks and demos.
#include "common.hpp"

namespace bumpkit::cli {
namespace {

struct SynthArgs {
    std::string output;
    SynthOptions options;
    PixelType depth = PixelType::u16;
    int size = 0;
    bool quiet = false;
};

int run_synth(SynthArgs& a) {
    SynthOptions o = a.options;
    if (a.size > 0) o.width = o.height = a.size;
    auto type = resolve_output_type(a.depth, a.depth, a.output);
    if (!type) return report(type.status());
    const Image height = synth_height(o);
    WriteOptions w;
    w.type = type.value();
    w.metadata = provenance("synth", "pattern=" + std::string(to_string(o.pattern)) +
                                         " width=" + std::to_string(o.width) +
                                         " height=" + std::to_string(o.height) +
                                         " seed=" + std::to_string(o.seed));
    if (Status s = write_image(a.output, quantize(height.view(), w.type), w); !s) return report(s);
    inform(a.quiet, "bumpkit: synth: wrote " + a.output + " (" + std::to_string(o.width) + "x" +
                        std::to_string(o.height) + ", " + depth_label(w.type) + " " +
                        std::string(to_string(o.pattern)) + ")");
    return 0;
}

}  // namespace

void add_synth(Registry& r) {
    auto args = std::make_shared<SynthArgs>();
    CLI::App* sub =
        r.app.add_subcommand("synth", "Write a synthetic height map (tests, benchmarks, demos)");
    sub->add_option("-o,--output", args->output, "Height map to write")->required();
    add_enum(sub, "--pattern", args->options.pattern, "Height pattern");
    sub->add_option("--width", args->options.width, "Width in texels")
        ->check(CLI::Range(1, 65536))
        ->capture_default_str();
    sub->add_option("--height", args->options.height, "Height in texels")
        ->check(CLI::Range(1, 65536))
        ->capture_default_str();
    sub->add_option("--size", args->size, "Width and height in texels")
        ->check(CLI::Range(1, 65536));
    sub->add_option("--seed", args->options.seed, "Random seed")->capture_default_str();
    add_enum(sub, "--depth", args->depth, "Stored samples");
    sub->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
    sub->callback([args, &r] { r.action = [args] { return run_synth(*args); }; });
}

}  // namespace bumpkit::cli
