// Tier 1: from-height over streamed rows (src/height_stream.hpp) gives the
// bytes of the whole-image path for every option, in memory bounded by the
// width, and passes on every error of its source and sink.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bumpkit/bumpkit.hpp"
#include "contract.hpp"
#include "height_stream.hpp"
#include "height_stream_png.hpp"
#include "run.hpp"

using namespace bumpkit;
using detail::RowSink;
using detail::RowSource;
using detail::StreamStats;

namespace {

// An image's rows in order; fails at row `fail_at` when set.
class MemorySource final : public RowSource {
public:
    explicit MemorySource(const Image& image) : image_(image) {}
    int width() const override { return image_.width(); }
    int height() const override { return image_.height(); }
    int channels() const override { return image_.channels(); }
    Status read_rows(int count, float* dst) override {
        if (count <= 0 || next_ + count > image_.height())
            return Status::error(ErrorCode::internal, "read", "memory", "rows past the end");
        if (fail_at >= 0 && next_ + count > fail_at)
            return Status::error(ErrorCode::input, "read", "memory.png", "truncated at a row");
        const std::size_t n = static_cast<std::size_t>(count) *
                              static_cast<std::size_t>(image_.width() * image_.channels());
        std::memcpy(dst, image_.view().row(next_), n * sizeof(float));
        next_ += count;
        return {};
    }
    Status restart() override {
        next_ = 0;
        ++restarts;
        return {};
    }
    int fail_at = -1;
    int restarts = 0;

private:
    const Image& image_;
    int next_ = 0;
};

// Rows made on the fly (no storage): a smooth pattern any height tall.
class PatternSource final : public RowSource {
public:
    PatternSource(int w, int h) : w_(w), h_(h) {}
    int width() const override { return w_; }
    int height() const override { return h_; }
    int channels() const override { return 1; }
    Status read_rows(int count, float* dst) override {
        for (int y = next_; y < next_ + count; ++y)
            for (int x = 0; x < w_; ++x)
                *dst++ = 0.5f + 0.25f * std::sin(0.05f * static_cast<float>(x)) *
                                    std::cos(0.03f * static_cast<float>(y));
        next_ += count;
        return {};
    }
    Status restart() override {
        next_ = 0;
        return {};
    }

private:
    int w_, h_, next_ = 0;
};

class MemorySink final : public RowSink {
public:
    explicit MemorySink(std::size_t row_bytes) : row_bytes_(row_bytes) {}
    Status write_rows(int count, const void* rows) override {
        if (fail_after >= 0 && rows_ + count > fail_after)
            return Status::error(ErrorCode::output, "write", "out.png", "No space left on device");
        const auto* p = static_cast<const unsigned char*>(rows);
        bytes.insert(bytes.end(), p, p + static_cast<std::size_t>(count) * row_bytes_);
        rows_ += count;
        return {};
    }
    std::vector<unsigned char> bytes;
    int fail_after = -1;
    int rows() const { return rows_; }

private:
    std::size_t row_bytes_;
    int rows_ = 0;
};

Image noise(int w, int h, int c, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image img(w, h, c);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < c; ++k)
                img.at(x, y, k) = u(rng);
    return img;
}

std::size_t sample_bytes(PixelType t) {
    return t == PixelType::u8 ? 1 : t == PixelType::u16 ? 2 : 4;
}

struct Outcome {
    Status status;
    std::vector<unsigned char> bytes;
};

Outcome whole(const Image& in, const HeightToNormalOptions& o, PixelType t) {
    PixelBuffer b;
    Outcome r{height_to_normal_encoded(in.view(), o, t, b), {}};
    if (r.status.ok()) {
        const auto* p = reinterpret_cast<const unsigned char*>(b.bytes());
        r.bytes.assign(p, p + b.size_bytes());
    }
    return r;
}

Outcome streamed(const Image& in, const HeightToNormalOptions& o, PixelType t, int band,
                 StreamStats* stats = nullptr) {
    MemorySource src(in);
    MemorySink sink(static_cast<std::size_t>(in.width()) *
                    static_cast<std::size_t>(o.keep_alpha ? 4 : 3) * sample_bytes(t));
    Outcome r{detail::height_to_normal_stream(src, o, t, sink, stats, band), {}};
    r.bytes = std::move(sink.bytes);
    return r;
}

