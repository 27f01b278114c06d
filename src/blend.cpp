// Blending detail normals onto base normals (formulas in blend.hpp): one
// kernel body, compiled for float32 (baseline and AVX2, picked at run time)
// and float64 (the reference).
#include "bumpkit/blend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "parallel.hpp"
#include "short_vectors.hpp"
#include "simd.hpp"

namespace bumpkit {
namespace {

// Normalizes (x, y, z); zero, NaN and Inf become +Z. Branch-free, so the
// float loop vectorizes.
template <class T>
BUMPKIT_INLINE void unit(T& x, T& y, T& z) {
    detail::rescale_short(x, y, z);
    const T len2 = x * x + y * y + z * z;
    const bool ok = len2 > T(1e-30) && len2 <= std::numeric_limits<T>::max();
    const T inv = ok ? T(1) / std::sqrt(len2) : T(0);
    x = ok ? x * inv : T(0);
    y = ok ? y * inv : T(0);
    z = ok ? z * inv : T(1);
}

template <class T, BlendMode M>
BUMPKIT_INLINE void blend_row(const float* base, int bc, const float* detail, int dc, int width,
                              T strength, float* out) {
    for (int x = 0; x < width; ++x) {
        T bx = static_cast<T>(base[x * bc]), by = static_cast<T>(base[x * bc + 1]),
          bz = static_cast<T>(base[x * bc + 2]);
        T dx = static_cast<T>(detail[x * dc]), dy = static_cast<T>(detail[x * dc + 1]),
          dz = static_cast<T>(detail[x * dc + 2]);
        unit(bx, by, bz);
        unit(dx, dy, dz);
        dx *= strength;
        dy *= strength;
        unit(dx, dy, dz);
        T rx, ry, rz;
        if constexpr (M == BlendMode::rnm) {
            // t = b + (0,0,1), u = d * (-1,-1,1), r = t * dot(t,u) / t.z - u.
            // t.z = 1 + b.z cancels for a base near -Z (1 + b.z ~ a^2 / 2 at
            // a angle a from -Z): there it is (b.x^2 + b.y^2) / (1 - b.z),
            // the same value for a unit b, from terms that do not cancel, so
            // a base 0.01 degree from -Z blends as accurately as any other.
            // It is 0 only for a base pointing straight down (where the
            // rotation is undefined): the smallest normal T keeps k finite.
            const T t_up = bz + T(1);
            const T t_down = (bx * bx + by * by) / (T(1) - bz);
            const T tz = std::max(bz < T(0) ? t_down : t_up, std::numeric_limits<T>::min());
            const T k = (-bx * dx - by * dy + tz * dz) / tz;
            rx = bx * k + dx;
            ry = by * k + dy;
            rz = tz * k - dz;
        } else if constexpr (M == BlendMode::udn) {
            rx = bx + dx, ry = by + dy, rz = bz;
        } else if constexpr (M == BlendMode::whiteout) {
            rx = bx + dx, ry = by + dy, rz = bz * dz;
        } else {
            rx = bx + dx, ry = by + dy, rz = bz + dz;
        }
        unit(rx, ry, rz);
        out[3 * x] = static_cast<float>(rx);
        out[3 * x + 1] = static_cast<float>(ry);
        out[3 * x + 2] = static_cast<float>(rz);
    }
}

// Which detail texel a base texel reads: tiled nearest lookup, per axis
// (identity when the sizes match and the count is 1).
struct Tiling {
    bool identity = true;
    std::vector<int> column;  ///< detail x of each base x
    double scale_v = 1;       ///< detail rows per base row
    int detail_h = 1;

