// bumpkit mip IN -o OUT: a normal-aware MIP chain (see bumpkit/mip.hpp), as
// one MIP-mapped file (tiled .exr, .tif), one multi-subimage file (.exr
// parts, .tif pages) or one file per level,
// optionally with a Toksvig gloss chain (--gloss). A chainable stage (last).
#include <filesystem>

#include "json_writer.hpp"
#include "stage.hpp"

namespace bumpkit {

/// How the levels are stored.
enum class MipLayout {
    automatic,  ///< mipmap for .exr (full chains; else subimages) and .tif, files otherwise
    mipmap,     ///< one MIP-mapped file (tiled EXR, TIFF reduced-resolution pages)
    subimages,  ///< one file, one subimage per level
    files,      ///< {stem}_mip{N}{ext} per level, N from 0
};

template <>
struct EnumNames<MipLayout> {
    static constexpr std::array<std::pair<MipLayout, std::string_view>, 4> table{{
        {MipLayout::automatic, "auto"},
        {MipLayout::mipmap, "mipmap"},
        {MipLayout::subimages, "subimages"},
        {MipLayout::files, "files"},
    }};
};

namespace cli {
namespace {

namespace fs = std::filesystem;

std::string lower_ext(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    for (char& ch : ext)
        ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return ext;
}

bool holds_subimages(const std::string& path) {
    const std::string ext = lower_ext(path);
    return ext == ".exr" || ext == ".tif" || ext == ".tiff";
}

// The path of level `level` in the files layout: {stem}_mip{N}{ext}.
std::string level_path(const std::string& path, int level) {
    const fs::path p(path);
    return (p.parent_path() /
            (p.stem().string() + "_mip" + std::to_string(level) + p.extension().string()))
        .string();
}

// A buffer with `alpha` (1 channel, same type and size) appended.
PixelBuffer with_alpha(const PixelBuffer& rgb, const PixelBuffer& alpha) {
    PixelBuffer out(rgb.type(), rgb.width(), rgb.height(), 4);
    const std::size_t b = rgb.sample_bytes();
    for (int y = 0; y < rgb.height(); ++y) {
        const std::byte* s = rgb.bytes() + static_cast<std::size_t>(y) * rgb.row_bytes();
        const std::byte* a = alpha.bytes() + static_cast<std::size_t>(y) * alpha.row_bytes();
        std::byte* d = out.bytes() + static_cast<std::size_t>(y) * out.row_bytes();
        for (int x = 0; x < rgb.width(); ++x) {
            std::copy_n(s + 3 * b * static_cast<std::size_t>(x), 3 * b,
                        d + 4 * b * static_cast<std::size_t>(x));
            std::copy_n(a + b * static_cast<std::size_t>(x), b,
                        d + 4 * b * static_cast<std::size_t>(x) + 3 * b);
        }
    }
    return out;
}

class MipStage final : public Stage {
public:
    MipOptions options;
    NormalDecodeOptions decode;
    MipLayout layout = MipLayout::automatic;
    std::optional<PixelType> depth;
    std::string gloss, json;

    std::vector<std::string> written_reports() const override {
        return json.empty() ? std::vector<std::string>{} : std::vector<std::string>{json};
    }

    // Every level file of the normal chain and the gloss chain. With one file
    // per level, their number comes from level 0's size (as written).
    std::vector<std::string> written_images() const override {
        std::vector<std::string> files;
        for (const std::string& path : {output, gloss}) {
            if (path.empty()) continue;
            if (subimages(path)) {
                files.push_back(path);
                continue;
            }
            const std::string first = level_path(path, 0);
            files.push_back(first);
            auto info = read_image_info(first);
            if (!info) continue;  // missing: not up to date
            const int count = options.levels > 0
                                  ? options.levels
                                  : mip_level_count(info.value().width, info.value().height);
            for (int k = 1; k < count; ++k)
                files.push_back(level_path(path, k));
        }
        return files;
    }
    // The one file, or every level file a chain of up to 32 levels (65536^2:
    // 17) may write, for the normal chain and the gloss chain.
    std::vector<std::string> claimed_outputs() const override {
        std::vector<std::string> names;
        for (const std::string& path : {output, gloss}) {
            if (path.empty()) continue;
            if (subimages(path) || path == "-") {
                names.push_back(path);
                continue;
            }
            for (int k = 0; k < 32; ++k)
                names.push_back(level_path(path, k));
        }
        return names;
    }
    double shininess = kDefaultShininess;
    bool length_in_alpha = false;
    // Shared with a later stage of the chain (encode stores these levels).
    std::shared_ptr<MipChain> chain = std::make_shared<MipChain>();

    const char* name() const override { return "mip"; }
    // Peak RSS over start-up at 2048x2048 RGB 16-bit: 241 MiB (box and
    // Kaiser), 265 MiB with --gloss: 1.25 and 1.4 x the reader's estimate.
    Status load(StageData& d) override {
        return load_with_estimate(*this, d, gloss.empty() ? 1.5 : 1.75);
    }

