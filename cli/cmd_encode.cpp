// bumpkit encode IN -o OUT.dds|OUT.ktx2: a GPU texture file (texture.hpp)
// with a full MIP chain from mip.hpp (renormalized averages), block-
// compressed (bcn.hpp: bc5, bc3n, bc1, bc4; astc.hpp: astc4x4, astc5x5,
// astc6x6, KTX2 only) or uncompressed. A chainable
// stage (last): `from-height h.png then encode -o n.dds --format bc5`.
#include <filesystem>

#include "stage.hpp"

namespace bumpkit::cli {
namespace {

bool one_channel(TextureFormat f) {
    return f == TextureFormat::bc4 || f == TextureFormat::r8 || f == TextureFormat::r16;
}

class EncodeStage final : public Stage {
public:
    TextureOptions texture;
    MipOptions mip;
    NormalDecodeOptions decode;
    std::vector<Image> levels;    // stored samples in [0, 1], level 0 first
    bool chain_from_mip = false;  // the levels came from a preceding mip stage

    const char* name() const override { return "encode"; }
    Status load(StageData& d) override { return load_with_estimate(*this, d, 2.0); }

    std::string settings() const override {
        std::string s = "format=" + std::string(to_string(texture.format));
        if (is_block_compressed(texture.format))
            s += " quality=" + std::string(to_string(texture.quality));
        if (texture.normal_aware) s += " normal-aware=1";
        s += " levels=" + std::to_string(levels.size());
        s += chain_from_mip ? std::string(" mips=from-mip-stage")
                            : " mip-filter=" + std::string(to_string(mip.filter));
        if (texture.legacy_dds) s += " legacy-dds=1";
        if (texture.supercompression != Supercompression::none)
            s += " supercompression=zstd level=" + std::to_string(texture.zstd_level);
        return s;
    }

    Status check_options() const {
        const TextureContainer c = texture_container(output);
        if (output == "-")
            return Status::error(ErrorCode::usage, name(), "-",
                                 "a texture cannot go to standard output");
        if (c == TextureContainer::none)
            return Status::error(ErrorCode::usage, name(), output,
                                 "encode writes .dds or .ktx2 files");
        if (texture.normal_aware && texture.format != TextureFormat::bc5 &&
            texture.format != TextureFormat::bc3n)
            return Status::error(ErrorCode::usage, name(), "",
                                 is_astc(texture.format)
                                     ? "--normal-aware is for bc5 and bc3n (ASTC formats always "
                                       "weigh the rebuilt normal's angle)"
                                     : "--normal-aware needs --format bc5 or bc3n");
        if (c == TextureContainer::dds && is_astc(texture.format))
            return Status::error(ErrorCode::usage, name(), output,
                                 std::string(to_string(texture.format)) +
                                     " needs a .ktx2 output (DDS has no ASTC format)");
        if (c == TextureContainer::dds && texture.supercompression != Supercompression::none)
            return Status::error(ErrorCode::usage, name(), output,
                                 "--supercompression zstd needs a .ktx2 output");
        if (c == TextureContainer::ktx2 && texture.legacy_dds)
            return Status::error(ErrorCode::usage, name(), output,
                                 "--legacy-dds needs a .dds output");
        if (texture.legacy_dds && !is_block_compressed(texture.format) &&
            texture.format != TextureFormat::rgba8)
            return Status::error(ErrorCode::usage, name(), output,
                                 std::string(to_string(texture.format)) +
                                     " has no legacy DDS header (drop --legacy-dds)");
        return {};
    }

    Status run(StageData& d) override {
        if (Status s = check_options(); !s) return s;
        levels.clear();
        if (one_channel(texture.format)) {
            // A data channel (heights) as it is: the first channel of the samples.
            if (!d.is<Samples>())
                return Status::error(ErrorCode::usage, name(), d.origin,
                                     std::string("--format ") +
                                         std::string(to_string(texture.format)) +
                                         " stores a file's first channel, not " + kind_name(d));
            // Its MIP chain is linear: heights are averaged, not renormalized.
            const Image& im = d.get<Samples>().image;
            Image one(im.width(), im.height(), 1);
            for (int y = 0; y < im.height(); ++y)
                for (int x = 0; x < im.width(); ++x)
                    one.at(x, y, 0) = im.at(x, y, 0);
            MipOptions o = mip;
            o.exec = common.exec;
            if (Status s = mip_chain_linear(one.view(), o, levels); !s)
                return Status::error(s.code(), name(), d.origin, s.cause());
            return {};
        }
        if (Status s = to_normals(d, decode, common.exec, name()); !s) return s;
        // After a `mip` stage its levels are stored (its filter, edge and
        // count); otherwise encode makes the chain with its own options.
        std::shared_ptr<const MipChain> chain = d.get<Normals>().mips;
        chain_from_mip = chain != nullptr;
        if (!chain) {
            MipOptions o = mip;
            o.exec = common.exec;
            auto made = std::make_shared<MipChain>();
            if (Status s = mip_chain(d.get<Normals>().image.view(), o, *made); !s)
                return Status::error(s.code(), name(), d.origin, s.cause());
            chain = std::move(made);
        }
        for (const MipLevel& l : chain->levels)
            levels.push_back(stored_samples(
                encode_normals(l.normals.view(), PixelType::u16, d.get<Normals>().y, common.exec)));
        return {};
    }

