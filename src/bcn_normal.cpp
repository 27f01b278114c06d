// The normal-aware two-channel search (bc5, bc3n): candidate endpoint pairs
// of X and of Y (the per-channel best and its neighbours), every pairing
// scored by the rebuilt normals' angular cost, each texel taking the pair of
// palette entries whose rebuilt normal is nearest its own (not each
// channel's nearest value). Cost: sum over texels of 1 - cos(angle).
#include <algorithm>
#include <cmath>
#include <vector>

#include "bcn_internal.hpp"

namespace bumpkit::detail::bcn {
namespace {

struct Palette {
    int count = 0;
    double value[8] = {};  // 8-bit units, exact
};

Palette bc4_values(const Channel& c) {
    Palette p;
    if (!c.six) {
        p.count = 8;
        for (int t = 0; t <= 7; ++t)
            p.value[t] = ((7 - t) * c.a + t * c.b) / 7.0;
    } else {
        p.count = 8;
        for (int t = 0; t <= 5; ++t)
            p.value[t] = ((5 - t) * c.a + t * c.b) / 5.0;
        p.value[6] = 0.0;
        p.value[7] = 255.0;
    }
    return p;
}

Palette green_values(const Channel& c) {
    Palette p;
    p.count = 4;
    const int va = expand6(c.a), vb = expand6(c.b);
    for (int t = 0; t <= 3; ++t)
        p.value[t] = ((3 - t) * va + t * vb) / 3.0;
    return p;
}

struct Unit {
    double x, y, z;
};

Unit rebuild(double code_x, double code_y) {
    const double x = 2.0 * code_x / 255.0 - 1.0, y = 2.0 * code_y / 255.0 - 1.0;
    const double z = std::sqrt(std::max(0.0, 1.0 - x * x - y * y));
    const double n = std::sqrt(x * x + y * y + z * z);
    if (!(n > 0)) return {0, 0, 1};
    return {x / n, y / n, z / n};
}

// Cost of pairing px with py; the chosen positions go to tx, ty.
double pair_cost(const Unit ref[16], const Palette& px, const Palette& py, std::uint8_t tx[16],
                 std::uint8_t ty[16]) {
    Unit d[8][8];
    for (int i = 0; i < px.count; ++i)
        for (int j = 0; j < py.count; ++j)
            d[i][j] = rebuild(px.value[i], py.value[j]);
    double total = 0;
    for (int k = 0; k < 16; ++k) {
        double best = -2;
        int bi = 0, bj = 0;
        for (int i = 0; i < px.count; ++i)
            for (int j = 0; j < py.count; ++j) {
                const double c = ref[k].x * d[i][j].x + ref[k].y * d[i][j].y + ref[k].z * d[i][j].z;
                if (c > best) {
                    best = c;
                    bi = i;
                    bj = j;
                }
            }
        tx[k] = static_cast<std::uint8_t>(bi);
        ty[k] = static_cast<std::uint8_t>(bj);
        total += 1.0 - best;
    }
    return total;
}

}  // namespace

void normal_encode_block(const std::uint8_t xy[32], BcFormat format, BcQuality quality,
                         std::uint8_t out[16]) {
    std::uint8_t vx[16], vy[16];
    Unit ref[16];
    for (int k = 0; k < 16; ++k) {
        vx[k] = xy[2 * k];
        vy[k] = xy[2 * k + 1];
        ref[k] = rebuild(vx[k], vy[k]);
    }
    const int count = quality == BcQuality::best ? 9 : quality == BcQuality::normal ? 3 : 1;
    std::vector<Channel> cx, cy;
    bc4_candidates(vx, quality, cx, count);
    const bool bc3 = format == BcFormat::bc3n;
    if (bc3)
        green_candidates(vy, quality, cy, count);
    else
        bc4_candidates(vy, quality, cy, count);
    double best = 1e300;
    Channel bx, by;
    for (const Channel& x : cx) {
        const Palette px = bc4_values(x);
        for (const Channel& y : cy) {
            const Palette py = bc3 ? green_values(y) : bc4_values(y);
            Channel tx = x, ty = y;
            const double c = pair_cost(ref, px, py, tx.t, ty.t);
            if (c < best) {
                best = c;
                bx = tx;
                by = ty;
            }
        }
    }
    bc4_pack(bx, out);
    if (bc3)
        green_pack(by, out + 8);
    else
        bc4_pack(by, out + 8);
}

}  // namespace bumpkit::detail::bcn