    int detail_row(int y) const {
        if (identity) return y;
        const auto i = static_cast<long long>(std::floor((y + 0.5) * scale_v));
        return static_cast<int>(((i % detail_h) + detail_h) % detail_h);
    }
};

Tiling make_tiling(ConstImageView b, ConstImageView d, double u, double v) {
    Tiling t;
    t.detail_h = d.height;
    t.identity = b.width == d.width && b.height == d.height && u == 1 && v == 1;
    if (t.identity) return t;
    t.scale_v = v * d.height / b.height;
    t.column.resize(static_cast<std::size_t>(b.width));
    const double scale_u = u * d.width / b.width;
    for (int x = 0; x < b.width; ++x) {
        const auto i = static_cast<long long>(std::floor((x + 0.5) * scale_u));
        t.column[static_cast<std::size_t>(x)] =
            static_cast<int>(((i % d.width) + d.width) % d.width);
    }
    return t;
}

template <class T>
BUMPKIT_INLINE void blend_rows(ConstImageView b, ConstImageView d, const Tiling& tiling,
                               BlendMode mode, T s, ImageView o, int y0, int y1) {
    std::vector<float> tiled;  // the detail row under the base row (tiling)
    if (!tiling.identity) tiled.resize(static_cast<std::size_t>(b.width) * 3);
    for (int y = y0; y < y1; ++y) {
        const float* br = b.row(y);
        const float* dr = d.row(tiling.detail_row(y));
        int dc = d.channels;
        if (!tiling.identity) {
            for (int x = 0; x < b.width; ++x) {
                const float* px =
                    dr + static_cast<std::ptrdiff_t>(tiling.column[static_cast<std::size_t>(x)]) *
                             d.channels;
                float* q = tiled.data() + static_cast<std::ptrdiff_t>(x) * 3;
                q[0] = px[0], q[1] = px[1], q[2] = px[2];
            }
            dr = tiled.data();
            dc = 3;
        }
        float* orow = o.row(y);
        switch (mode) {
        case BlendMode::rnm:
            blend_row<T, BlendMode::rnm>(br, b.channels, dr, dc, b.width, s, orow);
            break;
        case BlendMode::udn:
            blend_row<T, BlendMode::udn>(br, b.channels, dr, dc, b.width, s, orow);
            break;
        case BlendMode::whiteout:
            blend_row<T, BlendMode::whiteout>(br, b.channels, dr, dc, b.width, s, orow);
            break;
        case BlendMode::linear:
            blend_row<T, BlendMode::linear>(br, b.channels, dr, dc, b.width, s, orow);
            break;
        }
    }
}

BUMPKIT_TARGET_AVX2 void blend_rows_avx2(ConstImageView b, ConstImageView d, const Tiling& t,
                                         BlendMode mode, float s, ImageView o, int y0, int y1) {
    blend_rows<float>(b, d, t, mode, s, o, y0, y1);
}

void blend_rows_baseline(ConstImageView b, ConstImageView d, const Tiling& t, BlendMode mode,
                         float s, ImageView o, int y0, int y1) {
    blend_rows<float>(b, d, t, mode, s, o, y0, y1);
}

std::string size_text(ConstImageView v) {
    return std::to_string(v.width) + "x" + std::to_string(v.height);
}

// The tile counts: given, or automatic (equal sizes: 1; whole multiples:
// base / detail per axis).
Result<std::pair<double, double>> tile_counts(ConstImageView b, ConstImageView d,
                                              const BlendOptions& o) {
    double u = o.detail_tile_u, v = o.detail_tile_v;
    for (double t : {u, v})
        if (!(t >= 0 && t <= kMaxDetailTile))
            return Status::error(
                ErrorCode::usage, "blend", "",
                "BlendOptions::detail_tile_u/v: repeat counts must be in (0, 65536]");
    if (u > 0 && v > 0) return std::pair{u, v};
    if (b.width % d.width != 0 || b.height % d.height != 0)
        return Status::error(ErrorCode::input, "blend", "",
                             "base is " + size_text(b) + ", detail " + size_text(d) +
                                 ": the base's size is no whole multiple of the detail's; give "
                                 "BlendOptions::detail_tile_u/v to tile it");
    if (u == 0) u = b.width / d.width;
    if (v == 0) v = b.height / d.height;
    return std::pair{u, v};
}

Status check(ConstImageView base, ConstImageView detail, const BlendOptions& o) {
    if (base.channels < 3 || detail.channels < 3)
        return Status::error(ErrorCode::input, "blend", "", "needs 3-channel normals");
    if (!(o.detail_strength >= 0.0 && o.detail_strength <= kMaxDetailStrength))
        return Status::error(ErrorCode::usage, "blend", "", "detail strength out of range");
    return {};
}

}  // namespace

Status blend_normals(ConstImageView base, ConstImageView detail, const BlendOptions& o,
                     Image& out) {
    if (Status s = check(base, detail, o); !s) return s;
    auto tiles = tile_counts(base, detail, o);
    if (!tiles) return tiles.status();
    const Tiling tiling = make_tiling(base, detail, tiles.value().first, tiles.value().second);
    out = Image::uninitialized(base.width, base.height, 3);
    const ImageView ov = out.view();
    const auto s = static_cast<float>(o.detail_strength);
    const bool avx2 = detail::use_avx2(o.exec.simd);
    detail::parallel_rows(base.height, base.width, resolve_threads(o.exec.threads),
                          [&](int y0, int y1) {
                              if (avx2)
                                  blend_rows_avx2(base, detail, tiling, o.mode, s, ov, y0, y1);
                              else
                                  blend_rows_baseline(base, detail, tiling, o.mode, s, ov, y0, y1);
                          });
    return {};
}

Status blend_normals_reference(ConstImageView base, ConstImageView detail, const BlendOptions& o,
                               Image& out) {
    if (Status s = check(base, detail, o); !s) return s;
    auto tiles = tile_counts(base, detail, o);
    if (!tiles) return tiles.status();
    const Tiling tiling = make_tiling(base, detail, tiles.value().first, tiles.value().second);
    out = Image(base.width, base.height, 3);
    blend_rows<double>(base, detail, tiling, o.mode, o.detail_strength, out.view(), 0, base.height);
    return {};
}

}  // namespace bumpkit
