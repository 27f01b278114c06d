// The float64 reference of mip_chain: every destination texel summed over
// the 2D product of its taps, one at a time, in double (see mip.hpp).
#include <algorithm>
#include <cmath>

#include "bumpkit/mip.hpp"
#include "mip_internal.hpp"

namespace bumpkit {
namespace {

// Index of texel (x, y) of a packed 3-channel image `width` wide.
std::size_t at3(int x, int y, int width) {
    return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
            static_cast<std::size_t>(x)) *
           3;
}

}  // namespace

Status mip_chain_reference(ConstImageView in, const MipOptions& o, MipChain& out) {
    if (in.empty() || in.channels < 3)
        return Status::error(ErrorCode::input, "mip", "",
                             "needs a normal map with 3 or more channels");
    if (Status s = validate_mip_options(o, in.width, in.height); !s) return s;
    out = MipChain{};
    const int count = detail::levels_to_make(o, in.width, in.height);
    out.levels.resize(static_cast<std::size_t>(count));
    int w = in.width, h = in.height;
    std::vector<double> avg(at3(0, h, w));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float* p = in.row(y) + static_cast<std::ptrdiff_t>(x) * in.channels;
            double* v = &avg[at3(x, y, w)];
            v[0] = p[0];
            v[1] = p[1];
            v[2] = p[2];
            if (detail::make_unit(v[0], v[1], v[2])) ++out.replaced;
        }
    for (int k = 0; k < count; ++k) {
        if (k > 0) {
            const int dw = std::max(1, w / 2), dh = std::max(1, h / 2);
            const detail::MipTaps tx = detail::all_mip_taps(o, o.edge.x, w, dw);
            const detail::MipTaps ty = detail::all_mip_taps(o, o.edge.y, h, dh);
            std::vector<double> next(at3(0, dh, dw), 0.0);
            for (int j = 0; j < dh; ++j)
                for (int i = 0; i < dw; ++i) {
                    double* d = &next[at3(i, j, dw)];
                    for (int b = ty.start[static_cast<std::size_t>(j)];
                         b < ty.start[static_cast<std::size_t>(j) + 1]; ++b)
                        for (int a = tx.start[static_cast<std::size_t>(i)];
                             a < tx.start[static_cast<std::size_t>(i) + 1]; ++a) {
                            const MipTap& ta = tx.taps[static_cast<std::size_t>(a)];
                            const MipTap& tb = ty.taps[static_cast<std::size_t>(b)];
                            const double* s = &avg[at3(ta.index, tb.index, w)];
                            for (int c = 0; c < 3; ++c)
                                d[c] += ta.weight * tb.weight * s[c];
                        }
                }
            avg = std::move(next);
            w = dw;
            h = dh;
        }
        MipLevel& level = out.levels[static_cast<std::size_t>(k)];
        level.normals = Image(w, h, 3);
        level.length = Image(w, h, 1);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                double v[3];
                std::copy_n(&avg[at3(x, y, w)], 3, v);
                const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
                detail::make_unit(v[0], v[1], v[2]);
                for (int c = 0; c < 3; ++c)
                    level.normals.at(x, y, c) = static_cast<float>(v[c]);
                level.length.at(x, y, 0) =
                    static_cast<float>(k == 0 ? 1.0 : std::clamp(len, 0.0, 1.0));
            }
        detail::level_stats(level);
    }
    return {};
}

}  // namespace bumpkit
