// Synthetic height maps. Deterministic: a fixed integer hash (not <random>
// distributions, whose output differs between standard libraries) seeds
// every pattern, and every pattern but `ramp` is periodic over the image.
#include "bumpkit/synth.hpp"

#include <algorithm>
#include <cmath>

namespace bumpkit {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

// splitmix64 finalizer: a well-mixed 64-bit hash of a 64-bit key.
std::uint64_t mix(std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

// Uniform in [0, 1) from (seed, a, b, c).
double hash01(std::uint32_t seed, std::uint64_t a, std::uint64_t b, std::uint64_t c = 0) {
    const std::uint64_t h = mix(mix(mix(seed ^ (a << 1)) ^ b) ^ (c * 0x632be59bd9b4e019ULL));
    return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

template <class F>
Image fill(const SynthOptions& o, F&& f) {
    Image img(o.width, o.height, 1);
    for (int y = 0; y < o.height; ++y)
        for (int x = 0; x < o.width; ++x)
            img.at(x, y, 0) = static_cast<float>(std::clamp(f(x + 0.5, y + 0.5), 0.0, 1.0));
    return img;
}

double bumps(const SynthOptions& o, double x, double y) {
    double h = 0.5;
    for (std::uint64_t i = 0; i < 5; ++i) {
        const double fx = 1 + std::floor(hash01(o.seed, i, 1) * 4);
        const double fy = 1 + std::floor(hash01(o.seed, i, 2) * 4);
        const double phase = hash01(o.seed, i, 3) * kTwoPi;
        h += 0.09 * std::sin(kTwoPi * (fx * x / o.width + fy * y / o.height) + phase);
    }
    return h;
}

double smooth(double t) {
    return t * t * (3.0 - 2.0 * t);
}

// Periodic value noise: `cells` lattice cells across each axis, wrapping.
double value_noise(const SynthOptions& o, double u, double v, int cells, std::uint64_t octave) {
    const double fx = u * cells, fy = v * cells;
    const double x0 = std::floor(fx), y0 = std::floor(fy);
    const double tx = smooth(fx - x0), ty = smooth(fy - y0);
    auto lattice = [&](double lx, double ly) {
        const auto ix = static_cast<std::uint64_t>(static_cast<long long>(lx) % cells);
        const auto iy = static_cast<std::uint64_t>(static_cast<long long>(ly) % cells);
        return hash01(o.seed, ix, iy, octave + 7);
    };
    const double a = lattice(x0, y0), b = lattice(x0 + 1, y0);
    const double c = lattice(x0, y0 + 1), d = lattice(x0 + 1, y0 + 1);
    return (a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty;
}

double noise(const SynthOptions& o, double x, double y) {
    double h = 0.0, amplitude = 0.5, total = 0.0;
    int cells = std::max(2, std::min(o.width, o.height) / 32);
    for (std::uint64_t octave = 0; octave < 4; ++octave) {
        h += amplitude * value_noise(o, x / o.width, y / o.height, cells, octave);
        total += amplitude;
        amplitude *= 0.5;
        cells *= 2;
    }
    return h / total;
}

double steep(const SynthOptions& o, double x, double y) {
    const int cells = std::max(1, std::min(o.width, o.height) / 64);
    const double cw = static_cast<double>(o.width) / cells,
                 ch = static_cast<double>(o.height) / cells;
    const int cx = static_cast<int>(x / cw), cy = static_cast<int>(y / ch);
    const double u = x / cw - cx - 0.5, v = y / ch - cy - 0.5;  // in [-0.5, 0.5)
    if ((cx + cy) % 2 == 0) return std::max(0.0, 1.0 - 2.2 * std::sqrt(u * u + v * v));  // cone
    return std::max(std::abs(u), std::abs(v)) < 0.3 ? 0.8 : 0.1;                         // plateau
}

double dome(const SynthOptions& o, double x, double y) {
    const double r = std::min(o.width, o.height) / 2.0;
    const double dx = x - o.width / 2.0, dy = y - o.height / 2.0;
    const double d2 = r * r - dx * dx - dy * dy;
    return d2 > 0.0 ? std::sqrt(d2) / r : 0.0;
}

}  // namespace

Image synth_height(const SynthOptions& o) {
    if (o.width <= 0 || o.height <= 0) return {};
    switch (o.pattern) {
    case HeightPattern::flat: return fill(o, [](double, double) { return 0.5; });
    case HeightPattern::ramp: return fill(o, [&](double x, double) { return x / o.width; });
    case HeightPattern::bumps: return fill(o, [&](double x, double y) { return bumps(o, x, y); });
    case HeightPattern::noise: return fill(o, [&](double x, double y) { return noise(o, x, y); });
    case HeightPattern::steep: return fill(o, [&](double x, double y) { return steep(o, x, y); });
    case HeightPattern::dome: return fill(o, [&](double x, double y) { return dome(o, x, y); });
    }
    return {};
}

}  // namespace bumpkit
