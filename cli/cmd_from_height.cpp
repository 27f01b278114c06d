// bumpkit from-height IN -o OUT: height map -> normal map (a chainable stage).
#include <algorithm>
#include <cctype>
#include <cfloat>
#include <filesystem>
#include <optional>

#include <iostream>

#include "height_stream.hpp"
#include "height_stream_png.hpp"
#include "stage.hpp"

namespace bumpkit {

/// from-height --stream: whether rows stream through decode, kernel and
/// encode (memory bounded by the width) instead of the whole image.
enum class StreamMode { automatic, on, off };

template <>
struct EnumNames<StreamMode> {
    static constexpr std::array<std::pair<StreamMode, std::string_view>, 3> table{{
        {StreamMode::automatic, "auto"},
        {StreamMode::on, "on"},
        {StreamMode::off, "off"},
    }};
};

namespace cli {
namespace {

bool is_png_path(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& ch : ext)
        ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return ext == ".png";
}

class FromHeightStage final : public Stage {
public:
    HeightToNormalOptions options;
    std::optional<double> strength, texel_strength;
    std::optional<PixelType> depth;
    std::optional<double> nan_as;  // any finite double; stored as float, clamped to FLT_MAX
    int compression = -1;
    StreamMode stream = StreamMode::automatic;
    Image heights_;  ///< the input, kept for this stage's own (fused) output
    std::shared_ptr<detail::StreamedInput> streamed_;  ///< set when the rows stream

    const char* name() const override { return "from-height"; }

    HeightToNormalOptions resolved() const {
        HeightToNormalOptions o = options;
        if (strength) o.strength = *strength;
        o.texel_strength = texel_strength;
        if (nan_as)
            o.nan_as = static_cast<float>(std::clamp(*nan_as, -double{FLT_MAX}, double{FLT_MAX}));
        o.exec = common.exec;
        return o;
    }

    std::string settings() const override { return describe(resolved()); }

    // What the kernel runs with: --keep-alpha keeps the alpha when the input
    // has one (an RGB input gets an RGB output, and the summary says so).
    HeightToNormalOptions kernel_options(const ImageInfo& info) const {
        HeightToNormalOptions o = resolved();
        o.keep_alpha = o.keep_alpha && info.alpha_channel >= 0;
        return o;
    }
    std::string alpha_note(const ImageInfo& info) const {
        return options.keep_alpha && info.alpha_channel < 0
                   ? "\nbumpkit: from-height: " + input +
                         " has no alpha channel: --keep-alpha kept none"
                   : std::string();
    }

    Status load(StageData& d) override {
        if (Status s = open_stream(d); !s || streamed_) return s;
        return Stage::load(d);
    }

    // Streams when from-height is the only stage, reads a PNG the row
    // decoder reads and writes a PNG file, and --stream is on or (auto) the
    // image is large: above 64 Mpx, or when only the stream fits
    // --max-memory. Otherwise leaves streamed_ unset (the whole image is read).
    Status open_stream(StageData& d) {
        if (stream == StreamMode::off) return {};
        const bool on = stream == StreamMode::on;
        auto refuse = [&](const std::string& why) -> Status {
            if (!on) return {};
            return Status::error(ErrorCode::usage, "--stream on", input, why);
        };
        if (downstream || input == "-" || output == "-" || !is_png_path(output))
            return refuse("streams only as the only stage, from a PNG file to a PNG file");
        if (!on) {  // the header alone decides whether streaming pays
            const auto png = detail::peek_png(input);
            if (!png || png->interlaced || png->paletted) return {};
            const auto type = resolve_output_type(
                depth, png->bit_depth == 16 ? PixelType::u16 : PixelType::u8, output);
            if (!type) return {};
            if (!detail::stream_pays(
                    png->width, png->height,
                    estimated_memory(png->width, png->height, png->channels),
                    detail::stream_buffer_bytes(png->width, png->height, png->channels, resolved(),
                                                type.value()),
                    common.read.max_memory))
                return {};
        }
        auto opened = detail::open_streamed_png(input, common.read);
        if (!opened) return opened.status();
        if (!opened.value())
            return refuse("not a PNG the row decoder reads (interlaced or paletted)");
        detail::StreamedInput& in = *opened.value();
        const auto type = resolve_output_type(depth, in.info.type, output);
        if (!type) return type.status();
        const std::uint64_t need =
            in.file_bytes + detail::stream_buffer_bytes(in.info.width, in.info.height,
                                                        in.info.channels, resolved(), type.value());
        if (common.read.max_memory > 0 && need > common.read.max_memory)
            return Status::error(ErrorCode::input, "read", input,
                                 std::to_string(in.info.width) + "x" +
                                     std::to_string(in.info.height) + " streamed needs about " +
                                     std::to_string(need >> 20) + " MiB, over --max-memory " +
                                     std::to_string(common.read.max_memory >> 20) + " MiB");
        d.info = in.info;
        d.origin = input;
        d.payload = Samples{};
        streamed_ = std::make_shared<detail::StreamedInput>(std::move(in));
        return {};
    }

    std::string summary(int width, int height, int channels, PixelType type) const {
        return "bumpkit: from-height: wrote " + output + " (" + std::to_string(width) + "x" +
               std::to_string(height) + ", " + depth_label(type) +
               (channels == 4 ? " RGBA" : " RGB") + ", " + settings() + ")";
    }

