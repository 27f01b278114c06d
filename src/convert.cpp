// Normal-map encodings: decoding any NormalLayout into signed normals and
// encoding normals into one, with the counts and storage error of the change.
#include "bumpkit/convert.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "angle_stats.hpp"
#include "bumpkit/io.hpp"
#include "parallel.hpp"
#include "short_vectors.hpp"

namespace bumpkit {
namespace {

int channels_of(NormalEncoding e) {
    return e == NormalEncoding::rgb ? 3 : 2;
}

const char* letter(int source) {
    switch (source) {
    case 0: return "r";
    case 1: return "g";
    case 2: return "b";
    case 3: return "a";
    case Swizzle::kZero: return "0";
    default: return "1";
    }
}

// Value of swizzled channel k of a texel (`px` points at its samples).
float fetch(const float* px, const Swizzle& s, int k) {
    if (s.identity()) return px[k];
    const int src = s.source[static_cast<std::size_t>(k)];
    if (src == Swizzle::kZero) return 0.0f;
    if (src == Swizzle::kOne) return 1.0f;
    return px[src];
}

double fetch_d(const float* px, const Swizzle& s, int k) {
    return static_cast<double>(fetch(px, s, k));
}

}  // namespace

std::optional<Swizzle> parse_swizzle(std::string_view text) {
    Swizzle s;
    if (text.empty()) return s;
    if (text.size() > 4) return std::nullopt;
    for (char c : text) {
        int src = 0;
        switch (c) {
        case 'r':
        case 'x': src = 0; break;
        case 'g':
        case 'y': src = 1; break;
        case 'b':
        case 'z': src = 2; break;
        case 'a':
        case 'w': src = 3; break;
        case '0': src = Swizzle::kZero; break;
        case '1': src = Swizzle::kOne; break;
        default: return std::nullopt;
        }
        s.source[static_cast<std::size_t>(s.channels++)] = src;
    }
    return s;
}

std::string to_string(const Swizzle& s) {
    std::string out;
    for (int k = 0; k < s.channels; ++k)
        out += letter(s.source[static_cast<std::size_t>(k)]);
    return out;
}

Status decode_layout(ConstImageView stored, PixelType type, const NormalLayout& layout, Image& out,
                     const Execution& exec) {
    const Swizzle& sw = layout.swizzle;
    for (int k = 0; k < sw.channels; ++k)
        if (sw.source[static_cast<std::size_t>(k)] >= stored.channels)
            return Status::error(ErrorCode::input, "decode", "",
                                 "the swizzle '" + to_string(sw) + "' reads channel " +
                                     letter(sw.source[static_cast<std::size_t>(k)]) +
                                     ", and the image has " + std::to_string(stored.channels) +
                                     " channel(s)");
    const int have = sw.identity() ? stored.channels : sw.channels;
    const int need = channels_of(layout.encoding);
    if (have < need)
        return Status::error(
            ErrorCode::input, "decode", "",
            "has " + std::to_string(have) + " channel(s); the " +
                std::string(to_string(layout.encoding)) + " encoding needs " +
                std::to_string(need) +
                (need == 3 ? " (two-channel maps: rg or octahedral)" : std::string()));
    const bool unorm = !is_float(type);
    const auto sgn = [unorm](double v) { return unorm ? v * 2.0 - 1.0 : v; };
    const double flip = layout.y == YConvention::down ? -1.0 : 1.0;
    out = Image::uninitialized(stored.width, stored.height, 3);
    const ImageView ov = out.view();
    detail::parallel_rows(
        stored.height, stored.width, resolve_threads(exec.threads), [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                const float* src = stored.row(y);
                float* dst = ov.row(y);
                for (int x = 0; x < stored.width; ++x) {
                    const float* px = src + static_cast<std::ptrdiff_t>(x) * stored.channels;
                    double n[3] = {0.0, 0.0, 1.0};
                    const double a = sgn(fetch_d(px, sw, 0)), b = sgn(fetch_d(px, sw, 1));
                    switch (layout.encoding) {
                    case NormalEncoding::rgb: {
                        const double c = fetch_d(px, sw, 2);
                        n[0] = a;
                        n[1] = b;
                        n[2] = unorm && layout.z_range == ZRange::positive ? c : sgn(c);
                        break;
                    }
                    case NormalEncoding::rg:
                        n[0] = a;
                        n[1] = b;
                        n[2] = std::sqrt(std::max(0.0, 1.0 - a * a - b * b));  // max(0, NaN) is 0
                        break;
                    case NormalEncoding::octahedral:
                        octahedral_decode(std::clamp(a, -1.0, 1.0), std::clamp(b, -1.0, 1.0), n);
                        if (!std::isfinite(a) || !std::isfinite(b))
                            n[0] = n[1] = n[2] = std::nan("");
                        break;
                    }
                    dst[3 * x + 0] = static_cast<float>(n[0]);
                    dst[3 * x + 1] = static_cast<float>(n[1] * flip);
                    dst[3 * x + 2] = static_cast<float>(n[2]);
                }
            }
        });
    return {};
}