    std::string settings() const override {
        std::string p = "filter=" + std::string(to_string(options.filter)) +
                        " edge=" + std::string(to_string(options.edge)) +
                        " levels=" + std::to_string(options.levels);
        if (options.filter == MipFilter::kaiser)
            p += " kaiser-width=" + number(options.kaiser_width) +
                 " kaiser-alpha=" + number(options.kaiser_alpha);
        if (!gloss.empty()) p += " shininess=" + number(shininess);
        if (length_in_alpha) p += " length-in-alpha=1";
        return p;
    }

    // One file holds the chain (MIP-mapped or one subimage per level).
    bool subimages(const std::string& path) const {
        return layout == MipLayout::subimages || layout == MipLayout::mipmap ||
               (layout == MipLayout::automatic && holds_subimages(path));
    }
    // The one file is MIP-mapped: asked for, or auto where the format holds
    // the chain (an OpenEXR MIP-mapped file holds every level to 1x1).
    bool mip_mapped(const std::string& path) const {
        if (layout == MipLayout::mipmap) return true;
        if (layout != MipLayout::automatic || !holds_subimages(path)) return false;
        if (lower_ext(path) != ".exr") return true;
        const ConstImageView top = chain->levels.front().normals.view();
        return chain->levels.size() ==
               static_cast<std::size_t>(mip_level_count(top.width, top.height));
    }
    // How the chain is stored, for messages.
    const char* layout_label(const std::string& path) const {
        if (!subimages(path)) return "files";
        return mip_mapped(path) ? "MIP-mapped" : "subimages";
    }

    Status check_paths(const StageData& d) const {
        if (output == "-")
            return Status::error(ErrorCode::usage, name(), "-",
                                 "a MIP chain cannot go to standard output");
        for (const std::string& p : {output, gloss})
            if (!p.empty() && (layout == MipLayout::subimages || layout == MipLayout::mipmap) &&
                !holds_subimages(p))
                return Status::error(
                    ErrorCode::usage, name(), p,
                    "--layout " + std::string(to_string(layout)) + " needs .exr or .tif");
        if (!gloss.empty() && same_file(gloss, output))
            return Status::error(ErrorCode::usage, name(), gloss, "--gloss names the output");
        std::vector<std::string> inputs{d.origin};
        if (!gloss.empty()) inputs.push_back(gloss);
        return check_report_path(json, output, inputs);
    }

    Status run(StageData& d) override {
        if (Status s = check_paths(d); !output.empty() && !s) return s;
        if (Status s = to_normals(d, decode, common.exec, name()); !s) return s;
        MipOptions o = options;
        o.exec = common.exec;
        chain = std::make_shared<MipChain>();  // a fresh chain each run (batch jobs)
        if (Status s = mip_chain(d.get<Normals>().image.view(), o, *chain); !s)
            return Status::error(s.code(), name(), d.origin, s.cause());
        d.get<Normals>().mips = chain;
        return {};
    }

    // Every file of the run: the normal chain and the gloss chain.
    Result<std::vector<ImageFile>> files(const StageData& d) const {
        std::vector<ImageFile> out;
        auto add = [&](const std::string& path, bool normals) -> Status {
            auto type = resolve_output_type(depth, d.info.type, path);
            if (!type) return type.status();
            WriteOptions w = stage_write_options(*this, d, type.value());
            if (!gloss.empty()) w.protected_paths.push_back(normals ? gloss : output);
            std::vector<PixelBuffer> levels;
            for (const MipLevel& level : chain->levels) {
                if (!normals) {
                    levels.push_back(quantize(toksvig_map(level.length.view(), shininess).view(),
                                              type.value(), common.exec));
                    continue;
                }
                PixelBuffer rgb = encode_normals(level.normals.view(), type.value(),
                                                 d.get<Normals>().y, common.exec);
                levels.push_back(
                    length_in_alpha
                        ? with_alpha(rgb, quantize(level.length.view(), type.value(), common.exec))
                        : std::move(rgb));
            }
            if (subimages(path)) {
                w.mip_levels = mip_mapped(path);
                if (w.mip_levels && lower_ext(path) == ".exr" &&
                    levels.size() != static_cast<std::size_t>(mip_level_count(
                                         levels.front().width(), levels.front().height())))
                    return Status::error(ErrorCode::usage, name(), path,
                                         "an OpenEXR MIP-mapped file holds the full chain: "
                                         "use --levels 0 or --layout subimages");
                out.push_back({path, std::move(levels), w});
                return {};
            }
            for (std::size_t k = 0; k < levels.size(); ++k)
                out.push_back({level_path(path, static_cast<int>(k)), {std::move(levels[k])}, w});
            return {};
        };
        if (Status s = add(output, true); !s) return s;
        if (!gloss.empty())
            if (Status s = add(gloss, false); !s) return s;
        return out;
    }

