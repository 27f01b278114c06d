// RGB colour blocks (BC1; BC3's colour block is decoded here too). Errors
// are exact integers in units of (1/6)^2: 6 times every palette value of
// both modes (thirds and halves) is an integer.
#include <algorithm>
#include <array>
#include <cmath>

#include "bcn_internal.hpp"

namespace bumpkit::detail::bcn {
namespace {

struct Endpoints {
    int c[2][3] = {};  ///< 565 codes: [endpoint][r, g, b]
    bool three = false;
};

int expand(int code, int channel) noexcept {
    return channel == 1 ? expand6(code) : expand5(code);
}
int code_max(int channel) noexcept {
    return channel == 1 ? 63 : 31;
}

// Scaled palette (x6) of the endpoints; entry 3 of the 3-colour mode is black.
void palette6(const Endpoints& e, int p[4][3]) {
    for (int ch = 0; ch < 3; ++ch) {
        const int v0 = expand(e.c[0][ch], ch), v1 = expand(e.c[1][ch], ch);
        if (!e.three) {
            for (int t = 0; t <= 3; ++t)
                p[t][ch] = 2 * ((3 - t) * v0 + t * v1);
        } else {
            for (int t = 0; t <= 2; ++t)
                p[t][ch] = 3 * ((2 - t) * v0 + t * v1);
            p[3][ch] = 0;
        }
    }
}

std::uint32_t positions(const std::uint8_t rgb[48], const Endpoints& e, std::uint8_t t[16]) {
    int p[4][3];
    palette6(e, p);
    std::uint32_t total = 0;
    for (int k = 0; k < 16; ++k) {
        std::uint32_t best = 0xffffffffu;
        int bt = 0;
        for (int i = 0; i < 4; ++i) {
            std::uint32_t d = 0;
            for (int ch = 0; ch < 3; ++ch) {
                const int x = 6 * rgb[3 * k + ch] - p[i][ch];
                d += static_cast<std::uint32_t>(x * x);
            }
            if (d < best) {
                best = d;
                bt = i;
            }
        }
        t[k] = static_cast<std::uint8_t>(bt);
        total += best;
    }
    return total;
}

std::uint32_t eval(const std::uint8_t rgb[48], const Endpoints& e) {
    std::uint8_t t[16];
    return positions(rgb, e, t);
}

int quantize(double v, int channel) {
    const int m = code_max(channel);
    return std::clamp(static_cast<int>(std::lround(v * m / 255.0)), 0, m);
}

struct Best {
    Endpoints e;
    std::uint32_t err = 0xffffffffu;
};

bool consider(const std::uint8_t rgb[48], const Endpoints& e, Best& best) {
    const std::uint32_t err = eval(rgb, e);
    if (err < best.err) {
        best = {e, err};
        return true;
    }
    return false;
}

// Least-squares endpoints for the positions of `e` (both modes).
bool least_squares(const std::uint8_t rgb[48], const Endpoints& e, Endpoints& out) {
    std::uint8_t t[16];
    positions(rgb, e, t);
    const int steps = e.three ? 2 : 3;
    double aa = 0, ab = 0, bb = 0, av[3] = {}, bv[3] = {};
    for (int k = 0; k < 16; ++k) {
        if (e.three && t[k] == 3) continue;  // black
        const double w = t[k] / static_cast<double>(steps), u = 1.0 - w;
        aa += u * u;
        ab += u * w;
        bb += w * w;
        for (int ch = 0; ch < 3; ++ch) {
            av[ch] += u * rgb[3 * k + ch];
            bv[ch] += w * rgb[3 * k + ch];
        }
    }
    const double det = aa * bb - ab * ab;
    if (!(std::abs(det) > 1e-9)) return false;
    out.three = e.three;
    for (int ch = 0; ch < 3; ++ch) {
        out.c[0][ch] = quantize((av[ch] * bb - bv[ch] * ab) / det, ch);
        out.c[1][ch] = quantize((bv[ch] * aa - av[ch] * ab) / det, ch);
    }
    return true;
}

void refine(const std::uint8_t rgb[48], Best& best, int iterations) {
    for (int i = 0; i < iterations; ++i) {
        Endpoints next;
        if (!least_squares(rgb, best.e, next) || !consider(rgb, next, best)) return;
    }
}

void climb(const std::uint8_t rgb[48], Best& best, int rounds) {
    for (int r = 0; r < rounds; ++r) {
        const Best centre = best;
        for (int end = 0; end < 2; ++end)
            for (int ch = 0; ch < 3; ++ch)
                for (int d = -1; d <= 1; d += 2) {
                    Endpoints e = centre.e;
                    e.c[end][ch] = std::clamp(e.c[end][ch] + d, 0, code_max(ch));
                    consider(rgb, e, best);
                }
        if (best.err == centre.err) return;
    }
}

// Endpoints at the ends of the principal axis (power iteration on the
// covariance), inset by `inset` of the range.
Endpoints principal(const std::uint8_t rgb[48], double inset) {
    double mean[3] = {};
    for (int k = 0; k < 16; ++k)
        for (int ch = 0; ch < 3; ++ch)
            mean[ch] += rgb[3 * k + ch] / 16.0;
    double cov[3][3] = {};
    for (int k = 0; k < 16; ++k)
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                cov[i][j] += (rgb[3 * k + i] - mean[i]) * (rgb[3 * k + j] - mean[j]);
    double axis[3] = {1, 1, 1};
    for (int it = 0; it < 8; ++it) {
        double next[3] = {};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                next[i] += cov[i][j] * axis[j];
        const double n = std::max({std::abs(next[0]), std::abs(next[1]), std::abs(next[2])});
        if (!(n > 1e-12)) break;
        for (int i = 0; i < 3; ++i)
            axis[i] = next[i] / n;
    }
    double lo = 1e30, hi = -1e30;
    for (int k = 0; k < 16; ++k) {
        double d = 0;
        for (int ch = 0; ch < 3; ++ch)
            d += (rgb[3 * k + ch] - mean[ch]) * axis[ch];
        lo = std::min(lo, d);
        hi = std::max(hi, d);
    }
    const double n2 = axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2];
    const double in = (hi - lo) * inset;
    Endpoints e;
    for (int ch = 0; ch < 3; ++ch) {
        const double s = n2 > 0 ? axis[ch] / n2 : 0.0;
        e.c[0][ch] = quantize(mean[ch] + (hi - in) * s, ch);
        e.c[1][ch] = quantize(mean[ch] + (lo + in) * s, ch);
    }
    return e;
}

int pack565(const int c[3]) noexcept {
    return (c[0] << 11) | (c[1] << 5) | c[2];
}

void pack(const std::uint8_t rgb[48], Endpoints e, std::uint8_t out[8]) {
    std::uint8_t t[16];
    positions(rgb, e, t);
    int c0 = pack565(e.c[0]), c1 = pack565(e.c[1]);
    std::uint8_t code[16];
    if (!e.three) {
        const bool swap = c0 < c1;
        if (swap) std::swap(c0, c1);
        for (int k = 0; k < 16; ++k) {
            const int p = swap ? 3 - t[k] : t[k];
            code[k] = static_cast<std::uint8_t>(p == 0 ? 0 : p == 3 ? 1 : p + 1);
            if (c0 == c1) code[k] = 0;  // one colour (then read as 3 colours)
        }
    } else {
        const bool swap = c0 > c1;
        if (swap) std::swap(c0, c1);
        for (int k = 0; k < 16; ++k) {
            int p = t[k];
            if (p <= 2 && swap) p = 2 - p;
            code[k] = static_cast<std::uint8_t>(p == 0 ? 0 : p == 2 ? 1 : p == 1 ? 2 : 3);
        }
    }
    out[0] = static_cast<std::uint8_t>(c0 & 0xff);
    out[1] = static_cast<std::uint8_t>(c0 >> 8);
    out[2] = static_cast<std::uint8_t>(c1 & 0xff);
    out[3] = static_cast<std::uint8_t>(c1 >> 8);
    std::uint32_t bits = 0;
    for (int k = 0; k < 16; ++k)
        bits |= static_cast<std::uint32_t>(code[k]) << (2 * k);
    for (int i = 0; i < 4; ++i)
        out[4 + i] = static_cast<std::uint8_t>(bits >> (8 * i));
}

void endpoint_colours(const std::uint8_t block[8], int v0[3], int v1[3], bool& four) {
    const int c0 = block[0] | (block[1] << 8), c1 = block[2] | (block[3] << 8);
    v0[0] = expand5(c0 >> 11);
    v0[1] = expand6((c0 >> 5) & 63);
    v0[2] = expand5(c0 & 31);
    v1[0] = expand5(c1 >> 11);
    v1[1] = expand6((c1 >> 5) & 63);
    v1[2] = expand5(c1 & 31);
    four = c0 > c1;
}

}  // namespace

