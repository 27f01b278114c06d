#include "bumpkit/validate.hpp"

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <limits>
#include <vector>

#include "bumpkit/allocator.hpp"

#include "bumpkit/normal_codec.hpp"
#include "select.hpp"
#include "simd.hpp"

namespace bumpkit {
namespace {

// Half the spacing of the stored codes in signed units, times the three
// components' worst case: the length error quantization alone can cause.
double unit_tolerance_for(PixelType t) {
    switch (t) {
    case PixelType::u8: return 3.0 / 255.0;  // codes 2/255 apart in [-1, 1]
    case PixelType::u16: return 3.0 / 65535.0;
    case PixelType::f16: return 2e-3;
    default: return 1e-4;
    }
}

// Lanes of a sum of squares over [0, n) of the finite values: four
// running sums in a fixed pattern (so the loop pipelines), then combined in
// a fixed order: the same for any thread count.
BUMPKIT_INLINE void add_squares(const double* __restrict v, int n, double& sum, long& count) {
    double s[4] = {0, 0, 0, 0};
    long c = 0;
    int x = 0;
    for (; x + 4 <= n; x += 4)
        for (int k = 0; k < 4; ++k) {
            const double e = v[x + k];
            const bool ok = e <= DBL_MAX && e >= -DBL_MAX;
            s[k] += ok ? e * e : 0.0;
            c += ok ? 1 : 0;
        }
    for (; x < n; ++x) {
        const double e = v[x];
        const bool ok = e <= DBL_MAX && e >= -DBL_MAX;
        s[0] += ok ? e * e : 0.0;
        c += ok ? 1 : 0;
    }
    sum += (s[0] + s[1]) + (s[2] + s[3]);
    count += c;
}

// A grey image: the first three channels within 4/255 of each other on 95%
// of the texels (height maps saved as RGB, possibly through JPEG).
bool nearly_grey(ConstImageView v, const Execution& exec) {
    std::atomic<long> grey{0};
    detail::parallel_rows_simd(v.height, v.width, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        long local = 0;
        for (int y = y0; y < y1; ++y) {
            const float* __restrict row = v.row(y);
            for (int x = 0; x < v.width; ++x) {
                const float* p = row + static_cast<std::ptrdiff_t>(x) * v.channels;
                const float d = std::max(std::abs(p[0] - p[1]), std::abs(p[1] - p[2]));
                local += d <= 4.0f / 255.0f ? 1 : 0;
            }
        }
        grey += local;
    });
    return static_cast<double>(grey.load()) >= 0.95 * static_cast<double>(v.width) * v.height;
}

// Slopes of row y: p = -nx/nz (into P) and q = -ny/nz in the Y-up frame
// (into Q); NaN where nz <= 1e-3 or a component is not finite. The Y-down
// frame's q is -q exactly.
BUMPKIT_INLINE void slopes(const float* __restrict n, int w, double* __restrict P,
                           double* __restrict Q) {
    for (int x = 0; x < w; ++x) {
        const double nx = n[3 * x], ny = n[3 * x + 1], nz = n[3 * x + 2];
        const bool ok =
            nz > 1e-3 && nx <= DBL_MAX && nx >= -DBL_MAX && ny <= DBL_MAX && ny >= -DBL_MAX;
        P[x] = ok ? -nx / nz : std::numeric_limits<double>::quiet_NaN();
        Q[x] = ok ? -ny / nz : std::numeric_limits<double>::quiet_NaN();
    }
}

// RMS over interior texels of dp/dy - dq/dx, with slopes p = -nx/nz and
// q = -ny/nz in a frame whose y axis points up the image (row - 1) for
// `up`, down it for `down`; central differences. Both conventions in one
// pass: with q_down = -q_up, c_down = dp/dy + dq_up/dx exactly.
template <class DecodeRow>
void curl_rms(int w, int h, const DecodeRow& decode_row, const Execution& exec, double& up,
              double& down) {
    up = down = 0;
    if (w < 3 || h < 3) return;
    struct Row {
        double up = 0, down = 0;
        long n_up = 0, n_down = 0;
    };
    std::vector<Row> rows(static_cast<std::size_t>(h));
    detail::parallel_rows_simd(h - 2, w, exec, [&](int r0, int r1) BUMPKIT_LAMBDA_INLINE {
        const auto W = static_cast<std::size_t>(w);
        std::vector<double> scratch(6 * W);
        double* Pa = scratch.data();  // row y - 1
        double* Pb = Pa + W;          // row y + 1
        double* P = Pb + W;           // row y (unused)
        double* Q = P + W;            // row y
        double* Cu = Q + W;
        double* Cd = Cu + W;
        double* dummy = Cd;  // Q of rows y +- 1 is not needed: written, then overwritten
        Image row;
        for (int r = r0; r < r1; ++r) {
            const int y = r + 1;
            decode_row(y - 1, row);
            slopes(row.data(), w, Pa, dummy);
            decode_row(y + 1, row);
            slopes(row.data(), w, Pb, dummy);
            decode_row(y, row);
            slopes(row.data(), w, P, Q);
            for (int x = 1; x + 1 < w; ++x) {
                // y up the image is row - 1.
                const double dp_dy = (Pa[x] - Pb[x]) * 0.5;
                const double dq_dx = (Q[x + 1] - Q[x - 1]) * 0.5;
                Cu[x] = dp_dy - dq_dx;
                Cd[x] = dp_dy + dq_dx;
            }
            Row& out = rows[static_cast<std::size_t>(y)];
            add_squares(Cu + 1, w - 2, out.up, out.n_up);
            add_squares(Cd + 1, w - 2, out.down, out.n_down);
        }
    });
    double su = 0, sd = 0;
    long nu = 0, nd = 0;
    for (const Row& r : rows) {  // in row order: the same for any thread count
        su += r.up;
        sd += r.down;
        nu += r.n_up;
        nd += r.n_down;
    }
    up = nu ? std::sqrt(su / static_cast<double>(nu)) : 0.0;
    down = nd ? std::sqrt(sd / static_cast<double>(nd)) : 0.0;
}

}  // namespace