    std::string report_json(const StageData& d, const std::vector<ImageFile>& written) const {
        json::Array files;
        for (const ImageFile& f : written)
            files.string(f.path);
        json::Array levels;
        for (std::size_t k = 0; k < chain->levels.size(); ++k) {
            const MipLevel& l = chain->levels[k];
            levels.raw(json::Object()
                           .integer("level", k)
                           .integer("width", l.normals.width())
                           .integer("height", l.normals.height())
                           .number("mean_length", l.mean_length)
                           .number("min_length", l.min_length)
                           .str());
        }
        return json::Object()
            .string("input", d.origin)
            .string("filter", to_string(options.filter))
            .string("edge", to_string(options.edge))
            .integer("replaced", chain->replaced)
            .array("files", files)
            .array("levels", levels)
            .line();
    }

    // Where the normal chain went: the one file, or the per-level files by
    // name (the gloss chain is reported on its own line).
    std::string written_names(const std::vector<ImageFile>& all) const {
        if (subimages(output) || chain->levels.size() < 2) return all.front().path;
        const std::size_t last = chain->levels.size() - 1;
        if (last < 4) {
            std::string s;
            for (std::size_t k = 0; k <= last; ++k)
                s += (k ? ", " : "") + all[k].path;
            return s;
        }
        return all.front().path + " .. " + all[last].path;
    }

    Result<std::string> write(const StageData& d) override {
        if (Status s = check_paths(d); !s) return s;
        auto all = files(d);
        if (!all) return all.status();
        if (Status s = write_images(all.value()); !s) return s;
        if (Status s = write_report(json, report_json(d, all.value()), output, {d.origin}); !s) {
            for (const ImageFile& f : all.value()) {
                std::error_code ec;
                fs::remove(f.path, ec);
            }
            return s;
        }
        const ConstImageView top = chain->levels.front().normals.view();
        std::string line = "bumpkit: mip: wrote " + std::to_string(chain->levels.size()) +
                           " levels of " + std::to_string(top.width) + "x" +
                           std::to_string(top.height) + " to " + written_names(all.value()) + " (" +
                           layout_label(output) + ", " +
                           depth_label(all.value().front().options.type) + ", " + settings() + ")";
        if (!gloss.empty()) line += "\ngloss (Toksvig, s = " + number(shininess) + "): " + gloss;
        if (chain->replaced)
            line += "\n" + std::to_string(chain->replaced) + " zero or non-finite texels made +Z";
        for (std::size_t k = 0; k < chain->levels.size(); ++k) {
            const MipLevel& l = chain->levels[k];
            line += "\nlevel " + std::to_string(k) + ": " + std::to_string(l.normals.width()) +
                    "x" + std::to_string(l.normals.height()) + ", |Na| mean " +
                    number(l.mean_length) + " min " + number(l.min_length);
        }
        return line;
    }
};

}  // namespace

void add_mip(Registry& r) {
    auto stage = std::make_shared<MipStage>();
    CLI::App* sub = r.app.add_subcommand(
        "mip", "Normal-aware MIP chain (renormalized averages), optional Toksvig gloss chain");
    sub->add_option("input", stage->input, "Normal map ('-' for stdin)");
    add_stage_io(sub, *stage,
                 "MIP chain: .exr/.tif (one MIP-mapped file) or {stem}_mip{N}.ext files",
                 StdoutOutput::refused);
    add_enum(sub, "--filter", stage->options.filter, "Downsampling filter");
    add_enum(sub, "--edge", stage->options.edge, "Samples outside the image (Kaiser, odd sizes)");
    add_enum(sub, "--layout", stage->layout,
             "One MIP-mapped file, one multi-subimage file, or one file per level");
    sub->add_option("--levels", stage->options.levels,
                    "Levels to write, the input included (default 0: down to 1x1)")
        ->check(Range(0, 32));
    sub->add_option("--kaiser-width", stage->options.kaiser_width,
                    "Kaiser radius in output texels (default 3)")
        ->check(Range(0.5, 8.0));
    sub->add_option("--kaiser-alpha", stage->options.kaiser_alpha,
                    "Kaiser window parameter (default 4)")
        ->check(Range(0.0, 64.0));
    sub->add_option("--gloss", stage->gloss,
                    "Also write the Toksvig factor |Na| / (|Na| + s (1 - |Na|)) per level, in "
                    "the same layout");
    sub->add_option("--shininess", stage->shininess,
                    "Base specular power s of the Toksvig factor (default 32)")
        ->check(Range(0.0, 1e6));
    sub->add_flag("--length-in-alpha", stage->length_in_alpha,
                  "Store |Na| (the lost length) in the alpha channel of each level");
    add_enum(sub, "--y", stage->decode.y, "Green convention of the input normal map");
    add_enum(sub, "--encoding", stage->decode.encoding,
             "Float input: components signed or stored 0..1 (auto: from the values)");
    sub->add_flag("--reconstruct-z", stage->decode.reconstruct_z,
                  "Input has X and Y only: z = sqrt(1 - x^2 - y^2)");
    add_optional_enum(sub, "--depth", stage->depth,
                      "Output samples; default: the input's depth where the format stores it");
    sub->add_option("--json", stage->json, "Also write the per-level report as JSON");
    sub->callback([stage, &r] { r.stage = std::make_unique<MipStage>(*stage); });
}

}  // namespace cli
}  // namespace bumpkit
