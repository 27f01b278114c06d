// bumpkit's OpenEXR codec (io_exr.hpp).
#include "io_exr.hpp"

#include <Iex.h>
#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfCompression.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>
#include <ImfTileDescription.h>
#include <ImfTiledInputPart.h>
#include <ImfTiledOutputFile.h>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <span>
#include <string_view>
#include <thread>

namespace bumpkit::detail {
namespace {

using codec::Header;
using codec::Sample;

// OpenEXR's worker threads, for an image big enough to gain from them (a
// small file decodes faster than threads start), held for the duration of
// one read or write: the last user stops them again, so no worker outlives
// the I/O that needed it (threads left running at exit are what
// LeakSanitizer's exit-time scan trips over, and a library should not leave
// them behind). Counted, since batch jobs read and write at the same time.
class ExrThreads {
public:
    explicit ExrThreads(std::uint64_t pixels) : used_(pixels >= (std::uint64_t{1} << 16)) {
        if (!used_) return;
        const std::lock_guard lock(mutex());
        if (users()++ == 0)
            Imf::setGlobalThreadCount(
                static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    }
    ~ExrThreads() {
        if (!used_) return;
        const std::lock_guard lock(mutex());
        if (--users() == 0) Imf::setGlobalThreadCount(0);
    }
    ExrThreads(const ExrThreads&) = delete;
    ExrThreads& operator=(const ExrThreads&) = delete;

private:
    static std::mutex& mutex() {
        static std::mutex m;
        return m;
    }
    static int& users() {
        static int n = 0;
        return n;
    }
    bool used_;
};

// The input bytes, for OpenEXR's reader.
class MemoryIStream final : public Imf::IStream {
public:
    MemoryIStream(const std::string& name, const unsigned char* bytes, std::size_t size)
        : Imf::IStream(name.c_str()), bytes_(bytes), size_(size) {}
    bool read(char c[], int n) override {
        if (n < 0 || static_cast<std::uint64_t>(n) > size_ - pos_)
            throw Iex::InputExc("unexpected end of file");
        std::memcpy(c, bytes_ + pos_, static_cast<std::size_t>(n));
        pos_ += static_cast<std::uint64_t>(n);
        return pos_ < size_;
    }
    std::uint64_t tellg() override { return pos_; }
    void seekg(std::uint64_t pos) override {
        if (pos > size_) throw Iex::InputExc("seek past the end of the file");
        pos_ = pos;
    }
    void clear() override {}

private:
    const unsigned char* bytes_;
    std::uint64_t size_, pos_ = 0;
};

// The output bytes, in memory (written to the file atomically by io.cpp).
class MemoryOStream final : public Imf::OStream {
public:
    MemoryOStream(const std::string& name, std::vector<unsigned char>& out)
        : Imf::OStream(name.c_str()), out_(out) {
        out_.clear();
    }
    void write(const char c[], int n) override {
        const auto end = pos_ + static_cast<std::uint64_t>(n);
        if (end > out_.size()) out_.resize(static_cast<std::size_t>(end));
        std::memcpy(out_.data() + pos_, c, static_cast<std::size_t>(n));
        pos_ = end;
    }
    std::uint64_t tellp() override { return pos_; }
    void seekp(std::uint64_t pos) override { pos_ = pos; }

private:
    std::vector<unsigned char>& out_;
    std::uint64_t pos_ = 0;
};

bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               return std::tolower(static_cast<unsigned char>(x)) ==
                      std::tolower(static_cast<unsigned char>(y));
           });
}

// A channel in the order OIIO presents them: by layer (the name up to its
// last '.'), then R, G, B, (Y,) A, ... before other names, then by name;
// a layer with X and Y or Z sorts X, Y, Z right after R, G, B.
struct Channel {
    std::string name, layer, suffix;
    Imf::PixelType type = Imf::HALF;
    int x_sampling = 1, y_sampling = 1;
    int special = 10000;
};

