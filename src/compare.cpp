#include "bumpkit/compare.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace bumpkit {
namespace {

constexpr double kRadToDeg = 57.295779513082320876798;

// Signed components as decode_normals gives them (3 channels, Y-up).
Result<Image> decoded(const CompareInput& in) {
    Image out;
    if (Status s = decode_normals(in.samples, in.type, in.decode, out); !s) return s;
    return out;
}

double length_of(const float* p) {
    const double x = p[0], y = p[1], z = p[2];
    return std::sqrt(x * x + y * y + z * z);
}

bool valid(double len) {
    return std::isfinite(len) && len > 0.0;
}

// atan2(|a x b|, a . b): accurate at small and large angles alike.
double angle_deg(const float* a, const float* b) {
    const double ax = a[0], ay = a[1], az = a[2], bx = b[0], by = b[1], bz = b[2];
    const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
    return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) *
           kRadToDeg;
}

Result<CompareResult> compare_normals(const CompareInput& a, const CompareInput& b) {
    auto na = decoded(a);
    if (!na) return na.status();
    auto nb = decoded(b);
    if (!nb) return nb.status();
    const ConstImageView va = na.value().view(), vb = nb.value().view();
    CompareResult r;
    r.as = CompareAs::normals;
    r.heatmap = Image(va.width, va.height, 1);
    std::vector<float> all;
    all.reserve(static_cast<std::size_t>(va.width) * static_cast<std::size_t>(va.height));
    double sum = 0, sum2 = 0;
    for (int y = 0; y < va.height; ++y) {
        float* heat = r.heatmap.view().row(y);
        for (int x = 0; x < va.width; ++x) {
            const float* pa = va.row(y) + 3 * static_cast<std::ptrdiff_t>(x);
            const float* pb = vb.row(y) + 3 * static_cast<std::ptrdiff_t>(x);
            const bool ok_a = valid(length_of(pa)), ok_b = valid(length_of(pb));
            if (!ok_a || !ok_b) {
                ++r.angular.skipped;
                heat[x] = ok_a == ok_b ? 0.0f : 180.0f;
                continue;
            }
            const double d = angle_deg(pa, pb);
            heat[x] = static_cast<float>(d);
            r.angular.max_deg = std::max(r.angular.max_deg, d);
            sum += d;
            sum2 += d * d;
            all.push_back(static_cast<float>(d));
        }
    }
    r.angular.texels = static_cast<long>(all.size());
    if (!all.empty()) {
        const double n = static_cast<double>(all.size());
        r.angular.mean_deg = sum / n;
        r.angular.rms_deg = std::sqrt(sum2 / n);
        const auto k = static_cast<std::ptrdiff_t>((n - 1.0) * 0.99);
        std::nth_element(all.begin(), all.begin() + k, all.end());
        r.angular.p99_deg = all[static_cast<std::size_t>(k)];
    }
    return r;
}

Result<CompareResult> compare_samples(const CompareInput& a, const CompareInput& b) {
    const ConstImageView va = a.samples, vb = b.samples;
    if (va.channels != vb.channels)
        return Status::error(
            ErrorCode::input, "compare", "",
            std::to_string(va.channels) + " channels against " + std::to_string(vb.channels));
    CompareResult r;
    r.as = CompareAs::image;
    r.heatmap = Image(va.width, va.height, 1);
    const int c = va.channels;
    std::vector<double> sum(static_cast<std::size_t>(c)), sum2(static_cast<std::size_t>(c));
    r.channels.assign(static_cast<std::size_t>(c), {});
    for (int y = 0; y < va.height; ++y) {
        float* heat = r.heatmap.view().row(y);
        for (int x = 0; x < va.width; ++x) {
            double worst = 0;
            for (int k = 0; k < c; ++k) {
                const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(x) * c + k;
                double d = std::abs(double{va.row(y)[i]} - double{vb.row(y)[i]}) * 255.0;
                if (!std::isfinite(d)) d = va.row(y)[i] == vb.row(y)[i] ? 0.0 : 1e30;  // inf vs inf
                auto& e = r.channels[static_cast<std::size_t>(k)];
                e.max_levels = std::max(e.max_levels, d);
                sum[static_cast<std::size_t>(k)] += d;
                sum2[static_cast<std::size_t>(k)] += d * d;
                worst = std::max(worst, d);
            }
            heat[x] = static_cast<float>(std::min(worst, 1e30));
        }
    }
    const double n = static_cast<double>(va.width) * static_cast<double>(va.height);
    for (int k = 0; k < c; ++k) {
        auto& e = r.channels[static_cast<std::size_t>(k)];
        e.mean_levels = sum[static_cast<std::size_t>(k)] / n;
        e.rms_levels = std::sqrt(sum2[static_cast<std::size_t>(k)] / n);
        r.max_levels = std::max(r.max_levels, e.max_levels);
    }
    return r;
}

}  // namespace

bool looks_like_normal_map(const CompareInput& in) {
    const int c = in.samples.channels;
    if (!(c == 3 || c == 4 || (c == 2 && in.decode.reconstruct_z))) return false;
    auto n = decoded(in);
    if (!n) return false;
    const ConstImageView v = n.value().view();
    std::vector<float> lengths;
    const int step = std::max(1, v.width * v.height / 65536);  // a sample is enough
    for (long i = 0; i < static_cast<long>(v.width) * v.height; i += step) {
        const int y = static_cast<int>(i / v.width), x = static_cast<int>(i % v.width);
        const double len = length_of(v.row(y) + 3 * static_cast<std::ptrdiff_t>(x));
        if (std::isfinite(len)) lengths.push_back(static_cast<float>(len));
    }
    if (lengths.empty()) return false;
    const auto mid = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 2);
    std::nth_element(lengths.begin(), mid, lengths.end());
    return *mid >= 0.75f && *mid <= 1.25f;
}

Result<CompareResult> compare_images(const CompareInput& a, const CompareInput& b, CompareAs as) {
    if (a.samples.width != b.samples.width || a.samples.height != b.samples.height)
        return Status::error(ErrorCode::input, "compare", "",
                             "sizes differ: " + std::to_string(a.samples.width) + "x" +
                                 std::to_string(a.samples.height) + " against " +
                                 std::to_string(b.samples.width) + "x" +
                                 std::to_string(b.samples.height));
    if (as == CompareAs::automatic)
        as = looks_like_normal_map(a) && looks_like_normal_map(b) ? CompareAs::normals
                                                                  : CompareAs::image;
    return as == CompareAs::normals ? compare_normals(a, b) : compare_samples(a, b);
}

}  // namespace bumpkit