bool looks_like_normal_map(ConstImageView v) noexcept {
    if (v.channels < 3 || v.width <= 0 || v.height <= 0) return false;
    const long n = static_cast<long>(v.width) * v.height;
    const long samples = std::min<long>(n, 4096);
    long unit = 0;
    for (long k = 0; k < samples; ++k) {
        const long i = k * n / samples;  // evenly spread over the texels
        const float* p = v.row(static_cast<int>(i / v.width)) +
                         static_cast<std::ptrdiff_t>(i % v.width) * v.channels;
        const double x = 2.0 * double{p[0]} - 1, y = 2.0 * double{p[1]} - 1,
                     z = 2.0 * double{p[2]} - 1;
        const double len = std::sqrt(x * x + y * y + z * z);
        // Grey texels are height samples whatever their value.
        if (std::abs(len - 1) <= 0.1 && z > 0.3 &&
            !(std::abs(p[0] - p[1]) < 1e-3f && std::abs(p[1] - p[2]) < 1e-3f))
            ++unit;
    }
    return unit * 10 >= samples * 9;
}

// Whether every 16-bit code of the first three channels is a multiple of
// `step` (257: 8-bit data scaled up exactly; 256: shifted up).
bool codes_multiple_of(ConstImageView v, int step, const Execution& exec) {
    std::atomic<bool> all{true};
    const int ch = std::min(v.channels, 3);
    detail::parallel_rows(v.height, v.width, resolve_threads(exec.threads), [&](int y0, int y1) {
        for (int y = y0; y < y1 && all.load(std::memory_order_relaxed); ++y) {
            const float* p = v.row(y);
            for (int x = 0; x < v.width; ++x)
                for (int c = 0; c < ch; ++c) {
                    const long code = std::lround(double{p[x * v.channels + c]} * 65535.0);
                    if (code % step != 0) {
                        all = false;
                        return;
                    }
                }
        }
    });
    return all.load();
}

