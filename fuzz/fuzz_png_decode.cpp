// bumpkit's own PNG decoder (src/png_codec.hpp) on arbitrary bytes: open()
// and both read paths must terminate, stay in bounds (ASan: the bytes sit in
// a buffer of exactly their size), agree with each other (same cause, or the
// same floats, every one in [0, 1]), and name a one-line cause when they
// refuse. An accepted image re-encodes (level from the first byte) and
// decodes to the same samples.
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "fuzz_common.hpp"
#include "png_codec.hpp"

namespace {

bool one_line(const bumpkit::Status& s) {
    return !s.cause().empty() && s.cause().find('\n') == std::string::npos;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace bumpkit;
    using namespace bumpkit::detail;
    const auto bytes = std::make_unique<unsigned char[]>(size);
    if (size > 0) std::memcpy(bytes.get(), data, size);
    PngDecoder d;
    if (Status s = d.open(bytes.get(), size); !s) {
        BUMPKIT_FUZZ_CHECK(one_line(s) && s.code() == ErrorCode::input);
        return 0;
    }
    const PngHeader& h = d.header();
    BUMPKIT_FUZZ_CHECK(h.width > 0 && h.height > 0 && h.channels >= 1 && h.channels <= 4);
    if (!d.supported_fast()) return 0;
    // The caller checks max_pixels from the header before reading.
    const std::uint64_t samples =
        std::uint64_t(h.width) * std::uint64_t(h.height) * std::uint64_t(h.channels);
    if (samples > (std::uint64_t{1} << 22)) return 0;
    std::vector<float> all(samples), rows(samples);
    const Status a = d.read_all(all.data(), Execution{2});
    PngDecoder d2;
    BUMPKIT_FUZZ_CHECK(d2.open(bytes.get(), size).ok());
    Status r;
    const std::size_t row = samples / static_cast<std::size_t>(h.height);
    for (int y = 0; y < h.height && r.ok(); y += 2)
        r = d2.read_rows(std::min(2, h.height - y),
                         rows.data() + row * static_cast<std::size_t>(y));
    BUMPKIT_FUZZ_CHECK(a.ok() == r.ok());
    if (!a.ok()) {
        BUMPKIT_FUZZ_CHECK(one_line(a) && a.cause() == r.cause());
        BUMPKIT_FUZZ_CHECK(a.code() == ErrorCode::input);
        return 0;
    }
    BUMPKIT_FUZZ_CHECK(all == rows);
    for (const float v : all)
        BUMPKIT_FUZZ_CHECK(std::isfinite(v) && v >= 0.0f && v <= 1.0f);
    if (samples > (std::uint64_t{1} << 16)) return 0;
    // Round trip through the encoder.
    PixelBuffer px(h.bit_depth == 16 ? PixelType::u16 : PixelType::u8, h.width, h.height,
                   h.channels);
    PngDecoder d3;
    BUMPKIT_FUZZ_CHECK(d3.open(bytes.get(), size).ok());
    BUMPKIT_FUZZ_CHECK(d3.read_rows_raw(h.height, px.bytes()).ok());
    PngWriteOptions o;
    o.level = size > 0 ? data[0] % 10 : 6;
    o.band_bytes = 512;  // many bands
    o.exec.threads = 2;
    o.text = h.text;
    std::vector<unsigned char> out;
    const Status e = png_encode(px, o, out);
    if (!e.ok()) return 0;  // a text key the writer refuses (an OIIO-only name)
    PngDecoder d4;
    BUMPKIT_FUZZ_CHECK(d4.open(out.data(), out.size()).ok());
    std::vector<float> again(samples);
    BUMPKIT_FUZZ_CHECK(d4.read_all(again.data(), Execution{1}).ok());
    BUMPKIT_FUZZ_CHECK(again == all);
    return 0;
}