void bc1_encode_block(const std::uint8_t rgb[48], BcQuality quality, std::uint8_t out[8]) {
    Best best;
    if (quality == BcQuality::fast) {
        pack(rgb, principal(rgb, 1.0 / 16.0), out);
        return;
    }
    const int iterations = quality == BcQuality::best ? 8 : 2;
    const int rounds = quality == BcQuality::best ? 64 : 2;
    for (const bool three : {false, true}) {
        Best mode;
        Endpoints e = principal(rgb, 0.0);
        e.three = three;
        consider(rgb, e, mode);
        if (quality == BcQuality::best) {
            Endpoints inset = principal(rgb, 1.0 / 16.0);
            inset.three = three;
            consider(rgb, inset, mode);
        }
        refine(rgb, mode, iterations);
        climb(rgb, mode, rounds);
        if (quality == BcQuality::best) refine(rgb, mode, iterations);
        if (mode.err < best.err) best = mode;
    }
    pack(rgb, best.e, out);
}

void color_palette(const std::uint8_t block[8], bool four_always, double palette[4][3]) {
    int v0[3], v1[3];
    bool four = false;
    endpoint_colours(block, v0, v1, four);
    four = four || four_always;
    for (int ch = 0; ch < 3; ++ch) {
        palette[0][ch] = v0[ch];
        palette[1][ch] = v1[ch];
        if (four) {
            palette[2][ch] = (2.0 * v0[ch] + v1[ch]) / 3.0;
            palette[3][ch] = (v0[ch] + 2.0 * v1[ch]) / 3.0;
        } else {
            palette[2][ch] = (v0[ch] + v1[ch]) / 2.0;
            palette[3][ch] = 0.0;
        }
    }
}