Result<ValidateReport> validate_normal_map(ConstImageView samples, PixelType type,
                                           const Execution& exec) {
    ValidateReport r;
    r.texels = static_cast<long>(samples.width) * samples.height;
    r.data_bits = type == PixelType::u8 ? 8 : type == PixelType::u16 ? 16 : 0;
    if (type == PixelType::u16 &&
        (codes_multiple_of(samples, 257, exec) || codes_multiple_of(samples, 256, exec)))
        r.data_bits = 8;
    r.unit_tolerance = unit_tolerance_for(r.data_bits == 8 ? PixelType::u8 : type);
    if (samples.channels == 1 || (samples.channels >= 3 && nearly_grey(samples, exec))) {
        r.findings = Image(samples.width, samples.height, 1);
        r.kind = MapKind::height_map;
        return r;
    }
    r.findings = Image::uninitialized(samples.width, samples.height, 1);  // every texel written
    NormalDecodeOptions decode;
    decode.layout = detect_normal_layout(samples, type);  // once: rows decode alone
    decode.encoding = detect_sample_range(samples, type);
    r.encoding = decode.encoding;
    r.layout = decode.layout;
    // Rows decoded as they are read (decode_normals of one row): no decoded
    // copy of the whole map.
    Image probe;  // the errors decode_normals gives depend on the channels only
    if (Status s = decode_normals(
            ConstImageView(samples.data, samples.width, 1, samples.channels, samples.row_stride),
            type, decode, probe, Execution{1});
        !s)
        return s;
    auto decode_row = [&](int y, Image& out) {
        const ConstImageView one(samples.row(y), samples.width, 1, samples.channels,
                                 samples.row_stride);
        (void)decode_normals(one, type, decode, out, Execution{1});  // checked above
    };
    const int w = samples.width;
    const ConstImageView v = samples;
    const auto W = static_cast<std::size_t>(w);
    // Lengths of the finite texels (-1 elsewhere) for the median.
    std::vector<float, ImageAllocator<float>> lengths(W * static_cast<std::size_t>(v.height));
    struct Row {
        long nonfinite = 0, zero = 0, negative_z = 0, non_unit = 0;
    };
    std::vector<Row> rows(static_cast<std::size_t>(v.height));
    const bool check_unit = decode.layout == ChannelLayout::xyz;
    const double tol = r.unit_tolerance;
    const ImageView findings = r.findings.view();
    detail::parallel_rows_simd(v.height, w, exec, [&](int y0, int y1) BUMPKIT_LAMBDA_INLINE {
        Image decoded;
        for (int y = y0; y < y1; ++y) {
            decode_row(y, decoded);
            const float* __restrict p = decoded.data();
            float* __restrict f = findings.row(y);
            float* __restrict len_out = lengths.data() + static_cast<std::size_t>(y) * W;
            for (int x = 0; x < w; ++x) {
                const double a = p[3 * x], b = p[3 * x + 1], c = p[3 * x + 2];
                const double len = std::sqrt(a * a + b * b + c * c);
                // Finite components give a finite length (squares of floats
                // fit a double); NaN or Inf anywhere gives NaN or Inf.
                const bool finite = len <= DBL_MAX;
                const bool zero = finite && len < 1e-6;
                const bool rest = finite && !zero;
                const bool neg = rest && c < 0;
                const bool non_unit = rest && check_unit && std::abs(len - 1.0) > tol;
                const int bits =
                    (finite ? 0 : 2) | (zero ? 1 : 0) | (neg ? 4 : 0) | (non_unit ? 8 : 0);
                f[x] = static_cast<float>(bits);
                len_out[x] = finite ? static_cast<float>(len) : -1.0f;
            }
            Row& out = rows[static_cast<std::size_t>(y)];
            for (int x = 0; x < w; ++x) {
                const int bits = static_cast<int>(f[x]);
                out.zero += bits & 1;
                out.nonfinite += (bits >> 1) & 1;
                out.negative_z += (bits >> 2) & 1;
                out.non_unit += (bits >> 3) & 1;
            }
        }
    });
    for (const Row& row : rows) {
        r.nonfinite += row.nonfinite;
        r.zero += row.zero;
        r.negative_z += row.negative_z;
        r.non_unit += row.non_unit;
    }
    const long finite = r.texels - r.nonfinite;
    if (finite > 0)
        r.median_length = detail::kth_nonnegative(lengths.data(), w, v.height,
                                                  static_cast<std::uint64_t>(finite / 2),
                                                  resolve_threads(exec.threads));
    if (decode.layout != ChannelLayout::xyz)
        r.kind = MapKind::two_channel;
    else if (r.median_length < 0.9 || r.median_length > 1.1 || r.non_unit * 100 > r.texels)
        r.kind = MapKind::unnormalized;
    else
        r.kind = MapKind::unit_normals;
    curl_rms(w, v.height, decode_row, exec, r.curl_up, r.curl_down);
    const double lo = std::min(r.curl_up, r.curl_down), hi = std::max(r.curl_up, r.curl_down);
    r.y_guess = r.curl_up <= r.curl_down ? YConvention::up : YConvention::down;
    r.y_confidence = hi > 0 ? 1.0 - lo / hi : 0.0;
    return r;
}

std::vector<std::string> strict_findings(const ValidateReport& r,
                                         std::optional<YConvention> expect_y) {
    std::vector<std::string> failed;
    if (r.kind != MapKind::unit_normals)
        failed.push_back("kind " + std::string(to_string(r.kind)) + ", not unit-normals");
    const std::pair<long, const char*> counts[] = {{r.zero, "zero"},
                                                   {r.nonfinite, "NaN/Inf"},
                                                   {r.negative_z, "Z<0"},
                                                   {r.non_unit, "non-unit"}};
    if (r.kind != MapKind::height_map)
        for (const auto& [n, what] : counts)
            if (n > 0) failed.push_back(std::to_string(n) + " " + what + " texels");
    if (expect_y && !(r.y_confidence >= kYConfident && r.y_guess == *expect_y))
        failed.push_back("expected Y " + std::string(to_string(*expect_y)) + " not found");
    return failed;
}

}  // namespace bumpkit
