// bumpkit lut -o OUT --size K: export the sin/cos table the polar transform
// reads, with its measured error.
#include "common.hpp"

namespace bumpkit::cli {
namespace {

struct LutArgs {
    std::string output;
    int size = 4096;
    LutInterp interp = LutInterp::linear;
    std::optional<LutFormat> format;
    double shininess = 512.0;
    bool quiet = false;
};

std::optional<LutFormat> format_from_extension(const std::string& path) {
    const auto dot = path.rfind('.');
    const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
    if (ext == ".exr") return LutFormat::exr;
    if (ext == ".bin") return LutFormat::bin;
    if (ext == ".h" || ext == ".c" || ext == ".inc") return LutFormat::c;
    if (ext == ".json") return LutFormat::json;
    return std::nullopt;
}

Status write_exr(const std::string& path, const SinCosTable& t, LutInterp interp) {
    PixelBuffer px(PixelType::f32, t.size() + 1, 1, 2);
    for (int i = 0; i <= t.size(); ++i) {
        // EXR stores channels sorted by name, so they are written in that order.
        px.row<float>(0)[2 * i] = t.cos_data()[i];
        px.row<float>(0)[2 * i + 1] = t.sin_data()[i];
    }
    WriteOptions w;
    w.type = PixelType::f32;
    w.channel_names = {"cos", "sin"};
    w.metadata = provenance(
        "lut", "size=" + std::to_string(t.size()) + " interp=" + std::string(to_string(interp)));
    w.metadata.emplace_back("bumpkit:lut:size", std::to_string(t.size()));
    w.metadata.emplace_back("bumpkit:lut:interp", std::string(to_string(interp)));
    w.metadata.emplace_back("bumpkit:lut:mapping",
                            "column i = angle i * 2pi / size; column size repeats column 0");
    return write_image(path, px, w);
}

int run_lut(LutArgs& a) {
    if (const std::string e = source_date_epoch_error(); !e.empty())  // the .exr is stamped
        return report(Status::error(ErrorCode::usage, "SOURCE_DATE_EPOCH", "", e));
    const auto format = a.format ? a.format : format_from_extension(a.output);
    if (!format)
        return report(Status::error(ErrorCode::usage, "lut", a.output,
                                    "cannot tell the format from the extension; use --format " +
                                        enum_choices<LutFormat>()));
    auto table = SinCosTable::make(a.size);
    if (!table) return report(table.status());
    const SinCosTable& t = table.value();
    const Status s = *format == LutFormat::exr
                         ? write_exr(a.output, t, a.interp)
                         : write_file(a.output, serialize_lut(t, a.interp, *format));
    if (!s) return report(s);
    const LutShadingError e = measure_lut_shading_error(t, a.interp, a.shininess);
    inform(a.quiet, "bumpkit: lut: wrote " + a.output + " (" + std::to_string(t.size()) +
                        " entries + guard, " + std::string(to_string(*format)) + ", " +
                        std::string(to_string(a.interp)) + ")\n" + "max sin/cos error: " +
                        number(e.sin_cos_max) + " (bound " + number(t.error_bound(a.interp)) +
                        ")\n" + "shading error vs exact trig, 8-bit levels: diffuse " +
                        number(e.diffuse_levels) + ", specular n=" + number(a.shininess) + " " +
                        number(e.specular_levels) + "; | |L'| - 1 | up to " +
                        number(e.unit_length_error));
    return 0;
}

}  // namespace

void add_lut(Registry& r) {
    auto args = std::make_shared<LutArgs>();
    CLI::App* sub =
        r.app.add_subcommand("lut", "Export the sin/cos table the polar transform uses");
    sub->footer("lut runs alone: it is no stage of a chain or a batch.");
    sub->add_option("-o,--output", args->output, "Table to write (.exr, .bin, .h, .json)")
        ->required();
    sub->add_option("--size", args->size, "Entries over a full turn (a power of two)")
        ->check(Range(kMinLutSize, kMaxLutSize))
        ->capture_default_str();
    add_enum(sub, "--interp", args->interp, "How the consumer reads between entries");
    sub->add_option_function<std::string>(
           "--format", [args](const std::string& s) { args->format = parse_enum<LutFormat>(s); },
           "Output format " + enum_choices<LutFormat>() + " (default: from the extension)")
        ->type_name("FORMAT")
        ->check(CLI::IsMember({"exr", "bin", "c", "json"}));
    sub->add_option("--shininess", args->shininess, "Exponent for the reported specular error")
        ->check(Range(1.0, 100000.0))
        ->capture_default_str();
    sub->add_flag("-q,--quiet", args->quiet, "Print nothing on success");
    sub->callback([args, &r] { r.action = [args] { return run_lut(*args); }; });
}

}  // namespace bumpkit::cli