std::string label(const HeightToNormalOptions& o, PixelType t, int w, int h, int band) {
    return describe(o) + " type=" + std::string(to_string(t)) + " " + std::to_string(w) + "x" +
           std::to_string(h) + " band=" + std::to_string(band) +
           " threads=" + std::to_string(o.exec.threads);
}

void expect_same(const Image& in, const HeightToNormalOptions& o, PixelType t, int band) {
    const Outcome a = whole(in, o, t);
    const Outcome b = streamed(in, o, t, band);
    const std::string what = label(o, t, in.width(), in.height(), band);
    ASSERT_EQ(a.status.ok(), b.status.ok())
        << what << ": " << a.status.message() << " vs " << b.status.message();
    if (!a.status.ok()) {
        EXPECT_EQ(a.status.message(), b.status.message()) << what;
        EXPECT_EQ(a.status.code(), b.status.code()) << what;
        return;
    }
    ASSERT_EQ(a.bytes.size(), b.bytes.size()) << what;
    EXPECT_TRUE(a.bytes == b.bytes) << what;
}

std::vector<GradientKernel> kernels() {
    std::vector<GradientKernel> k;
    for (const auto& e : EnumNames<GradientKernel>::table)
        k.push_back(e.first);
    return k;
}

// The three modes, then per-axis pairs (issue 17, item 10: the stream's
// two-pass start follows the y mode).
std::vector<EdgeModes> edges() {
    return {EdgeMode::wrap,
            EdgeMode::clamp,
            EdgeMode::mirror,
            {EdgeMode::wrap, EdgeMode::clamp},
            {EdgeMode::clamp, EdgeMode::wrap},
            {EdgeMode::mirror, EdgeMode::wrap}};
}

}  // namespace

// Every kernel and edge mode on odd sizes, sizes below the radius, and bands
// of 1, 2, 5 rows and the default (the whole image in one band here), on 1,
// 2 and 3 threads.
TEST(HeightStream, EveryKernelAndEdgeGivesTheWholeImageBytes) {
    const std::vector<std::pair<int, int>> sizes{{37, 23}, {1, 1}, {1, 13}, {13, 1},
                                                 {3, 2},   {2, 9}, {19, 40}};
    int n = 0;
    for (const auto& [w, h] : sizes) {
        const Image in = noise(w, h, 1, static_cast<unsigned>(w * 131 + h));
        for (GradientKernel k : kernels())
            for (EdgeModes e : edges())
                for (int band : {0, 1, 2, 5}) {
                    HeightToNormalOptions o;
                    o.kernel = k;
                    o.edge = e;
                    o.exec.threads = 1 + n++ % 3;
                    expect_same(in, o, PixelType::u16, band);
                }
    }
}

// Output types, channel choices, invert, keep_alpha, Y, texel strength and
// nan_as, on a 4-channel and a 2-channel input, with bands that split it.
TEST(HeightStream, EveryChannelTypeAndFlagGivesTheWholeImageBytes) {
    int n = 0;
    for (int channels : {4, 2, 3}) {
        const Image in = noise(29, 31, channels, 7u + static_cast<unsigned>(channels));
        for (PixelType t : {PixelType::u8, PixelType::u16, PixelType::f16, PixelType::f32})
            for (const auto& ch : EnumNames<HeightChannel>::table) {
                if (ch.first == HeightChannel::a && channels == 3) continue;
                HeightToNormalOptions o;
                o.channel = ch.first;
                o.kernel = n % 2 ? GradientKernel::multiscale : GradientKernel::sobel5;
                o.edge = edges()[static_cast<std::size_t>(n % 3)];
                o.invert = n % 2 == 0;
                o.keep_alpha = channels != 3 && n % 3 != 1;
                o.y = n % 4 < 2 ? YConvention::up : YConvention::down;
                if (n % 5 == 0) o.texel_strength = 2.5;
                if (n % 7 == 0) o.nan_as = 0.25f;
                o.exec.threads = 1 + n % 3;
                ++n;
                for (int band : {0, 3, 8})
                    expect_same(in, o, t, band);
            }
    }
}