void color_decode_block(const std::uint8_t block[8], bool four_always, std::uint8_t* out,
                        int stride) {
    // As OpenImageIO's DDS reader (bcdec): 565 fields to the nearest 8-bit
    // value of c / 31 and c / 63, interpolation truncated.
    const int c0 = block[0] | (block[1] << 8), c1 = block[2] | (block[3] << 8);
    const int v0[3] = {((c0 >> 11) * 527 + 23) >> 6, (((c0 >> 5) & 63) * 259 + 33) >> 6,
                       ((c0 & 31) * 527 + 23) >> 6};
    const int v1[3] = {((c1 >> 11) * 527 + 23) >> 6, (((c1 >> 5) & 63) * 259 + 33) >> 6,
                       ((c1 & 31) * 527 + 23) >> 6};
    const bool four = c0 > c1 || four_always;
    std::uint8_t p[4][3];
    for (int ch = 0; ch < 3; ++ch) {
        p[0][ch] = static_cast<std::uint8_t>(v0[ch]);
        p[1][ch] = static_cast<std::uint8_t>(v1[ch]);
        if (four) {
            p[2][ch] = static_cast<std::uint8_t>((2 * v0[ch] + v1[ch] + 1) / 3);
            p[3][ch] = static_cast<std::uint8_t>((v0[ch] + 2 * v1[ch] + 1) / 3);
        } else {
            p[2][ch] = static_cast<std::uint8_t>((v0[ch] + v1[ch]) / 2);
            p[3][ch] = 0;
        }
    }
    const std::uint32_t bits =
        static_cast<std::uint32_t>(block[4]) | (static_cast<std::uint32_t>(block[5]) << 8) |
        (static_cast<std::uint32_t>(block[6]) << 16) | (static_cast<std::uint32_t>(block[7]) << 24);
    for (int k = 0; k < 16; ++k) {
        const int i = static_cast<int>((bits >> (2 * k)) & 3);
        for (int ch = 0; ch < 3; ++ch)
            out[k * stride + ch] = p[i][ch];
    }
}

double bc1_block_error(const std::uint8_t rgb[48], const std::uint8_t block[8]) {
    double p[4][3];
    color_palette(block, false, p);
    const std::uint32_t bits =
        static_cast<std::uint32_t>(block[4]) | (static_cast<std::uint32_t>(block[5]) << 8) |
        (static_cast<std::uint32_t>(block[6]) << 16) | (static_cast<std::uint32_t>(block[7]) << 24);
    double e = 0;
    for (int k = 0; k < 16; ++k) {
        const int i = static_cast<int>((bits >> (2 * k)) & 3);
        for (int ch = 0; ch < 3; ++ch) {
            const double d = rgb[3 * k + ch] - p[i][ch];
            e += d * d;
        }
    }
    return e;
}

}  // namespace bumpkit::detail::bcn
