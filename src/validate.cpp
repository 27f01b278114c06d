#include "bumpkit/validate.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "bumpkit/normal_codec.hpp"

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

// A grey image: the first three channels within 4/255 of each other on 95%
// of the texels (height maps saved as RGB, possibly through JPEG).
bool nearly_grey(ConstImageView v) {
    long grey = 0;
    for (int y = 0; y < v.height; ++y)
        for (int x = 0; x < v.width; ++x) {
            const float* p = v.row(y) + static_cast<std::ptrdiff_t>(x) * v.channels;
            const float d = std::max(std::abs(p[0] - p[1]), std::abs(p[1] - p[2]));
            if (d <= 4.0f / 255.0f) ++grey;
        }
    return static_cast<double>(grey) >= 0.95 * static_cast<double>(v.width) * v.height;
}

// RMS over interior texels of dp/dy - dq/dx, with slopes p = -nx/nz and
// q = -ny/nz in a frame whose y axis points up the image (row - 1) when
// `up`, down it otherwise; central differences.
double curl_rms(ConstImageView n, bool up) {
    auto slope = [&](int x, int y, int c) {
        const float* p = n.row(y) + 3 * static_cast<std::ptrdiff_t>(x);
        const double nz = p[2];
        if (!(nz > 1e-3) || !std::isfinite(double{p[0]}) || !std::isfinite(double{p[1]}))
            return std::nan("");
        const double ny = up ? p[1] : -p[1];
        return c == 0 ? -double{p[0]} / nz : -ny / nz;
    };
    double sum = 0;
    long count = 0;
    for (int y = 1; y + 1 < n.height; ++y)
        for (int x = 1; x + 1 < n.width; ++x) {
            // y up the image is row - 1.
            const double dp_dy = (slope(x, y - 1, 0) - slope(x, y + 1, 0)) * 0.5;
            const double dq_dx = (slope(x + 1, y, 1) - slope(x - 1, y, 1)) * 0.5;
            const double c = dp_dy - dq_dx;
            if (!std::isfinite(c)) continue;
            sum += c * c;
            ++count;
        }
    return count ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

}  // namespace

Result<ValidateReport> validate_normal_map(ConstImageView samples, PixelType type) {
    ValidateReport r;
    r.texels = static_cast<long>(samples.width) * samples.height;
    r.unit_tolerance = unit_tolerance_for(type);
    r.findings = Image(samples.width, samples.height, 1);
    if (samples.channels == 1 || (samples.channels >= 3 && nearly_grey(samples))) {
        r.kind = MapKind::height_map;
        return r;
    }
    NormalDecodeOptions decode;
    decode.reconstruct_z = samples.channels == 2;
    Image n;
    if (Status s = decode_normals(samples, type, decode, n); !s) return s;
    const ConstImageView v = n.view();
    std::vector<float> lengths;
    lengths.reserve(static_cast<std::size_t>(r.texels));
    for (int y = 0; y < v.height; ++y) {
        float* f = r.findings.view().row(y);
        for (int x = 0; x < v.width; ++x) {
            const float* p = v.row(y) + 3 * static_cast<std::ptrdiff_t>(x);
            const double a = p[0], b = p[1], c = p[2];
            int bits = 0;
            if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(c)) {
                bits |= 2;
                ++r.nonfinite;
            } else {
                const double len = std::sqrt(a * a + b * b + c * c);
                lengths.push_back(static_cast<float>(len));
                if (len < 1e-6) {
                    bits |= 1;
                    ++r.zero;
                } else {
                    if (c < 0) {
                        bits |= 4;
                        ++r.negative_z;
                    }
                    if (samples.channels != 2 && std::abs(len - 1.0) > r.unit_tolerance) {
                        bits |= 8;
                        ++r.non_unit;
                    }
                }
            }
            f[x] = static_cast<float>(bits);
        }
    }
    if (!lengths.empty()) {
        const auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
        std::nth_element(lengths.begin(), mid, lengths.end());
        r.median_length = *mid;
    }
    if (samples.channels == 2)
        r.kind = MapKind::two_channel;
    else if (r.median_length < 0.9 || r.median_length > 1.1)
        r.kind = MapKind::unnormalized;
    else
        r.kind = MapKind::unit_normals;
    r.curl_up = curl_rms(v, true);
    r.curl_down = curl_rms(v, false);
    const double lo = std::min(r.curl_up, r.curl_down), hi = std::max(r.curl_up, r.curl_down);
    r.y_guess = r.curl_up <= r.curl_down ? YConvention::up : YConvention::down;
    r.y_confidence = hi > 0 ? 1.0 - lo / hi : 0.0;
    return r;
}

}  // namespace bumpkit
