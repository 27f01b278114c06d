// Blending detail normals onto base normals (formulas in blend.hpp): one
// kernel body, compiled for float32 (baseline and AVX2, picked at run time)
// and float64 (the reference).
#include "bumpkit/blend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "parallel.hpp"
#include "simd.hpp"

namespace bumpkit {
namespace {

// Normalizes (x, y, z); zero, NaN and Inf become +Z. Branch-free, so the
// float loop vectorizes.
template <class T>
BUMPKIT_INLINE void unit(T& x, T& y, T& z) {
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
            // t.z = 1 + b.z is 0 only for a base pointing straight down.
            const T tz = std::max(bz + T(1), T(1e-6));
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

template <class T>
BUMPKIT_INLINE void blend_rows(ConstImageView b, ConstImageView d, BlendMode mode, T s, ImageView o,
                               int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
        const float *br = b.row(y), *dr = d.row(y);
        float* orow = o.row(y);
        switch (mode) {
        case BlendMode::rnm:
            blend_row<T, BlendMode::rnm>(br, b.channels, dr, d.channels, b.width, s, orow);
            break;
        case BlendMode::udn:
            blend_row<T, BlendMode::udn>(br, b.channels, dr, d.channels, b.width, s, orow);
            break;
        case BlendMode::whiteout:
            blend_row<T, BlendMode::whiteout>(br, b.channels, dr, d.channels, b.width, s, orow);
            break;
        case BlendMode::linear:
            blend_row<T, BlendMode::linear>(br, b.channels, dr, d.channels, b.width, s, orow);
            break;
        }
    }
}

BUMPKIT_TARGET_AVX2 void blend_rows_avx2(ConstImageView b, ConstImageView d, BlendMode mode,
                                         float s, ImageView o, int y0, int y1) {
    blend_rows<float>(b, d, mode, s, o, y0, y1);
}

void blend_rows_baseline(ConstImageView b, ConstImageView d, BlendMode mode, float s, ImageView o,
                         int y0, int y1) {
    blend_rows<float>(b, d, mode, s, o, y0, y1);
}

Status check(ConstImageView base, ConstImageView detail, const BlendOptions& o) {
    if (base.channels < 3 || detail.channels < 3)
        return Status::error(ErrorCode::input, "blend", "", "needs 3-channel normals");
    if (base.width != detail.width || base.height != detail.height)
        return Status::error(ErrorCode::input, "blend", "",
                             "base is " + std::to_string(base.width) + "x" +
                                 std::to_string(base.height) + ", detail " +
                                 std::to_string(detail.width) + "x" +
                                 std::to_string(detail.height) + ": sizes must match");
    if (!(o.detail_strength >= 0.0 && o.detail_strength <= kMaxDetailStrength))
        return Status::error(ErrorCode::usage, "blend", "", "detail strength out of range");
    return {};
}

}  // namespace

Status blend_normals(ConstImageView base, ConstImageView detail, const BlendOptions& o,
                     Image& out) {
    if (Status s = check(base, detail, o); !s) return s;
    out = Image::uninitialized(base.width, base.height, 3);
    const ImageView ov = out.view();
    const auto s = static_cast<float>(o.detail_strength);
    const bool avx2 = detail::use_avx2(o.exec.simd);
    detail::parallel_rows(base.height, base.width, resolve_threads(o.exec.threads),
                          [&](int y0, int y1) {
                              if (avx2)
                                  blend_rows_avx2(base, detail, o.mode, s, ov, y0, y1);
                              else
                                  blend_rows_baseline(base, detail, o.mode, s, ov, y0, y1);
                          });
    return {};
}

Status blend_normals_reference(ConstImageView base, ConstImageView detail, const BlendOptions& o,
                               Image& out) {
    if (Status s = check(base, detail, o); !s) return s;
    out = Image(base.width, base.height, 3);
    blend_rows<double>(base, detail, o.mode, o.detail_strength, out.view(), 0, base.height);
    return {};
}

}  // namespace bumpkit