Result<PixelBuffer> convert_normals(ConstImageView normals, ConstImageView alpha,
                                    const ConvertOptions& o, ConvertReport* report) {
    if (normals.channels < 3)
        return Status::error(ErrorCode::input, "convert", "", "needs 3-channel normals");
    const bool with_alpha = o.keep_alpha && !alpha.empty();
    if (with_alpha && (alpha.width != normals.width || alpha.height != normals.height))
        return Status::error(ErrorCode::internal, "convert", "", "alpha size differs");
    const int enc = channels_of(o.to.encoding);
    const int available = enc + (with_alpha ? 1 : 0);
    const Swizzle& sw = o.to.swizzle;
    for (int k = 0; k < sw.channels; ++k) {
        const int s = sw.source[static_cast<std::size_t>(k)];
        if (s >= available)
            return Status::error(ErrorCode::usage, "convert", "",
                                 "the swizzle '" + to_string(sw) + "' reads channel " + letter(s) +
                                     ", and the " + std::string(to_string(o.to.encoding)) +
                                     " encoding" + (with_alpha ? " with alpha" : "") + " has " +
                                     std::to_string(available));
    }
    const int out_channels = sw.identity() ? available : sw.channels;
    const bool unorm = !is_float(o.type);
    const bool hemisphere =
        o.to.encoding == NormalEncoding::rg ||
        (unorm && o.to.z_range == ZRange::positive && o.to.encoding == NormalEncoding::rgb);
    const bool unit = o.normalize || o.to.encoding != NormalEncoding::rgb;
    const double flip = o.to.y == YConvention::down ? -1.0 : 1.0;
    const auto unsgn = [unorm](double v) { return unorm ? v * 0.5 + 0.5 : v; };

    // The encoded samples are quantized row by row into `stored` (no float
    // copy of the whole encoded image).
    PixelBuffer stored(o.type, normals.width, normals.height, available);
    // Only a swizzle needs a second buffer (the identity stores `encoded`).
    const bool shuffle = !sw.identity();
    Image shuffled =
        shuffle ? Image::uninitialized(normals.width, normals.height, out_channels) : Image();
    // Rows in parallel, per-row counts summed after (integers: the same for
    // any thread count); every texel in double precision as before.
    std::vector<ConvertReport> rows(static_cast<std::size_t>(normals.height));
    const ImageView sv = shuffled.view();
    detail::parallel_rows(
        normals.height, normals.width, resolve_threads(o.exec.threads), [&](int y0, int y1) {
            Image encoded_row = Image::uninitialized(normals.width, 1, available);
            for (int y = y0; y < y1; ++y) {
                const float* src = normals.row(y);
                float* e = encoded_row.data();
                float* out = shuffle ? sv.row(y) : nullptr;
                ConvertReport& r = rows[static_cast<std::size_t>(y)];
                for (int x = 0; x < normals.width; ++x, ++r.texels) {
                    const float* in = src + static_cast<std::ptrdiff_t>(x) * normals.channels;
                    double n[3] = {static_cast<double>(in[0]), static_cast<double>(in[1]),
                                   static_cast<double>(in[2])};
                    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                    if (!std::isfinite(len)) {
                        ++r.nonfinite;
                        n[0] = n[1] = 0.0, n[2] = 1.0;
                    } else if (len == 0.0) {  // only a true zero has no direction
                        ++r.zero;
                        n[0] = n[1] = 0.0, n[2] = 1.0;
                    } else {
                        if (std::abs(len - 1.0) > 1e-3) ++r.renormalized;
                        if (unit) {
                            // Short vectors (down to float's smallest
                            // subnormal) keep their direction: scaled by
                            // 2^100 first, exact, as polar, blend and mip do.
                            detail::rescale_short(n[0], n[1], n[2]);
                            const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                            for (double& c : n)
                                c /= l;
                        }
                    }
                    if (hemisphere &&
                        n[2] < 0.0) {  // the nearest representable vector: the horizon
                        ++r.below_horizon;
                        const double xy = std::hypot(n[0], n[1]);
                        if (xy > 0.0) {
                            n[0] /= xy;
                            n[1] /= xy;
                            n[2] = 0.0;
                        } else {
                            n[2] = -n[2];
                        }
                    }
                    n[1] *= flip;
                    float* px = e + static_cast<std::ptrdiff_t>(x) * available;
                    switch (o.to.encoding) {
                    case NormalEncoding::rgb:
                        px[0] = static_cast<float>(unsgn(n[0]));
                        px[1] = static_cast<float>(unsgn(n[1]));
                        px[2] = static_cast<float>(
                            unorm && o.to.z_range == ZRange::positive ? n[2] : unsgn(n[2]));
                        break;
                    case NormalEncoding::rg:
                        px[0] = static_cast<float>(unsgn(n[0]));
                        px[1] = static_cast<float>(unsgn(n[1]));
                        break;
                    case NormalEncoding::octahedral: {
                        double u = 0, v = 0;
                        octahedral_encode(n, u, v);
                        px[0] = static_cast<float>(unsgn(u));
                        px[1] = static_cast<float>(unsgn(v));
                        break;
                    }
                    }
                    if (with_alpha) px[enc] = alpha.row(y)[x];
                    if (shuffle)
                        for (int k = 0; k < out_channels; ++k)
                            out[static_cast<std::ptrdiff_t>(x) * out_channels + k] =
                                fetch(px, sw, k);
                }
                const PixelBuffer q = quantize(encoded_row.view(), o.type, Execution{1});
                std::memcpy(stored.row<std::uint8_t>(y), q.row<std::uint8_t>(0), q.row_bytes());
            }
        });
    ConvertReport r;
    for (const ConvertReport& row : rows) {
        r.texels += row.texels;
        r.renormalized += row.renormalized;
        r.zero += row.zero;
        r.nonfinite += row.nonfinite;
        r.below_horizon += row.below_horizon;
    }
    // The storage error: the angle between each input normal, exactly as
    // given (not a float rounding of its normalization, which hid float
    // outputs' rounding), and what a reader of the stored samples gets
    // back. Zero and NaN/Inf inputs are compared as the +Z they store.
    NormalLayout back = o.to;
    back.swizzle = {};
    {
        // decode_layout's errors depend on the channels only
        const Image probe_in(1, 1, available);
        Image probe;
        if (Status s = decode_layout(probe_in.view(), o.type, back, probe, Execution{1}); !s)
            return s;
    }
    auto row_ref = [&](int y, Image& scratch) {
        if (scratch.width() != normals.width) scratch = Image::uninitialized(normals.width, 1, 3);
        const float* src = normals.row(y);
        float* dst = scratch.data();
        for (int x = 0; x < normals.width; ++x) {
            const float* in = src + static_cast<std::ptrdiff_t>(x) * normals.channels;
            const double a = in[0], b = in[1], c = in[2];
            const double len = std::sqrt(a * a + b * b + c * c);
            const bool fallback = !std::isfinite(len) || len == 0.0;  // as the encoder's tests
            dst[3 * x + 0] = fallback ? 0.0f : in[0];
            dst[3 * x + 1] = fallback ? 0.0f : in[1];
            dst[3 * x + 2] = fallback ? 1.0f : in[2];
        }
        return static_cast<const float*>(scratch.data());
    };
    // Row by row from the stored samples as a reader gets them (code / max
    // for 8/16 bits, half rounding for half: stored_samples): no float copy
    // of the stored image, no decoded image.
    const int n = normals.width * available;
    auto row_stored = [&](int y, Image& scratch) {
        Image samples = Image::uninitialized(normals.width, 1, available);
        float* dst = samples.data();
        switch (o.type) {
        case PixelType::u8:
        case PixelType::u16: {
            const float max = static_cast<float>(unorm_max(o.type));
            for (int i = 0; i < n; ++i)
                dst[i] = o.type == PixelType::u8 ? stored.row<std::uint8_t>(y)[i] / max
                                                 : stored.row<std::uint16_t>(y)[i] / max;
            break;
        }
        default: {
            PixelBuffer one(o.type, normals.width, 1, available);
            std::memcpy(one.row<std::uint8_t>(0), stored.row<std::uint8_t>(y), one.row_bytes());
            samples = stored_samples(one);
        }
        }
        (void)decode_layout(samples.view(), o.type, back, scratch, Execution{1});  // checked
        return static_cast<const float*>(scratch.data());
    };
    r.error = detail::angle_stats(normals.width, normals.height, 3, 3, row_ref, row_stored, nullptr,
                                  o.exec);
    if (report) *report = r;
    if (sw.identity()) return stored;
    return quantize(shuffled.view(), o.type, o.exec);
}

}  // namespace bumpkit