// A NaN height far down the image: the same error as the whole-image path,
// raised before the rest of the image goes out; with nan_as the same bytes.
TEST(HeightStream, ANonFiniteHeightLateFailsWithTheWholeImageMessage) {
    for (int channels : {1, 4}) {
        Image in = noise(17, 60, channels, 3);
        in.at(5, 47, 0) = std::numeric_limits<float>::quiet_NaN();
        in.at(9, 52, 0) = std::numeric_limits<float>::infinity();
        for (EdgeModes e : edges()) {
            HeightToNormalOptions o;
            o.edge = e;
            o.channel = HeightChannel::r;
            expect_same(in, o, PixelType::u8, 4);
            o.channel = HeightChannel::luma;
            expect_same(in, o, PixelType::u8, 4);
            const Outcome b = streamed(in, o, PixelType::u8, 4);
            ASSERT_FALSE(b.status.ok());
            EXPECT_NE(b.status.message().find("first at x=5, y=47"), std::string::npos)
                << b.status.message();
            EXPECT_EQ(b.status.code(), ErrorCode::input);
            EXPECT_LT(b.bytes.size(), std::size_t{17 * 3 * 50});  // stopped at the NaN's band
            o.nan_as = 0.5f;
            expect_same(in, o, PixelType::u8, 4);
        }
    }
    // Finite heights whose slopes overflow float: the count, over the whole image.
    Image huge = noise(11, 40, 1, 5);
    huge.at(3, 30, 0) = 3e38f;
    huge.at(4, 35, 0) = -3e38f;
    HeightToNormalOptions o;
    o.texel_strength = 1000.0;
    const Outcome a = whole(huge, o, PixelType::u8);
    ASSERT_FALSE(a.status.ok());
    expect_same(huge, o, PixelType::u8, 3);
}

TEST(HeightStream, ValidationErrorsAreTheWholeImageOnes) {
    const Image grey = noise(8, 8, 1, 1);
    HeightToNormalOptions o;
    o.keep_alpha = true;
    expect_same(grey, o, PixelType::u8, 0);
    o = {};
    o.channel = HeightChannel::a;
    expect_same(grey, o, PixelType::u8, 0);
    o = {};
    o.strength = -1.0;
    expect_same(grey, o, PixelType::u8, 0);
    const Image empty;
    const Outcome b = streamed(empty, {}, PixelType::u8, 0);
    EXPECT_FALSE(b.status.ok());
    EXPECT_EQ(b.status.code(), ErrorCode::input);
}

// Wrap on an image taller than a band reads the source twice (the first
// rows need the last); clamp and mirror once; one band never restarts.
TEST(HeightStream, OnlyWrapOnATallImageReadsTheSourceTwice) {
    const Image in = noise(16, 50, 1, 9);
    for (EdgeModes e : edges())
        for (int band : {0, 4}) {
            HeightToNormalOptions o;
            o.edge = e;
            MemorySource src(in);
            MemorySink sink(16 * 3);
            StreamStats stats;
            ASSERT_TRUE(
                detail::height_to_normal_stream(src, o, PixelType::u8, sink, &stats, band).ok());
            const bool twice = e.y == EdgeMode::wrap && band == 4;  // the y mode decides
            EXPECT_EQ(src.restarts, twice ? 1 : 0);
            EXPECT_EQ(stats.passes, twice ? 2 : 1);
            EXPECT_EQ(stats.rows_read, twice ? 100 : 50);
            EXPECT_EQ(sink.rows(), 50);
        }
}

TEST(HeightStream, SourceAndSinkErrorsMidStreamArePassedOn) {
    const Image in = noise(21, 40, 1, 2);
    for (EdgeModes e : edges()) {
        HeightToNormalOptions o;
        o.edge = e;
        {
            MemorySource src(in);
            src.fail_at = 25;
            MemorySink sink(21 * 3);
            const Status s =
                detail::height_to_normal_stream(src, o, PixelType::u8, sink, nullptr, 4);
            ASSERT_FALSE(s.ok());
            EXPECT_EQ(s.message(), "read: memory.png: truncated at a row");
            EXPECT_EQ(s.code(), ErrorCode::input);
            EXPECT_LT(sink.rows(), 25);
        }
        {
            MemorySource src(in);
            MemorySink sink(21 * 3);
            sink.fail_after = 12;
            const Status s =
                detail::height_to_normal_stream(src, o, PixelType::u8, sink, nullptr, 4);
            ASSERT_FALSE(s.ok());
            EXPECT_EQ(s.code(), ErrorCode::output);
            EXPECT_NE(s.message().find("No space left on device"), std::string::npos);
            EXPECT_EQ(sink.rows(), 12);
        }
    }
}