    Result<std::string> write_streamed(const StageData& d, PixelType type, const WriteOptions& w) {
        detail::StreamedInput& in = *streamed_;
        const HeightToNormalOptions o = kernel_options(in.info);
        if (Status s = detail::write_png_streamed(*in.rows, o, type, output, w); !s) {
            // The kernel's errors name the input; the source's and the
            // writer's name their files already.
            if (s.what() == name() && s.file().empty())
                return Status::error(s.code(), name(), d.origin, s.cause());
            return s;
        }
        return summary(in.info.width, in.info.height, o.keep_alpha ? 4 : 3, type) +
               alpha_note(in.info);
    }

    Status run(StageData& d) override {
        if (!d.is<Samples>())
            return Status::error(ErrorCode::usage, name(), "",
                                 std::string("needs a height map, not ") + kind_name(d));
        if (options.keep_alpha && !output.empty() &&
            !format_stores_alpha(output_format_path(output, common.format)))
            return Status::error(ErrorCode::usage, "--keep-alpha", output,
                                 "this format (JPEG) stores no alpha channel");
        if (streamed_) {  // the rows are read by write()
            d.payload = Normals{Image{}, options.y, {}};
            return {};
        }
        if (looks_like_normal_map(d.get<Samples>().image.view()))
            std::cerr << "bumpkit: from-height: warning: " << d.origin
                      << " looks like a tangent-space normal map (RGB around 0.5, 0.5, 1 of "
                         "unit length), not a height map: its normals will not mean anything\n";
        heights_ = std::move(d.get<Samples>().image);
        // Downstream stages get float normals in the Y-up frame; this stage's
        // own output is encoded from the heights with its --y (fused kernel).
        // When no stage follows, only the encoded output is made (write(),
        // whose fused kernel makes the same checks).
        Image normals;
        if (downstream) {
            HeightToNormalOptions up = kernel_options(d.info);
            up.y = YConvention::up;
            if (Status s = height_to_normal(heights_.view(), up, normals); !s)
                return Status::error(s.code(), name(), d.origin, s.cause());
        }
        d.payload = Normals{std::move(normals), options.y, {}};
        return {};
    }

    Result<std::string> write(const StageData& d) override {
        const std::string target = output_format_path(output, common.format);
        auto type = resolve_output_type(depth, d.info.type, target);
        if (!type) return type.status();
        WriteOptions w = stage_write_options(*this, d, type.value());
        w.compression = compression;
        w.format = common.format.empty() ? "png" : common.format;
        if (streamed_) return write_streamed(d, type.value(), w);
        PixelBuffer normals;
        if (Status s = height_to_normal_encoded(heights_.view(), kernel_options(d.info),
                                                type.value(), normals);
            !s)
            return Status::error(s.code(), name(), d.origin, s.cause());
        if (Status s = write_image(output, normals, w); !s) return s;
        return summary(normals.width(), normals.height(), normals.channels(), w.type) +
               alpha_note(d.info);
    }
};

}  // namespace

void add_from_height(Registry& r) {
    auto stage = std::make_shared<FromHeightStage>();
    auto& o = stage->options;
    CLI::App* sub =
        r.app.add_subcommand("from-height", "Convert a height map into a tangent-space normal map");
    sub->add_option("input", stage->input,
                    "Height map (PNG, TIFF, EXR, TGA, JPEG, DDS, ...; '-' for stdin)");
    add_stage_io(sub, *stage, "Normal map to write (.png, .tif, .exr, .tga, ...)");
    add_enum(sub, "--kernel", o.kernel, "Gradient kernel, all in the same slope units");
    auto* strength = sub->add_option("--strength", stage->strength,
                                     "Height range (0..1) divided by the width the texture covers; "
                                     "resolution independent (default " +
                                         std::to_string(kDefaultStrength) + ")")
                         ->check(Range(0.0, kMaxStrength));
    sub->add_option("--texel-strength", stage->texel_strength,
                    "Gain per texel, as other tools define strength (instead of --strength)")
        ->check(Range(0.0, kMaxStrength))
        ->excludes(strength);
    add_enum(sub, "--edge", o.edge, "Samples outside the image");
    add_enum(sub, "--y", o.y, "Green channel: up = OpenGL, down = DirectX");
    add_enum(sub, "--channel", o.channel, "Channel that holds the height");
    sub->add_flag("--invert", o.invert, "Treat values as depths (1 - h)");
    sub->add_flag("--keep-alpha", o.keep_alpha,
                  "Copy the input's alpha to the output's (an input without alpha: RGB out, "
                  "and the summary says so)");
    add_optional_enum(sub, "--depth", stage->depth,
                      "Output samples; default: the input's depth where the format stores it");
    sub->add_option("--nan-as", stage->nan_as,
                    "Replace NaN/Inf heights by this value (default: error)")
        ->check(finite_number());
    sub->add_option("--compression", stage->compression, "PNG zlib level / TIFF zip level (0-9)")
        ->check(Range(0, 9));
    add_enum(sub, "--stream", stage->stream,
             "Stream rows through decode, kernel and encode (memory bounded by the width; PNG "
             "to PNG, from-height alone): auto does so above 64 Mpx or when only the stream "
             "fits --max-memory; the bytes are the same either way");
    sub->callback([stage, &r] { r.stage = std::make_unique<FromHeightStage>(*stage); });
}

}  // namespace cli
}  // namespace bumpkit
