// The OpenImageIO module (bumpkit_oiio.so): decodes and encodes the formats
// bumpkit has no codec of its own for, through OpenImageIO. libbumpkit
// loads it with dlopen on first need (io.cpp), so a run that touches no such
// file never loads OIIO and its ~260 shared libraries. Self-contained: it
// uses no symbol of libbumpkit, only codec.hpp's plain types. The core has
// already read, sniffed and checked the bytes (format_guard) and checks the
// header against the limits; this file only drives OIIO.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <string>
#include <vector>

#include "codec.hpp"

namespace bumpkit::codec {
namespace {

using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

Sample sample_of(TypeDesc t) {
    switch (t.basetype) {
    case TypeDesc::UINT8:
    case TypeDesc::INT8: return Sample::u8;
    case TypeDesc::UINT16:
    case TypeDesc::INT16: return Sample::u16;
    case TypeDesc::HALF: return Sample::f16;
    case TypeDesc::FLOAT: return Sample::f32;
    case TypeDesc::DOUBLE: return Sample::f64;
    default: return Sample::other;
    }
}

TypeDesc type_desc(Sample s) {
    switch (s) {
    case Sample::u8: return TypeDesc::UINT8;
    case Sample::u16: return TypeDesc::UINT16;
    case Sample::f16: return TypeDesc::HALF;
    default: return TypeDesc::FLOAT;
    }
}

class OiioReader final : public Reader {
public:
    OiioReader(const unsigned char* bytes, std::size_t size) : proxy_(bytes, size) {}

    // Only the plugin of the recognised format: OIIO's own fallback would
    // hand an unrecognised file to every plugin it has (GDAL, FFmpeg, DICOM,
    // ...), each a parser exposed to untrusted bytes. OIIO 2.4 needs the
    // proxy set on the reader before open (passing it to ImageInput::open is
    // not enough for PNG). Every plugin bumpkit uses reads through an IOProxy
    // in OIIO 2.4 (png, openexr, tiff, jpeg, bmp, dds, hdr, pnm, targa); one
    // that did not would be refused here rather than handed the file by name.
    bool open(const std::string& format, const std::string& name, std::string& error) {
        ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);  // never premultiply on read
        in_ = ImageInput::create(format, false, &config, &proxy_);
        if (!in_) {
            error = "not a readable image: " + one_line(OIIO::geterror());
            return false;
        }
        if (!in_->supports("ioproxy")) {
            error = "not a readable image: this decoder cannot read from memory";
            return false;
        }
        ImageSpec spec;
        if (!(in_->set_ioproxy(&proxy_) && in_->open(name, spec, config))) {
            error = "not a readable image: " + one_line(in_->geterror());
            return false;
        }
        // One image with MIP levels (a MIP-mapped TIFF): the levels are the
        // "subimages" (codec.hpp).
        while (in_->seek_subimage(0, mip_levels_))
            ++mip_levels_;
        (void)in_->geterror();  // the failed seek's message
        if (!in_->seek_subimage(0, 0)) {
            error = "not a readable image: " + one_line(in_->geterror());
            return false;
        }
        if (mip_levels_ > 1 && in_->seek_subimage(1, 0)) mip_levels_ = 1;  // several subimages
        (void)in_->geterror();
        if (!in_->seek_subimage(0, 0)) {
            error = "not a readable image: " + one_line(in_->geterror());
            return false;
        }
        fill_header();
        return true;
    }

    const Header& header() const override { return header_; }

    bool seek_subimage(int index, std::string& error) override {
        const bool mip = mip_levels_ > 1;
        if (mip && index >= mip_levels_) return false;
        if (!(mip ? in_->seek_subimage(0, index) : in_->seek_subimage(index, 0))) {
            error = one_line(in_->geterror());
            return false;
        }
        subimage_ = mip ? 0 : index;
        miplevel_ = mip ? index : 0;
        fill_header();
        return true;
    }

