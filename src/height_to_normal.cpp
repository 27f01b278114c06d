// Height map -> normal map: the fast path.
//
// Based on: separable gradient filters evaluated with a rolling set of input
// rows (DirectXTex ComputeNMap keeps a row window the same way). Per output
// row: a vertical pass over 2R+1 input rows gives the smoothed row S and the
// derived row D, both padded by R texels whose values the edge mode decides,
// so the horizontal pass and the normalize-and-encode pass have no branches.
// Rows are independent, so the result does not depend on the thread count.
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "height_kernels.hpp"
#include "parallel.hpp"
#include "simd.hpp"

namespace bumpkit {
namespace {

using detail::kMaxKernelRadius;

constexpr int kTaps = 2 * kMaxKernelRadius + 1;

struct TermF {
    int radius = 1;
    float smooth[kTaps] = {};
    float derive[kTaps] = {};
    float weight = 1.0f;
};

// Everything a row task needs, fixed before the parallel loop.
struct Plan {
    ConstImageView height;       // one channel
    ConstImageView source;       // the original input (alpha lives here)
    int alpha = -1;              // alpha channel in source, -1 = no alpha output
    EdgeMode edge = EdgeMode::wrap;
    float kx = 1.0f, ky = 1.0f;  // n = normalize(-kx gx, ky gy, 1)
    std::vector<TermF> terms;
    int max_radius = 1;
};

struct Scratch {
    std::vector<float> s, d, gx, gy;
    explicit Scratch(const Plan& p)
        : s(static_cast<std::size_t>(p.height.width + 2 * p.max_radius)),
          d(s.size()),
          gx(static_cast<std::size_t>(p.height.width)),
          gy(gx.size()) {}
};

// Vertical pass for one term: S = sum smooth[j] * row[j], D = sum derive[j] * row[j].
template <int R>
BUMPKIT_INLINE void vertical(const float* const* rows, const TermF& t, int w,
                             float* __restrict s, float* __restrict d) {
    const float* sm = t.smooth + (kMaxKernelRadius - R);
    const float* de = t.derive + (kMaxKernelRadius - R);
    for (int x = 0; x < w; ++x) {
        float as = 0.0f, ad = 0.0f;
        for (int j = 0; j < 2 * R + 1; ++j) {
            const float v = rows[j][x];
            as += sm[j] * v;
            ad += de[j] * v;
        }
        s[x] = as;
        d[x] = ad;
    }
}

// Horizontal pass: gx (+)= weight * derive (x) S, gy (+)= weight * smooth (x) D.
// s and d point at the padded buffers' element -R.
template <int R, bool Accumulate>
BUMPKIT_INLINE void horizontal(const float* __restrict s, const float* __restrict d,
                               const TermF& t, int w, float* __restrict gx,
                               float* __restrict gy) {
    const float* sm = t.smooth + (kMaxKernelRadius - R);
    const float* de = t.derive + (kMaxKernelRadius - R);
    const float wt = t.weight;
    for (int x = 0; x < w; ++x) {
        float ax = 0.0f, ay = 0.0f;
        for (int k = 0; k < 2 * R + 1; ++k) {
            ax += de[k] * s[x + k];
            ay += sm[k] * d[x + k];
        }
        if constexpr (Accumulate) {
            gx[x] += wt * ax;
            gy[x] += wt * ay;
        } else {
            gx[x] = wt * ax;
            gy[x] = wt * ay;
        }
    }
}

// Fill the R texels of padding on both sides of a padded row per the edge mode.
BUMPKIT_INLINE void pad_row(float* padded, int w, int r, EdgeMode edge) {
    float* row = padded + r;
    for (int i = 1; i <= r; ++i) {
        row[-i] = row[detail::resolve_edge(-i, w, edge)];
        row[w - 1 + i] = row[detail::resolve_edge(w - 1 + i, w, edge)];
    }
}

template <int R>
BUMPKIT_INLINE void term_row(const Plan& p, const TermF& t, int y, Scratch& sc, bool first) {
    const int w = p.height.width;
    std::array<const float*, static_cast<std::size_t>(2 * R + 1)> rows;
    for (int j = 0; j < 2 * R + 1; ++j)
        rows[static_cast<std::size_t>(j)] =
            p.height.row(detail::resolve_edge(y + j - R, p.height.height, p.edge));
    float* s = sc.s.data() + (p.max_radius - R);
    float* d = sc.d.data() + (p.max_radius - R);
    vertical<R>(rows.data(), t, w, s + R, d + R);
    pad_row(s, w, R, p.edge);
    pad_row(d, w, R, p.edge);
    if (first)
        horizontal<R, false>(s, d, t, w, sc.gx.data(), sc.gy.data());
    else
        horizontal<R, true>(s, d, t, w, sc.gx.data(), sc.gy.data());
}

// Stored sample of a signed component (T integer: unorm code; float: as is).
template <class T>
BUMPKIT_INLINE T encode(float n) {
    if constexpr (std::is_same_v<T, float>) {
        return n;
    } else {
        constexpr float max = sizeof(T) == 1 ? 255.0f : 65535.0f;
        // round((n * 0.5 + 0.5) * max), halves up; clamp guards |n| > 1 by an ulp.
        float v = n * (0.5f * max) + (0.5f * max + 0.5f);
        v = v < 0.0f ? 0.0f : (v > max ? max : v);
        return static_cast<T>(static_cast<int>(v));
    }
}

template <class T>
BUMPKIT_INLINE T encode_alpha(float a) {
    if constexpr (std::is_same_v<T, float>) {
        return a;
    } else {
        constexpr float max = sizeof(T) == 1 ? 255.0f : 65535.0f;
        float v = a * max + 0.5f;
        v = v < 0.0f ? 0.0f : (v > max ? max : v);
        return static_cast<T>(static_cast<int>(v));
    }
}

template <class T, int C>
BUMPKIT_INLINE void finalize_row(const Plan& p, const Scratch& sc, int y, T* __restrict out) {
    const int w = p.height.width;
    const float* gx = sc.gx.data();
    const float* gy = sc.gy.data();
    const float kx = -p.kx, ky = p.ky;
    for (int x = 0; x < w; ++x) {
        const float nx = kx * gx[x];
        const float ny = ky * gy[x];
        const float inv = 1.0f / std::sqrt(nx * nx + ny * ny + 1.0f);
        out[C * x + 0] = encode<T>(nx * inv);
        out[C * x + 1] = encode<T>(ny * inv);
        out[C * x + 2] = encode<T>(inv);
    }
    if constexpr (C == 4) {
        const float* src = p.source.row(y) + p.alpha;
        const auto stride = static_cast<std::ptrdiff_t>(p.source.channels);
        for (int x = 0; x < w; ++x) out[4 * x + 3] = encode_alpha<T>(src[x * stride]);
    }
}

template <class T, int C>
BUMPKIT_INLINE void rows_impl(const Plan& p, int y0, int y1, T* out, std::ptrdiff_t out_stride) {
    Scratch sc(p);
    for (int y = y0; y < y1; ++y) {
        bool first = true;
        for (const TermF& t : p.terms) {
            switch (t.radius) {
            case 1: term_row<1>(p, t, y, sc, first); break;
            case 2: term_row<2>(p, t, y, sc, first); break;
            case 3: term_row<3>(p, t, y, sc, first); break;
            default: term_row<4>(p, t, y, sc, first); break;
            }
            first = false;
        }
        finalize_row<T, C>(p, sc, y, out + static_cast<std::ptrdiff_t>(y) * out_stride);
    }
}

template <class T, int C>
BUMPKIT_TARGET_AVX2 void rows_avx2(const Plan& p, int y0, int y1, T* out, std::ptrdiff_t stride) {
    rows_impl<T, C>(p, y0, y1, out, stride);
}

template <class T, int C>
void rows_baseline(const Plan& p, int y0, int y1, T* out, std::ptrdiff_t stride) {
    rows_impl<T, C>(p, y0, y1, out, stride);
}

template <class T, int C>
void run(const Plan& p, const Execution& exec, T* out, std::ptrdiff_t stride) {
    const bool avx2 = detail::use_avx2(exec.simd);
    detail::parallel_rows(p.height.height, p.height.width, resolve_threads(exec.threads),
                          [&](int y0, int y1) {
                              if (avx2)
                                  rows_avx2<T, C>(p, y0, y1, out, stride);
                              else
                                  rows_baseline<T, C>(p, y0, y1, out, stride);
                          });
}

template <class T>
void run_channels(const Plan& p, const Execution& exec, T* out, int channels) {
    const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(p.height.width) * channels;
    if (channels == 4)
        run<T, 4>(p, exec, out, stride);
    else
        run<T, 3>(p, exec, out, stride);
}

Plan make_plan(ConstImageView source, ConstImageView plane, const HeightToNormalOptions& o) {
    Plan p;
    p.height = plane;
    p.source = source;
    p.alpha = o.keep_alpha ? detail::alpha_index(source.channels) : -1;
    p.edge = o.edge;
    const double k = texel_gain(o, plane.width) * (o.invert ? -1.0 : 1.0);
    p.kx = static_cast<float>(k);
    p.ky = static_cast<float>(o.y == YConvention::up ? k : -k);
    for (const auto& term : detail::kernel_terms(o.kernel)) {
        TermF t;
        t.radius = term.radius;
        t.weight = static_cast<float>(term.weight);
        for (int i = 0; i < kTaps; ++i) {
            t.smooth[i] = static_cast<float>(term.smooth[static_cast<std::size_t>(i)]);
            t.derive[i] = static_cast<float>(term.derive[static_cast<std::size_t>(i)]);
        }
        p.max_radius = std::max(p.max_radius, t.radius);
        p.terms.push_back(t);
    }
    return p;
}

int output_channels(const HeightToNormalOptions& o) { return o.keep_alpha ? 4 : 3; }

// Validation, height-plane extraction and plan: shared by both entry points.
Status prepare(ConstImageView height, const HeightToNormalOptions& o, Image& storage,
               Plan& plan) {
    if (Status s = validate_height_input(height, o); !s) return s;
    plan = make_plan(height, detail::height_plane(height, o, storage), o);
    return {};
}

}  // namespace

Status height_to_normal_encoded(ConstImageView height, const HeightToNormalOptions& o,
                                PixelType type, PixelBuffer& out) {
    Image storage;
    Plan plan;
    if (Status s = prepare(height, o, storage, plan); !s) return s;
    const int c = output_channels(o);
    out = PixelBuffer(type, height.width, height.height, c);
    switch (type) {
    case PixelType::u8: run_channels(plan, o.exec, out.row<std::uint8_t>(0), c); break;
    case PixelType::u16: run_channels(plan, o.exec, out.row<std::uint16_t>(0), c); break;
    default: run_channels(plan, o.exec, out.row<float>(0), c); break;
    }
    return {};
}

Status height_to_normal(ConstImageView height, const HeightToNormalOptions& o, Image& out) {
    Image storage;
    Plan plan;
    if (Status s = prepare(height, o, storage, plan); !s) return s;
    const int c = output_channels(o);
    out = Image(height.width, height.height, c);
    run_channels(plan, o.exec, out.data(), c);
    return {};
}

}  // namespace bumpkit