int special_index(std::string_view suffix, bool xyz) {
    static const char* usual[] = {"R",    "Red",  "G",  "Green", "B",     "Blue", "Y",
                                  "real", "imag", "A",  "Alpha", "AR",    "RA",   "AG",
                                  "GA",   "AB",   "BA", "Z",     "Depth", "Zback"};
    static const char* with_xyz[] = {"R",  "Red", "G",    "Green", "B",  "Blue",  "X",
                                     "Y",  "Z",   "real", "imag",  "A",  "Alpha", "AR",
                                     "RA", "AG",  "GA",   "AB",    "BA", "Depth", "Zback"};
    const auto& names =
        xyz ? std::span<const char* const>(with_xyz) : std::span<const char* const>(usual);
    for (std::size_t i = 0; i < names.size(); ++i)
        if (iequals(suffix, names[i])) return static_cast<int>(i);
    return 10000;
}

std::vector<Channel> sorted_channels(const Imf::ChannelList& list) {
    std::vector<Channel> out;
    for (auto it = list.begin(); it != list.end(); ++it) {
        Channel c;
        c.name = it.name();
        const auto dot = c.name.find_last_of('.');
        c.layer = dot == std::string::npos ? std::string() : c.name.substr(0, dot + 1);
        c.suffix = dot == std::string::npos ? c.name : c.name.substr(dot + 1);
        c.type = it.channel().type;
        c.x_sampling = it.channel().xSampling;
        c.y_sampling = it.channel().ySampling;
        out.push_back(std::move(c));
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const Channel& a, const Channel& b) { return a.layer < b.layer; });
    for (auto begin = out.begin(); begin != out.end();) {
        auto end = begin;
        while (end != out.end() && end->layer == begin->layer)
            ++end;
        auto has = [&](std::string_view s) {
            return std::any_of(begin, end, [&](const Channel& c) { return iequals(c.suffix, s); });
        };
        const bool xyz = has("X") && (has("Y") || has("Z"));
        for (auto c = begin; c != end; ++c)
            c->special = special_index(c->suffix, xyz);
        std::sort(begin, end, [](const Channel& a, const Channel& b) {
            if (a.special != b.special) return a.special < b.special;
            return a.suffix < b.suffix;
        });
        begin = end;
    }
    return out;
}

// EXR attribute names OIIO renames on read ("" = not an attribute for it;
// a part's name is both "name" and oiio:subimagename).
std::string oiio_name(const std::string& exr) {
    if (exr == "capDate") return "DateTime";
    if (exr == "comments") return "ImageDescription";
    if (exr == "owner") return "Copyright";
    if (exr == "type") return {};
    return exr;
}

// And back on write ("" = not written: OIIO's own oiio:* settings).
std::string exr_name(const std::string& oiio) {
    if (oiio == "DateTime") return "capDate";
    if (oiio == "ImageDescription") return "comments";
    if (oiio == "Copyright") return "owner";
    if (oiio.rfind("oiio:", 0) == 0) return {};
    return oiio;
}

const char* compression_name(Imf::Compression c) {
    switch (c) {
    case Imf::NO_COMPRESSION: return "none";
    case Imf::RLE_COMPRESSION: return "rle";
    case Imf::ZIPS_COMPRESSION: return "zips";
    case Imf::ZIP_COMPRESSION: return "zip";
    case Imf::PIZ_COMPRESSION: return "piz";
    case Imf::PXR24_COMPRESSION: return "pxr24";
    case Imf::B44_COMPRESSION: return "b44";
    case Imf::B44A_COMPRESSION: return "b44a";
    case Imf::DWAA_COMPRESSION: return "dwaa";
    case Imf::DWAB_COMPRESSION: return "dwab";
    default: return "unknown";
    }
}

class ExrReader final : public codec::Reader {
public:
    ExrReader(const std::string& name, const unsigned char* bytes, std::size_t size)
        : stream_(name, bytes, size), file_(stream_) {
        // One tiled part with MIPMAP_LEVELS: its levels are the "subimages"
        // (codec.hpp). Ripmaps and multi-part files are read part by part,
        // level 0 each.
        const Imf::Header& h = file_.header(0);
        if (file_.parts() == 1 && h.hasTileDescription() &&
            h.tileDescription().mode == Imf::MIPMAP_LEVELS)
            mip_levels_ = Imf::TiledInputPart(file_, 0).numLevels();
    }