    // Reads every pixel as float. OIIO 2.4 can report success while
    // recording an error (a truncated TIFF strip), so an error message also
    // fails the read. TIFF is read one scanline at a time: its whole-image
    // path decodes strips without checking zlib errors (a corrupt deflate
    // stream read as zeros, with no error at all), while libtiff's scanline
    // path reports them. That path returns zeros for 64-bit float samples,
    // though (OIIO 2.4), so a double TIFF is read once whole, for the
    // values, and once by scanlines, to check it. Tiled TIFFs have no
    // scanlines: they are read tile by tile.
    bool read_pixels(float* data, std::string& error) override {
        const bool ok = read_all(data);
        if (!ok) error = one_line(in_->geterror());
        return ok;
    }

private:
    bool read_all(float* data) {
        const int channels = header_.channels, width = header_.width, height = header_.height;
        if (header_.format != "tiff")
            return in_->read_image(subimage_, miplevel_, 0, channels, TypeDesc::FLOAT, data) &&
                   !in_->has_error() && in_->geterror(false).empty();
        const ImageSpec& spec = in_->spec();
        const auto row = static_cast<std::size_t>(width) * static_cast<std::size_t>(channels);
        // 64-bit samples (in strips; tiled ones are refused by the core): the
        // values from the whole-image read, then the checking pass into a
        // scratch buffer.
        const bool values_whole = spec.format.basetype == TypeDesc::DOUBLE;
        if (values_whole &&
            !in_->read_image(subimage_, miplevel_, 0, channels, TypeDesc::FLOAT, data))
            return false;
        bool ok = true;
        if (spec.tile_width > 0) {
            // Tiled: one tile at a time (libtiff's tile path checks the data
            // too; there are no scanlines to read), copied without the edge
            // padding.
            const int tw = spec.tile_width, th = std::max(spec.tile_height, 1);
            std::vector<float> tile(static_cast<std::size_t>(tw) * static_cast<std::size_t>(th) *
                                    static_cast<std::size_t>(channels));
            for (int ty = 0; ok && ty < height; ty += th)
                for (int tx = 0; ok && tx < width; tx += tw) {
                    ok = in_->read_tile(tx + spec.x, ty + spec.y, spec.z, TypeDesc::FLOAT,
                                        tile.data());
                    const int w = std::min(tw, width - tx), h = std::min(th, height - ty);
                    for (int y = 0; ok && !values_whole && y < h; ++y)
                        std::copy_n(tile.data() + static_cast<std::size_t>(y) *
                                                      static_cast<std::size_t>(tw * channels),
                                    static_cast<std::size_t>(w * channels),
                                    data + static_cast<std::size_t>(ty + y) * row +
                                        static_cast<std::size_t>(tx * channels));
                }
        } else {
            std::vector<float> scratch(values_whole ? row : 0);
            for (int y = 0; ok && y < height; ++y)
                ok = in_->read_scanline(
                    y + spec.y, 0, TypeDesc::FLOAT,
                    values_whole ? scratch.data() : data + static_cast<std::size_t>(y) * row);
        }
        return ok && !in_->has_error() && in_->geterror(false).empty();
    }

    void fill_header() {
        const ImageSpec& spec = in_->spec();
        header_ = {};
        header_.format = in_->format_name();
        header_.width = spec.width;
        header_.height = spec.height;
        header_.depth = spec.depth;
        header_.channels = spec.nchannels;
        header_.alpha_channel = spec.alpha_channel;
        header_.sample = sample_of(spec.format);
        header_.deep = spec.deep;
        header_.tile_width = spec.tile_width;
        header_.mip_levels = mip_levels_;
        for (int c = 0; c < spec.nchannels; ++c)
            header_.channel_names.push_back(c < static_cast<int>(spec.channelnames.size())
                                                ? spec.channelnames[static_cast<std::size_t>(c)]
                                                : std::string());
        for (const auto& p : spec.extra_attribs)
            if (p.type() == TypeDesc::STRING)
                header_.attributes.emplace_back(p.name().string(), p.get_string());
    }

