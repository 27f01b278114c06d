// Height map -> normal map over streamed rows (see height_stream.hpp).
//
// A window of input rows slides down the image: each band of output rows
// [y0, y1) needs input rows [y0 - R, y1 + R) (R the kernel radius), which the
// window holds, plus what the edge mode reads beyond either end: the first R
// rows (kept from the start, for wrap at the bottom) and the last R rows
// (wrap at the top: read by a first pass over the source). Clamp and mirror
// read only rows near the band at either end, which the window holds. The
// kernel is height_to_normal's own (normal_rows), reading rows through
// HeightRows, so every byte is the whole-image path's.
#include "height_stream.hpp"

#include <algorithm>
#include <cstring>
#include <optional>
#include <utility>
#include <vector>

#include "height_kernels.hpp"

namespace bumpkit::detail {
namespace {

struct Layout {
    int radius = 1;
    int band = 1;                 // output rows per band
    int cap = 1;                  // input rows the window holds
    bool fits = false;            // the whole image is one band
    bool separate_plane = false;  // the height plane is not the input itself
    bool two_pass = false;        // wrap on a tall image: the last rows first
    int out_channels = 3;
    std::size_t sample_bytes = 1;
};

std::size_t sample_bytes_of(PixelType type) noexcept {
    return type == PixelType::u8 ? 1 : type == PixelType::u16 ? 2 : 4;
}

Layout layout_for(int width, int height, int channels, const HeightToNormalOptions& o,
                  PixelType type, int band_rows) {
    Layout l;
    l.radius = kernel_radius(o.kernel);
    const int band = band_rows > 0 ? band_rows : stream_band_rows(width);
    l.fits = height <= band + 2 * l.radius;
    l.band = l.fits ? height : band;
    l.cap = l.fits ? height : band + 2 * l.radius;
    l.separate_plane = channels != 1 || o.nan_as.has_value();
    l.two_pass = !l.fits && o.edge.y == EdgeMode::wrap;  // the top reads the last rows
    l.out_channels = normal_output_channels(o);
    l.sample_bytes = sample_bytes_of(type);
    return l;
}

std::size_t bytes_of(const Layout& l, int width, int channels, const HeightToNormalOptions& o) {
    const auto w = static_cast<std::size_t>(width);
    const auto cap = static_cast<std::size_t>(l.cap);
    const auto r = static_cast<std::size_t>(l.radius);
    std::size_t bytes = cap * w * static_cast<std::size_t>(channels) * sizeof(float);
    if (l.separate_plane) bytes += cap * w * sizeof(float);
    if (!l.fits) bytes += r * w * sizeof(float);     // head
    if (l.two_pass) bytes += r * w * sizeof(float);  // tail
    bytes += static_cast<std::size_t>(l.band) * w * static_cast<std::size_t>(l.out_channels) *
             l.sample_bytes;
    // The kernel's rows per worker (height_to_normal.cpp Scratch): padded S
    // and D, gx, gy and three planar code rows.
    const std::size_t scratch =
        (2 * (w + 2 * kMaxKernelRadius) + 2 * w) * sizeof(float) + 3 * w * l.sample_bytes;
    return bytes + static_cast<std::size_t>(resolve_threads(o.exec.threads)) * scratch;
}

}  // namespace

int stream_band_rows(int width) noexcept {
    constexpr long kBandPixels = 1L << 20;
    return static_cast<int>(std::max<long>(16, kBandPixels / std::max(width, 1)));
}

bool stream_pays(int width, int height, std::uint64_t whole_bytes, std::uint64_t stream_bytes,
                 std::uint64_t max_memory) noexcept {
    const auto pixels = static_cast<std::uint64_t>(std::max(width, 0)) *
                        static_cast<std::uint64_t>(std::max(height, 0));
    if (pixels > kStreamAbovePixels) return true;
    return max_memory > 0 && whole_bytes > max_memory && stream_bytes <= max_memory;
}

std::size_t stream_buffer_bytes(int width, int height, int channels, const HeightToNormalOptions& o,
                                PixelType type) {
    return bytes_of(layout_for(width, height, channels, o, type, 0), width, channels, o);
}

Status height_to_normal_stream(RowSource& source, const HeightToNormalOptions& o, PixelType type,
                               RowSink& sink, StreamStats* stats, int band_rows) {
    const int w = source.width(), h = source.height(), c = source.channels();
    if (Status s = validate_height_shape(w, h, c, o); !s) return s;
    const Layout l = layout_for(w, h, c, o, type, band_rows);
    const auto row_floats = static_cast<std::ptrdiff_t>(w) * c;
    const auto plane_floats = static_cast<std::ptrdiff_t>(w);
    const auto rows_of = [](int n, std::ptrdiff_t floats) {
        return static_cast<std::size_t>(n) * static_cast<std::size_t>(floats);
    };

    std::vector<float> input(rows_of(l.cap, row_floats));
    std::vector<float> plane(l.separate_plane ? rows_of(l.cap, plane_floats) : 0);
    std::vector<float> head(l.fits ? 0 : rows_of(l.radius, plane_floats));
    std::vector<float> tail(l.two_pass ? rows_of(l.radius, plane_floats) : 0);
    std::vector<unsigned char> out(static_cast<std::size_t>(l.band) * static_cast<std::size_t>(w) *
                                   static_cast<std::size_t>(l.out_channels) * l.sample_bytes);
    float* const plane_data = l.separate_plane ? plane.data() : input.data();
    long rows_read = 0;
    if (stats) {
        stats->peak_buffer_bytes = bytes_of(l, w, c, o);
        stats->band_rows = l.band;
        stats->passes = l.two_pass ? 2 : 1;
        stats->rows_read = 0;
    }
    auto read = [&](int n, float* dst) {
        rows_read += n;
        if (stats) stats->rows_read = rows_read;
        return source.read_rows(n, dst);
    };
    // Input rows -> plane rows (a copy only when the plane is not the input).
    auto to_plane = [&](const float* rows, int n, float* dst) {
        if (l.separate_plane)
            height_plane_into(ConstImageView(rows, w, n, c, row_floats), o,
                              ImageView{dst, w, n, 1, plane_floats});
        else if (dst != rows)
            std::memcpy(dst, rows, rows_of(n, plane_floats) * sizeof(float));
    };

    // Wrap on a tall image: the first output rows read the last input rows.
    if (l.two_pass) {
        for (int at = 0; at < h;) {
            const int n = std::min(l.cap, h - at);
            if (Status s = read(n, input.data()); !s) return s;
            const int from = std::max(at, h - l.radius);  // rows of this chunk in the tail
            if (from < at + n)
                to_plane(input.data() + (from - at) * row_floats, at + n - from,
                         tail.data() + (from - (h - l.radius)) * plane_floats);
            at += n;
        }
        if (Status s = source.restart(); !s) return s;
    }

    NormalPlan plan = make_normal_plan(w, c, o);
    plan.rows.width = w;
    plan.rows.height = h;
    plan.rows.window = plane_data;
    plan.rows.stride = plane_floats;
    plan.rows.head = head.data();
    plan.rows.head_rows = l.fits ? 0 : l.radius;
    plan.rows.tail = tail.data();
    plan.rows.tail_rows = l.two_pass ? l.radius : 0;

    int first = 0, count = 0, next = 0;  // the window holds rows [first, first + count)
    long bad = 0;
    std::optional<std::pair<int, int>> first_bad;  // first non-finite height
    auto take = [&](int n) -> Status {
        float* at = input.data() + count * row_floats;
        if (Status s = read(n, at); !s) return s;
        if (!o.nan_as && !first_bad)
            if (auto p = first_nonfinite_height(ConstImageView(at, w, n, c, row_floats), o))
                first_bad = std::pair{p->first, p->second + next};
        float* plane_at = plane_data + count * plane_floats;
        to_plane(at, n, plane_at);
        if (!head.empty() && next < l.radius)
            std::memcpy(head.data() + next * plane_floats, plane_at,
                        rows_of(std::min(n, l.radius - next), plane_floats) * sizeof(float));
        count += n;
        next += n;
        return {};
    };
    for (int y0 = 0; y0 < h; y0 += l.band) {
        const int y1 = std::min(h, y0 + l.band);
        // Slide: drop the rows no output row from y0 on reads.
        const int keep = std::max(0, y0 - l.radius);
        if (keep > first) {
            const int drop = keep - first;
            count -= drop;
            std::memmove(input.data(), input.data() + drop * row_floats,
                         rows_of(count, row_floats) * sizeof(float));
            if (l.separate_plane)
                std::memmove(plane.data(), plane.data() + drop * plane_floats,
                             rows_of(count, plane_floats) * sizeof(float));
            first = keep;
        }
        if (const int need = std::min(h, y1 + l.radius); need > next)
            if (Status s = take(need - next); !s) return s;
        plan.rows.first = first;
        plan.rows.count = count;
        plan.source = ConstImageView(input.data(), w, count, c, row_floats);
        plan.source_first = first;
        bad += normal_rows(plan, o.exec, y0, y1, type, l.out_channels, out.data());
        // The message names the first non-finite height in reading order,
        // which is known once one is read: fail before writing more.
        if (bad > 0 && first_bad) return nonfinite_height_error(o, bad, first_bad);
        if (Status s = sink.write_rows(y1 - y0, out.data()); !s) return s;
    }
    if (bad > 0) return nonfinite_height_error(o, bad, first_bad);
    return {};
}

}  // namespace bumpkit::detail