    // The header of part `index` (MIP-mapped: of level `index`); false with
    // `error` when bumpkit cannot read it.
    bool load_header(int index, std::string& error) {
        const bool mip = mip_levels_ > 1;
        const Imf::Header& h = file_.header(mip ? 0 : index);
        const Imath::Box2i dw =
            mip ? Imf::TiledInputPart(file_, 0).dataWindowForLevel(index) : h.dataWindow();
        const std::int64_t w = std::int64_t{dw.max.x} - dw.min.x + 1,
                           ht = std::int64_t{dw.max.y} - dw.min.y + 1;
        if (w > (1 << 20) || ht > (1 << 20)) {
            error = "not a readable image: " + std::to_string(w) + "x" + std::to_string(ht) +
                    " is larger than OpenEXR images bumpkit reads (1048576 a side)";
            return false;
        }
        Header out;
        out.format = "openexr";
        out.width = static_cast<int>(std::max<std::int64_t>(w, 0));
        out.height = static_cast<int>(std::max<std::int64_t>(ht, 0));
        out.deep = h.hasType() && Imf::isDeepData(h.type());
        out.tile_width = h.hasTileDescription() ? static_cast<int>(h.tileDescription().xSize) : 0;
        out.mip_levels = std::max(mip_levels_, 1);
        channels_ = sorted_channels(h.channels());
        out.channels = static_cast<int>(channels_.size());
        bool all_half = !channels_.empty();
        for (std::size_t c = 0; c < channels_.size(); ++c) {
            const Channel& ch = channels_[c];
            if (ch.x_sampling != 1 || ch.y_sampling != 1) {
                error = "not a readable image: subsampled channels are not supported (channel \"" +
                        ch.name + "\")";
                return false;
            }
            all_half = all_half && ch.type == Imf::HALF;
            out.channel_names.push_back(ch.name);
            if (out.alpha_channel < 0 && (iequals(ch.suffix, "A") || iequals(ch.suffix, "Alpha")))
                out.alpha_channel = static_cast<int>(c);
        }
        out.sample = all_half ? Sample::f16 : Sample::f32;
        bool colour_space = false;
        for (auto it = h.begin(); it != h.end(); ++it) {
            const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute());
            if (s == nullptr || s->value().empty()) continue;  // OIIO skips empty ones
            const std::string name = oiio_name(it.name());
            if (name.empty()) continue;
            colour_space = colour_space || name == "oiio:ColorSpace";
            out.attributes.emplace_back(name, s->value());
            if (name == "name") out.attributes.emplace_back("oiio:subimagename", s->value());
        }
        out.attributes.emplace_back("compression", compression_name(h.compression()));
        if (!colour_space) out.attributes.emplace_back("oiio:ColorSpace", "Linear");
        header_ = std::move(out);
        part_ = mip ? 0 : index;
        level_ = mip ? index : 0;
        return true;
    }

    const Header& header() const override { return header_; }

    bool seek_subimage(int index, std::string& error) override {
        if (index < 0 || index >= (mip_levels_ > 1 ? mip_levels_ : file_.parts())) return false;
        try {
            return load_header(index, error);
        } catch (const std::exception& e) {
            error = codec::one_line(e.what());
            return false;
        }
    }

    bool read_pixels(float* data, std::string& error) override {
        try {
            const bool mip = mip_levels_ > 1;
            const Imath::Box2i dw = mip ? Imf::TiledInputPart(file_, 0).dataWindowForLevel(level_)
                                        : file_.header(part_).dataWindow();
            const auto n = static_cast<std::size_t>(header_.channels);
            const std::size_t xs = n * sizeof(float),
                              ys = xs * static_cast<std::size_t>(header_.width);
            const auto pixels =
                static_cast<std::size_t>(header_.width) * static_cast<std::size_t>(header_.height);
            const ExrThreads threads(pixels);
            Imf::FrameBuffer fb;
            // Unsigned channels are read as they are and scaled to 0..1 below
            // (as OIIO converts them); the others straight into the floats.
            std::vector<std::vector<std::uint32_t>> uints;
            std::vector<std::size_t> uint_channel;
            for (std::size_t c = 0; c < n; ++c) {
                const Channel& ch = channels_[c];
                if (ch.type == Imf::UINT) {
                    uints.emplace_back(pixels);
                    uint_channel.push_back(c);
                    fb.insert(ch.name,
                              Imf::Slice::Make(
                                  Imf::UINT, uints.back().data(), dw, sizeof(std::uint32_t),
                                  sizeof(std::uint32_t) * static_cast<std::size_t>(header_.width)));
                } else {
                    fb.insert(ch.name, Imf::Slice::Make(Imf::FLOAT, data + c, dw, xs, ys));
                }
            }
            if (mip) {
                Imf::TiledInputPart part(file_, 0);
                part.setFrameBuffer(fb);
                part.readTiles(0, part.numXTiles(level_) - 1, 0, part.numYTiles(level_) - 1,
                               level_);
            } else {
                Imf::InputPart part(file_, part_);
                part.setFrameBuffer(fb);
                part.readPixels(dw.min.y, dw.max.y);
            }
            for (std::size_t k = 0; k < uints.size(); ++k)
                for (std::size_t i = 0; i < pixels; ++i)
                    data[i * n + uint_channel[k]] =
                        static_cast<float>(static_cast<double>(uints[k][i]) / 4294967295.0);
            return true;
        } catch (const std::bad_alloc&) {
            throw;
        } catch (const std::exception& e) {
            error = codec::one_line(e.what());
            return false;
        }
    }