    // Destroyed in reverse: the decoder before the proxy.
    OIIO::Filesystem::IOMemReader proxy_;
    ImageInput::unique_ptr in_;
    Header header_;
    int subimage_ = 0, miplevel_ = 0, mip_levels_ = 1;
};

void set_compression(ImageSpec& spec, const std::string& ext, int level) {
    if (level < 0) return;
    if (ext == ".png") spec.attribute("png:compressionLevel", std::min(level, 9));
    if (ext == ".tif" || ext == ".tiff")
        spec.attribute("compression", "zip:" + std::to_string(std::clamp(level, 1, 9)));
}

ImageSpec make_spec(const Plane& px, const EncodeRequest& r, const std::string& ext) {
    ImageSpec spec(px.width, px.height, px.channels, type_desc(r.stored));
    if (!r.channel_names.empty()) spec.channelnames = r.channel_names;
    spec.alpha_channel = px.channels == 4 ? 3 : (px.channels == 2 ? 1 : -1);
    spec.attribute("oiio:UnassociatedAlpha", 1);  // never un-premultiply on write
    set_compression(spec, ext, r.compression);
    for (const auto& [name, value] : r.metadata)
        spec.attribute(name, value);
    return spec;
}

TypeDesc buffer_type(const Plane& px) {
    switch (px.sample) {
    case Sample::u8: return TypeDesc::UINT8;
    case Sample::u16: return TypeDesc::UINT16;
    default: return TypeDesc::FLOAT;
    }
}

// Writes every subimage through `out` (opened on `name`). Parts share their
// display window (OpenEXR requires it): level 0's size.
bool write_subimages(ImageOutput& out, const EncodeRequest& r, const std::string& ext) {
    // MIP levels in TIFF (OIIO 2.4's TIFF writer has no AppendMIPLevel): one
    // tiled page per level marked as a texture, as maketx writes them, which
    // OIIO reads as the MIP levels of one image.
    const bool mip = r.mip_levels && r.images.size() > 1;
    if (mip && ext != ".tif" && ext != ".tiff") {
        out.errorfmt("this format cannot store MIP levels through OpenImageIO");
        return false;
    }
    std::vector<ImageSpec> specs;
    for (std::size_t i = 0; i < r.images.size(); ++i) {
        specs.push_back(make_spec(r.images[i], r, ext));
        if (mip) {
            specs.back().tile_width = specs.back().tile_height = 64;
            specs.back().attribute("textureformat", "Plain Texture");
            continue;
        }
        if (r.images.size() == 1) continue;
        specs.back().attribute("oiio:subimagename", "level" + std::to_string(i));
        specs.back().full_width = r.images[0].width;
        specs.back().full_height = r.images[0].height;
    }
    const int n = static_cast<int>(specs.size());
    if (!(n > 1 ? out.open(r.name, n, specs.data()) : out.open(r.name, specs[0]))) return false;
    bool wrote = true;
    for (int i = 0; wrote && i < n; ++i) {
        if (i > 0)
            wrote =
                out.open(r.name, specs[static_cast<std::size_t>(i)], ImageOutput::AppendSubimage);
        const Plane& px = r.images[static_cast<std::size_t>(i)];
        wrote = wrote && out.write_image(buffer_type(px), px.data, OIIO::AutoStride,
                                         static_cast<OIIO::stride_t>(px.row_bytes));
    }
    const bool closed = out.close();
    return wrote && closed;
}

class OiioModule final : public CodecModule {
public:
    std::unique_ptr<Reader> open(const std::string& format, const std::string& name,
                                 const unsigned char* bytes, std::size_t size,
                                 std::string& error) override {
        auto reader = std::make_unique<OiioReader>(bytes, size);
        if (!reader->open(format, name, error)) return nullptr;
        return reader;
    }

    bool encode(const EncodeRequest& r, std::vector<unsigned char>* memory,
                std::string& error) override {
        auto out = ImageOutput::create(r.name);
        if (!out) {
            error = "no writer for this format: " + one_line(OIIO::geterror());
            return false;
        }
        const std::string ext = lower_extension(r.name);
        std::unique_ptr<OIIO::Filesystem::IOVecOutput> proxy;
        if (memory != nullptr) {
            proxy = std::make_unique<OIIO::Filesystem::IOVecOutput>(*memory);
            if (!out->set_ioproxy(proxy.get())) {
                error = "this format cannot be encoded in memory";
                return false;
            }
        }
        if (!write_subimages(*out, r, ext)) {
            error = (memory != nullptr ? "" : "encoding failed: ") + one_line(out->geterror());
            return false;
        }
        return true;
    }

    std::string version() const override {
        return std::string("OpenImageIO ") + OIIO_VERSION_STRING;
    }
};

}  // namespace
}  // namespace bumpkit::codec

extern "C" __attribute__((visibility("default"))) bumpkit::codec::CodecModule* bumpkit_oiio_module(
    int interface_version) {
    if (interface_version != bumpkit::codec::kInterfaceVersion) return nullptr;
    // No pool of OIIO worker threads: bumpkit runs its own threads around
    // each decode, and a pool would outlive every call (to the exit, where
    // LeakSanitizer's scan trips over it).
    static const bool single = OIIO::attribute("threads", 1);
    (void)single;
    static bumpkit::codec::OiioModule module;
    return &module;
}
