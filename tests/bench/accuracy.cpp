// bumpkit_accuracy: prints the accuracy tables of docs/accuracy.md
// (deterministic; rerun after any change to polar maps or tables).
//
// Polar storage: max / mean / p99 angular error of 400k normals uniform on
// the cap within 60 degrees of +Z, for every bit depth and b range, next to
// octahedral encoding at the same bits and plain unorm RGB.
// Tables: max sin/cos error and the shading error each size and
// interpolation causes (measure_lut_shading_error: diffuse, specular n=64
// and n=512, in 8-bit levels).
#include <cmath>
#include <cstdio>
#include <string>

#include "bumpkit/bumpkit.hpp"

using namespace bumpkit;

namespace {

constexpr double kPi = 3.14159265358979323846;

Image cap60(int n) {
    Image img(n, 1, 3);
    std::uint64_t s = 12345;
    auto next = [&] {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<double>(s >> 11) / 9007199254740992.0;
    };
    for (int i = 0; i < n; ++i) {
        const double z = 0.5 + 0.5 * next(), phi = 2 * kPi * next(), r = std::sqrt(1 - z * z);
        img.at(i, 0, 0) = static_cast<float>(r * std::cos(phi));
        img.at(i, 0, 1) = static_cast<float>(r * std::sin(phi));
        img.at(i, 0, 2) = static_cast<float>(z);
    }
    return img;
}

double octahedral_max(const Image& n, int bits) {
    const int max = (1 << bits) - 1;
    double worst = 0;
    for (int i = 0; i < n.width(); ++i) {
        const double v[3] = {n.at(i, 0, 0), n.at(i, 0, 1), n.at(i, 0, 2)};
        double u, w, d[3];
        octahedral_encode(v, u, w);
        octahedral_decode(decode_unorm(encode_unorm_reference(u, max), max),
                          decode_unorm(encode_unorm_reference(w, max), max), d);
        worst = std::max(worst, angle_between_deg(v, d));
    }
    return worst;
}

double rgb_max(const Image& n, int bits) {
    const int max = (1 << bits) - 1;
    double worst = 0;
    for (int i = 0; i < n.width(); ++i) {
        const double v[3] = {n.at(i, 0, 0), n.at(i, 0, 1), n.at(i, 0, 2)};
        double d[3];
        for (int c = 0; c < 3; ++c)
            d[c] = decode_unorm(encode_unorm_reference(v[c], max), max);
        worst = std::max(worst, angle_between_deg(v, d));
    }
    return worst;
}

}  // namespace

int main() {
    const Image n = cap60(400000);
    std::printf("### Polar map storage error (normals within 60 deg of +Z, degrees)\n\n");
    std::printf(
        "| bits per angle | b range 180: max | mean | p99 | b range 360: max | mean | p99 | "
        "octahedral, same bits: max |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|\n");
    for (PolarBits bits :
         {PolarBits::b8, PolarBits::b10, PolarBits::b12, PolarBits::b16, PolarBits::f32}) {
        PolarReport h, f;
        for (BRange range : {BRange::half, BRange::full}) {
            PolarOptions o;
            o.bits = bits;
            o.b_range = range;
            PolarMap m;
            if (!normals_to_polar(n.view(), o, m, range == BRange::half ? &h : &f)) return 1;
        }
        const std::string octa = bits == PolarBits::f32 ? "-" : [&] {
            char b[32];
            std::snprintf(
                b, sizeof b, "%.4g",
                octahedral_max(n, PolarLayout{bits, BRange::half, YConvention::up}.code_bits()));
            return std::string(b);
        }();
        std::printf("| %s | %.4g | %.4g | %.4g | %.4g | %.4g | %.4g | %s |\n",
                    std::string(to_string(bits)).c_str(), h.max_deg, h.mean_deg, h.p99_deg,
                    f.max_deg, f.mean_deg, f.p99_deg, octa.c_str());
    }
    std::printf(
        "\nUnorm RGB for comparison: 8 bits per channel %.4g deg, 16 bits %.4g deg (max).\n\n",
        rgb_max(n, 8), rgb_max(n, 16));

    std::printf("### Sin/cos tables: value error and the shading error it causes\n\n");
    std::printf(
        "| size K | lookup | max sin/cos error | stated bound | diffuse (8-bit levels) | specular "
        "n=64 | specular n=512 | max \\| \\|L'\\| - 1 \\| |\n");
    std::printf("|---:|---|---:|---:|---:|---:|---:|---:|\n");
    for (int k : {256, 1024, 4096, 16384, 65536})
        for (LutInterp interp : {LutInterp::nearest, LutInterp::linear}) {
            const SinCosTable t = SinCosTable::make(k).value();
            const LutShadingError e512 = measure_lut_shading_error(t, interp, 512.0);
            const LutShadingError e64 = measure_lut_shading_error(t, interp, 64.0);
            std::printf("| %d | %s | %.3g | %.3g | %.3g | %.3g | %.3g | %.2g |\n", k,
                        std::string(to_string(interp)).c_str(), e512.sin_cos_max,
                        t.error_bound(interp), e512.diffuse_levels, e64.specular_levels,
                        e512.specular_levels, e512.unit_length_error);
        }
    return 0;
}