private:
    MemoryIStream stream_;
    Imf::MultiPartInputFile file_;
    std::vector<Channel> channels_;
    Header header_;
    int part_ = 0, level_ = 0, mip_levels_ = 1;
};

std::vector<std::string> channel_names(const codec::EncodeRequest& r, int channels) {
    if (!r.channel_names.empty()) return r.channel_names;
    // OIIO's default names.
    if (channels == 1) return {"Y"};
    std::vector<std::string> names;
    static const char* rgba[] = {"R", "G", "B", "A"};
    for (int c = 0; c < channels; ++c)
        names.push_back(c < 4 ? rgba[c] : "channel" + std::to_string(c));
    return names;
}

}  // namespace

std::unique_ptr<codec::Reader> open_exr(const std::string& name, const unsigned char* bytes,
                                        std::size_t size, std::string& error) {
    try {
        auto reader = std::make_unique<ExrReader>(name, bytes, size);
        if (!reader->load_header(0, error)) return nullptr;
        return reader;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        error = "not a readable image: " + codec::one_line(e.what());
        return nullptr;
    }
}

bool encode_exr(const codec::EncodeRequest& r, std::vector<unsigned char>& out,
                std::string& error) {
    try {
        const Imf::PixelType stored = r.stored == Sample::f32 ? Imf::FLOAT : Imf::HALF;
        std::vector<Imf::Header> headers;
        std::vector<Imf::FrameBuffer> buffers;
        std::vector<std::vector<Imath::half>> half_copies;
        std::uint64_t pixels = 0;
        const bool mip = r.mip_levels && r.images.size() > 1;
        if (mip) {
            // OpenEXR's MIP-mapped files hold every level down to 1x1 (floor
            // sizes: ROUND_DOWN), each written whole.
            const int w = r.images[0].width, h = r.images[0].height;
            int count = 1;
            for (int m = std::max(w, h); m > 1; m /= 2)
                ++count;
            if (static_cast<int>(r.images.size()) != count) {
                error = "an OpenEXR MIP-mapped file holds the full chain (" +
                        std::to_string(count) + " levels), not " + std::to_string(r.images.size());
                return false;
            }
            for (std::size_t i = 0; i < r.images.size(); ++i)
                if (r.images[i].width != std::max(1, w >> i) ||
                    r.images[i].height != std::max(1, h >> i) ||
                    r.images[i].channels != r.images[0].channels) {
                    error = "MIP level " + std::to_string(i) + " does not have the level's size";
                    return false;
                }
        }
        for (std::size_t i = 0; i < r.images.size(); ++i) {
            const codec::Plane& px = r.images[i];
            if (px.sample != Sample::f32) {
                error = "OpenEXR stores half or float samples";
                return false;
            }
            pixels += static_cast<std::uint64_t>(px.width) * static_cast<std::uint64_t>(px.height);
            // Parts share their display window (OpenEXR requires it): level 0's.
            const Imath::Box2i display({0, 0}, {r.images[0].width - 1, r.images[0].height - 1});
            const Imath::Box2i data({0, 0}, {px.width - 1, px.height - 1});
            Imf::Header h(display, data);
            h.compression() = Imf::ZIP_COMPRESSION;
            if (mip) {
                h.setType(Imf::TILEDIMAGE);
                h.setTileDescription(Imf::TileDescription(64, 64, Imf::MIPMAP_LEVELS));
            } else {
                h.setType(Imf::SCANLINEIMAGE);
            }
            if (r.images.size() > 1 && !mip) h.setName("level" + std::to_string(i));
            for (const auto& [name, value] : r.metadata)
                if (const std::string n = exr_name(name); !n.empty())
                    h.insert(n, Imf::StringAttribute(value));
            const auto names = channel_names(r, px.channels);
            if (static_cast<int>(names.size()) != px.channels) {
                error = "channel names do not match the image's channels";
                return false;
            }
            // OpenEXR writes half channels only from half slices: the floats
            // are rounded here (as OIIO did), into one interleaved copy.
            Imf::FrameBuffer fb;
            const char* base = static_cast<const char*>(px.data);
            std::size_t xs = sizeof(float) * static_cast<std::size_t>(px.channels),
                        ys = px.row_bytes;
            if (stored == Imf::HALF) {
                const std::size_t row =
                    static_cast<std::size_t>(px.width) * static_cast<std::size_t>(px.channels);
                auto& halves = half_copies.emplace_back(row * static_cast<std::size_t>(px.height));
                for (int y = 0; y < px.height; ++y) {
                    const auto* src = reinterpret_cast<const float*>(
                        base + static_cast<std::size_t>(y) * px.row_bytes);
                    for (std::size_t k = 0; k < row; ++k)
                        halves[static_cast<std::size_t>(y) * row + k] = Imath::half(src[k]);
                }
                base = reinterpret_cast<const char*>(halves.data());
                xs = sizeof(Imath::half) * static_cast<std::size_t>(px.channels);
                ys = sizeof(Imath::half) * row;
            }
            for (int c = 0; c < px.channels; ++c) {
                const std::size_t offset =
                    static_cast<std::size_t>(c) *
                    (stored == Imf::HALF ? sizeof(Imath::half) : sizeof(float));
                h.channels().insert(names[static_cast<std::size_t>(c)], Imf::Channel(stored));
                fb.insert(names[static_cast<std::size_t>(c)],
                          Imf::Slice(stored, const_cast<char*>(base + offset), xs, ys));
            }
            headers.push_back(std::move(h));
            buffers.push_back(std::move(fb));
        }
        const ExrThreads threads(pixels);
        MemoryOStream stream(r.name, out);
        if (mip) {
            // One header (level 0's), one frame buffer per level.
            Imf::TiledOutputFile file(stream, headers[0]);
            for (int l = 0; l < file.numLevels(); ++l) {
                file.setFrameBuffer(buffers[static_cast<std::size_t>(l)]);
                file.writeTiles(0, file.numXTiles(l) - 1, 0, file.numYTiles(l) - 1, l);
            }
        } else if (headers.size() == 1) {
            Imf::OutputFile file(stream, headers[0]);
            file.setFrameBuffer(buffers[0]);
            file.writePixels(r.images[0].height);
        } else {
            Imf::MultiPartOutputFile file(stream, headers.data(), static_cast<int>(headers.size()));
            for (std::size_t i = 0; i < headers.size(); ++i) {
                Imf::OutputPart part(file, static_cast<int>(i));
                part.setFrameBuffer(buffers[i]);
                part.writePixels(r.images[i].height);
            }
        }
        return true;
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        error = codec::one_line(e.what());
        return false;
    }
}

}  // namespace bumpkit::detail