    Result<std::string> write(const StageData& d) override {
        if (Status s = check_options(); !s) return s;
        std::vector<ConstImageView> views;
        for (const Image& l : levels)
            views.push_back(l.view());
        TextureOptions t = texture;
        t.exec = common.exec;
        Texture tex;
        if (Status s = make_texture(views, t, tex); !s)
            return Status::error(s.code(), name(), output, s.cause());
        const WriteOptions w = stage_write_options(*this, d, PixelType::u8);
        tex.metadata = w.metadata;
        if (Status s = write_texture(output, tex, t, w.protected_paths); !s) return s;
        const TextureLevel& top = tex.levels.front();
        return "bumpkit: encode: wrote " + std::to_string(tex.levels.size()) + " levels of " +
               std::to_string(top.width) + "x" + std::to_string(top.height) + " to " + output +
               " (" + settings() + ")";
    }
};

}  // namespace

void add_encode(Registry& r) {
    auto stage = std::make_shared<EncodeStage>();
    CLI::App* sub = r.app.add_subcommand(
        "encode",
        "GPU texture (.dds, .ktx2) with a full MIP chain: BC5, BC3n (DXT5nm), BC1, BC4, ASTC "
        "4x4/5x5/6x6 (.ktx2) or uncompressed");
    sub->add_option("input", stage->input,
                    "Normal map, or a height map for bc4/r8/r16 ('-' for stdin)");
    // add_stage_io without its --format (of standard output, which a
    // texture never goes to): here --format is the texture's.
    sub->add_option("-o,--output", stage->output, "Texture file: .dds or .ktx2");
    sub->add_flag("--if-changed", stage->if_changed,
                  "Skip the run when the output already holds the key of these inputs, options "
                  "and build (content hashes; what batch and --emit-ninja edges use)");
    add_common_options(sub, stage->common);
    add_enum(sub, "--format", stage->texture.format,
             "Stored format (bc5: X and Y; bc3n: X in alpha, Y in green; astc4x4/astc5x5/astc6x6: "
             "X in luminance, Y in alpha, .ktx2 only; bc4/r8/r16: the first channel)");
    add_enum(sub, "--quality", stage->texture.quality,
             "Block-compression search: fast, default (within 5% of the optimum), best (within "
             "1%); ASTC: astcenc's fast, medium and thorough presets");
    sub->add_flag("--normal-aware", stage->texture.normal_aware,
                  "bc5/bc3n: choose X and Y together for the rebuilt normal's angle");
    sub->add_flag("--legacy-dds", stage->texture.legacy_dds,
                  "DDS: FourCC header (DXT1, DXT5, ATI1, ATI2) instead of DX10, for older engines");
    add_enum(sub, "--supercompression", stage->texture.supercompression,
             "KTX2: Zstandard supercompression of every level");
    sub->add_option("--zstd-level", stage->texture.zstd_level, "Zstandard level (default 19)")
        ->check(Range(1, 22));
    sub->add_option("--levels", stage->mip.levels,
                    "Levels to store, the input included (default 0: the full chain to 1x1)")
        ->check(Range(0, 32));
    add_enum(sub, "--mip-filter", stage->mip.filter, "Downsampling filter of the chain");
    add_enum(sub, "--edge", stage->mip.edge, "Samples outside the image (Kaiser, odd sizes)");
    add_enum(sub, "--y", stage->decode.y, "Green convention of the input normal map");
    sub->add_flag("--reconstruct-z", stage->decode.reconstruct_z,
                  "Input has X and Y only: z = sqrt(1 - x^2 - y^2)");
    sub->callback([stage, &r] { r.stage = std::make_unique<EncodeStage>(*stage); });
}

}  // namespace bumpkit::cli