// The buffers depend on the width, not the height: 8000 rows take what 1100
// rows take, and stay near (band + 2 radius) rows of input and a band of output.
TEST(HeightStream, PeakBuffersDoNotGrowWithTheHeight) {
    const int w = 2048;
    std::size_t peak[2] = {};
    int i = 0;
    for (int h : {1100, 8000}) {
        PatternSource src(w, h);
        MemorySink sink(0);  // keeps nothing
        StreamStats stats;
        HeightToNormalOptions o;
        o.edge = EdgeMode::clamp;
        o.exec.threads = 2;
        ASSERT_TRUE(detail::height_to_normal_stream(src, o, PixelType::u16, sink, &stats).ok());
        EXPECT_EQ(sink.rows(), h);
        EXPECT_EQ(stats.band_rows, detail::stream_band_rows(w));
        EXPECT_EQ(stats.peak_buffer_bytes, detail::stream_buffer_bytes(w, h, 1, o, PixelType::u16));
        peak[i++] = stats.peak_buffer_bytes;
    }
    EXPECT_EQ(peak[0], peak[1]);
    const std::size_t band = static_cast<std::size_t>(detail::stream_band_rows(w));
    const std::size_t bound = (band + 2 + 1) * w * 4 + band * w * 6 + 2 * 9 * w * 4 * 2;
    EXPECT_LE(peak[1], bound);
    // An eighth of what the whole-image path holds for its output alone.
    EXPECT_LT(peak[1], std::size_t{8000} * w * 6 / 8);
}

TEST(HeightStream, StreamingPaysAbove64MpxOrWhenOnlyTheStreamFitsTheMemoryLimit) {
    EXPECT_FALSE(detail::stream_pays(8192, 8192, 1u << 30, 1u << 20, 0));  // 64 Mpx: not above
    EXPECT_TRUE(detail::stream_pays(8192, 8193, 1u << 30, 1u << 20, 0));
    EXPECT_TRUE(detail::stream_pays(16384, 16384, 0, 0, 0));
    EXPECT_TRUE(detail::stream_pays(1000, 1000, 40u << 20, 1u << 20, 10u << 20));
    EXPECT_FALSE(detail::stream_pays(1000, 1000, 40u << 20, 1u << 20, 50u << 20));
    EXPECT_FALSE(detail::stream_pays(1000, 1000, 40u << 20, 20u << 20, 10u << 20));  // neither fits
}

// Whether to stream is decided from the IHDR alone (33 bytes, no read of
// the file): size, channels, depth; anything else is no PNG to stream.
TEST(HeightStream, PeekReadsThePngHeaderOnly) {
    const std::string dir = test::temp_dir("stream_peek");
    const std::string png = dir + "/h.png";
    PixelBuffer px(PixelType::u16, 37, 23, 4);
    std::memset(px.bytes(), 0, px.size_bytes());
    WriteOptions w;
    w.type = PixelType::u16;
    ASSERT_TRUE(write_image(png, px, w).ok());
    const auto p = detail::peek_png(png);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->width, 37);
    EXPECT_EQ(p->height, 23);
    EXPECT_EQ(p->channels, 4);
    EXPECT_EQ(p->bit_depth, 16);
    EXPECT_FALSE(p->interlaced);
    EXPECT_FALSE(p->paletted);
    test::write_bytes(dir + "/short.png", test::read_bytes(png).substr(0, 32));
    EXPECT_FALSE(detail::peek_png(dir + "/short.png").has_value());
    test::write_bytes(dir + "/not.png", std::string(64, 'x'));
    EXPECT_FALSE(detail::peek_png(dir + "/not.png").has_value());
    EXPECT_FALSE(detail::peek_png(dir + "/missing.png").has_value());
}
