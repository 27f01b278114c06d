// Height map -> normal map: the fast path.
//
// Based on: separable gradient filters over a rolling set of input rows
// (DirectXTex ComputeNMap keeps a row window the same way). Per output row:
// a vertical pass over 2R+1 input rows gives the smoothed row S and the
// derived row D, both padded by R texels whose values the edge mode decides,
// so the horizontal pass and the normalize-and-encode pass have no branches.
// Kernel taps are compile-time integers (height_kernels.hpp): zero taps
// vanish, unit taps cost an add, and the scale to slope units is folded into
// the gain. Rows are independent, so the result does not depend on the
// thread count.
#include <algorithm>
#include <array>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "height_kernels.hpp"
#include "interleave.hpp"
#include "parallel.hpp"
#include "simd.hpp"

namespace bumpkit {
namespace {

using detail::KernelTaps;

using Plan = detail::NormalPlan;

// Outputs above this size bypass the caches when stored (a hint; the bytes
// written are the same either way).
constexpr std::size_t kStreamBytes = std::size_t{32} << 20;

// Per-task rows: padded S and D, blended gradients, planar codes.
template <class T>
struct Scratch {
    std::vector<float> s, d, gx, gy;
    std::vector<T> r, g, b;
    explicit Scratch(int w)
        : s(static_cast<std::size_t>(w + 2 * detail::kMaxKernelRadius)),
          d(s.size()),
          gx(static_cast<std::size_t>(w)),
          gy(gx.size()),
          r(gx.size()),
          g(gx.size()),
          b(gx.size()) {}
    float* s_row() { return s.data() + detail::kMaxKernelRadius; }  // element 0 of S
    float* d_row() { return d.data() + detail::kMaxKernelRadius; }
};

// Filters are symmetric (smoothing) or antisymmetric (derivative), so taps
// are applied to pairs: smooth = s0 v0 + sum_k s_k (v_k + v_-k) and
// derive = sum_k d_k (v_k - v_-k). Half the multiplies, and a constant input
// gives exactly zero slope. Unrolled at compile time; unit taps need no
// multiply. Indices into `value` are 0..2R with R the centre.
constexpr bool symmetric(const std::array<int, 9>& t, int r, int sign) {
    for (int k = 1; k <= r; ++k)
        if (t[static_cast<std::size_t>(r + k)] != sign * t[static_cast<std::size_t>(r - k)])
            return false;
    return sign == 1 || t[static_cast<std::size_t>(r)] == 0;
}

template <int Tap>
BUMPKIT_INLINE float scaled(float v) {
    if constexpr (Tap == 1)
        return v;
    else
        return static_cast<float>(Tap) * v;
}

// Taps are named by kernel and row (smooth or derive), not by the array
// itself: clang 14 does not take a member of a reference template argument
// (K.smooth) as a template argument of its own.
template <const KernelTaps& Kn, bool Smooth>
constexpr const std::array<int, 9>& taps_of() {
    if constexpr (Smooth)
        return Kn.smooth;
    else
        return Kn.derive;
}

template <const KernelTaps& Kn, bool Smooth, int R, int Sign, int K, class F>
BUMPKIT_INLINE float pairs_from(float acc, const F& value) {
    if constexpr (K > R) {
        return acc;
    } else {
        constexpr int t = taps_of<Kn, Smooth>()[R + K];
        if constexpr (t == 0) {
            return pairs_from<Kn, Smooth, R, Sign, K + 1>(acc, value);
        } else {
            const float pair = Sign > 0 ? value(R + K) + value(R - K) : value(R + K) - value(R - K);
            return pairs_from<Kn, Smooth, R, Sign, K + 1>(acc + scaled<t>(pair), value);
        }
    }
}

// Smoothing: s0 v0 + pairs (s0 != 0 is not required: central has s = 0 1 0).
template <const KernelTaps& Kn, int R, class F>
BUMPKIT_INLINE float smooth(const F& value) {
    static_assert(symmetric(Kn.smooth, R, 1), "smoothing taps must be symmetric");
    constexpr int t0 = Kn.smooth[R];
    static_assert(t0 != 0, "smoothing needs a centre tap");
    return pairs_from<Kn, true, R, 1, 1>(scaled<t0>(value(R)), value);
}

// Derivative: pairs only (the centre tap is zero).
template <const KernelTaps& Kn, int R, class F>
BUMPKIT_INLINE float derive(const F& value) {
    static_assert(symmetric(Kn.derive, R, -1), "derivative taps must be antisymmetric");
    constexpr int t1 = Kn.derive[R + 1];
    static_assert(t1 != 0, "derivative needs a first tap");
    const float first = scaled<t1>(value(R + 1) - value(R - 1));
    return pairs_from<Kn, false, R, -1, 2>(first, value);
}

// Vertical pass: S[x] = smooth . column, D[x] = derive . column, then padding.
template <const KernelTaps& K>
BUMPKIT_INLINE void vertical(const Plan& p, int y, float* __restrict s, float* __restrict d) {
    constexpr int R = K.radius, N = 2 * R + 1;
    std::array<const float*, static_cast<std::size_t>(N)> rows;
    for (int j = 0; j < N; ++j)
        rows[static_cast<std::size_t>(j)] =
            p.rows.row(detail::resolve_edge(y + j - R, p.rows.height, p.edge.y));
    const int w = p.rows.width;
    for (int x = 0; x < w; ++x) {
        auto column = [&](int j) { return rows[static_cast<std::size_t>(j)][x]; };
        s[x] = smooth<K, R>(column);
        d[x] = derive<K, R>(column);
    }
    for (int i = 1; i <= R; ++i) {
        s[-i] = s[detail::resolve_edge(-i, w, p.edge.x)];
        d[-i] = d[detail::resolve_edge(-i, w, p.edge.x)];
        s[w - 1 + i] = s[detail::resolve_edge(w - 1 + i, w, p.edge.x)];
        d[w - 1 + i] = d[detail::resolve_edge(w - 1 + i, w, p.edge.x)];
    }
}

// Horizontal taps at x of the padded rows: (derive . S, smooth . D).
template <const KernelTaps& K>
BUMPKIT_INLINE std::pair<float, float> horizontal(const float* s, const float* d, int x) {
    constexpr int R = K.radius;
    auto sv = [&](int k) { return s[x + k - R]; };
    auto dv = [&](int k) { return d[x + k - R]; };
    return {derive<K, R>(sv), smooth<K, R>(dv)};
}

// Stored sample of a signed component (T integer: unorm code; float: as is).
// round((n * 0.5 + 0.5) * max), halves up. Needs no clamp: n comes from a
// normalization, so |n| <= 1 + 2 ulp and v stays in [0.5 - 1e-4, max + 0.5 + 1e-4],
// whose truncation is always a valid code.
template <class T>
BUMPKIT_INLINE T encode(float n) {
    if constexpr (std::is_same_v<T, float>) {
        return n;
    } else {
        constexpr float max = sizeof(T) == 1 ? 255.0f : 65535.0f;
        const float v = n * (0.5f * max) + (0.5f * max + 0.5f);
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
        v = v > 0.0f ? v : 0.0f;  // NaN -> 0
        v = v < max ? v : max;
        return static_cast<T>(static_cast<int>(v));
    }
}

// Normalizes (nx, ny, 1) and stores the planar codes of texel x. A texel
// whose slope is not finite (non-finite heights nearby) stores the flat
// normal and is counted, so no NaN can reach a code.
template <class T>
BUMPKIT_INLINE int store_normal(float nx, float ny, int x, T* __restrict r, T* __restrict g,
                                T* __restrict b) {
    const float len2 = nx * nx + ny * ny + 1.0f;
    const bool finite = len2 <= FLT_MAX;  // false for NaN and Inf
    // Computed for every lane, then selected (branch-free, so it vectorizes;
    // cmake/warnings.cmake sets -fno-trapping-math for the same reason).
    const float root = 1.0f / std::sqrt(len2);
    const float inv = finite ? root : 1.0f;
    r[x] = encode<T>(finite ? nx * inv : 0.0f);
    g[x] = encode<T>(finite ? ny * inv : 0.0f);
    b[x] = encode<T>(inv);
    return finite ? 0 : 1;
}

// Planar codes (+ alpha) -> the interleaved output row.
template <class T, int C, bool Avx2>
BUMPKIT_INLINE void store_row(const Plan& p, Scratch<T>& sc, int y, T* __restrict out) {
    const int w = p.rows.width;
    if constexpr (C == 3) {
        detail::interleave3<Avx2>(sc.r.data(), sc.g.data(), sc.b.data(), out, w, p.stream);
    } else {
        const float* src = p.source.row(y - p.source_first) + p.alpha;
        const auto stride = static_cast<std::ptrdiff_t>(p.source.channels);
        for (int x = 0; x < w; ++x) {
            out[4 * x + 0] = sc.r[static_cast<std::size_t>(x)];
            out[4 * x + 1] = sc.g[static_cast<std::size_t>(x)];
            out[4 * x + 2] = sc.b[static_cast<std::size_t>(x)];
            out[4 * x + 3] = encode_alpha<T>(src[x * stride]);
        }
    }
}

// One-term kernels: vertical pass, then horizontal taps fused with
// normalize-and-encode. Returns the count of non-finite texels.
template <const KernelTaps& K, class T, int C, bool Avx2>
BUMPKIT_INLINE long rows_single(const Plan& p, int y0, int y1, T* out, std::ptrdiff_t stride) {
    Scratch<T> sc(p.rows.width);
    const int w = p.rows.width;
    const float kx = static_cast<float>(-p.gain_x * K.scale());
    const float ky = static_cast<float>(p.gain_y * K.scale());
    long bad = 0;
    for (int y = y0; y < y1; ++y) {
        float* s = sc.s_row();
        float* d = sc.d_row();
        vertical<K>(p, y, s, d);
        T* __restrict r = sc.r.data();
        T* __restrict g = sc.g.data();
        T* __restrict b = sc.b.data();
        int row_bad = 0;
        for (int x = 0; x < w; ++x) {
            const auto [gx, gy] = horizontal<K>(s, d, x);
            row_bad += store_normal<T>(kx * gx, ky * gy, x, r, g, b);
        }
        bad += row_bad;
        store_row<T, C, Avx2>(p, sc, y, out + static_cast<std::ptrdiff_t>(y - y0) * stride);
    }
    return bad;
}

// gx/gy (+)= weight * scale * the term's gradients.
template <const KernelTaps& K, bool First, class T>
BUMPKIT_INLINE void accumulate_term(const Plan& p, Scratch<T>& sc, int y, double weight) {
    float* s = sc.s_row();
    float* d = sc.d_row();
    vertical<K>(p, y, s, d);
    const float c = static_cast<float>(weight * K.scale());
    float* __restrict gx = sc.gx.data();
    float* __restrict gy = sc.gy.data();
    const int w = p.rows.width;
    for (int x = 0; x < w; ++x) {
        const auto [hx, hy] = horizontal<K>(s, d, x);
        if constexpr (First) {
            gx[x] = c * hx;
            gy[x] = c * hy;
        } else {
            gx[x] += c * hx;
            gy[x] += c * hy;
        }
    }
}

// Multiscale: four Sobel terms blended into gx/gy, then normalize-and-encode.
template <class T, int C, bool Avx2>
BUMPKIT_INLINE long rows_multiscale(const Plan& p, int y0, int y1, T* out, std::ptrdiff_t stride) {
    Scratch<T> sc(p.rows.width);
    const int w = p.rows.width;  // a local: stores through T* could alias p
    const auto& wt = detail::kMultiscaleWeights;
    const float kx = static_cast<float>(-p.gain_x), ky = static_cast<float>(p.gain_y);
    long bad = 0;
    for (int y = y0; y < y1; ++y) {
        accumulate_term<detail::kSobel3, true>(p, sc, y, wt[0]);
        accumulate_term<detail::kSobel5, false>(p, sc, y, wt[1]);
        accumulate_term<detail::kSobel7, false>(p, sc, y, wt[2]);
        accumulate_term<detail::kSobel9, false>(p, sc, y, wt[3]);
        const float* __restrict gx = sc.gx.data();
        const float* __restrict gy = sc.gy.data();
        T* __restrict r = sc.r.data();
        T* __restrict g = sc.g.data();
        T* __restrict b = sc.b.data();
        int row_bad = 0;
        for (int x = 0; x < w; ++x)
            row_bad += store_normal<T>(kx * gx[x], ky * gy[x], x, r, g, b);
        bad += row_bad;
        store_row<T, C, Avx2>(p, sc, y, out + static_cast<std::ptrdiff_t>(y - y0) * stride);
    }
    return bad;
}

template <class T, int C, bool Avx2>
BUMPKIT_INLINE long rows_impl(const Plan& p, int y0, int y1, T* out, std::ptrdiff_t stride) {
    switch (p.kernel) {
    case GradientKernel::central:
        return rows_single<detail::kCentral, T, C, Avx2>(p, y0, y1, out, stride);
    case GradientKernel::sobel:
        return rows_single<detail::kSobel3, T, C, Avx2>(p, y0, y1, out, stride);
    case GradientKernel::scharr:
        return rows_single<detail::kScharr, T, C, Avx2>(p, y0, y1, out, stride);
    case GradientKernel::prewitt:
        return rows_single<detail::kPrewitt, T, C, Avx2>(p, y0, y1, out, stride);
    case GradientKernel::sobel5:
        return rows_single<detail::kSobel5, T, C, Avx2>(p, y0, y1, out, stride);
    case GradientKernel::multiscale: break;
    }
    return rows_multiscale<T, C, Avx2>(p, y0, y1, out, stride);
}

template <class T, int C>
BUMPKIT_TARGET_AVX2 long rows_avx2(const Plan& p, int y0, int y1, T* out, std::ptrdiff_t stride) {
    return rows_impl<T, C, true>(p, y0, y1, out, stride);
}

template <class T, int C>
long rows_baseline(const Plan& p, int y0, int y1, T* out, std::ptrdiff_t stride) {
    return rows_impl<T, C, false>(p, y0, y1, out, stride);
}

// Runs rows [y0, y1) (row y0 at out); returns the number of texels with a
// non-finite slope.
template <class T, int C>
long run(const Plan& p, const Execution& exec, int y0, int y1, T* out) {
    const bool avx2 = detail::use_avx2(exec.simd);
    const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(p.rows.width) * C;
    std::atomic<long> bad{0};
    detail::parallel_rows(y1 - y0, p.rows.width, resolve_threads(exec.threads), [&](int b, int e) {
        T* at = out + static_cast<std::ptrdiff_t>(b) * stride;
        bad += avx2 ? rows_avx2<T, C>(p, y0 + b, y0 + e, at, stride)
                    : rows_baseline<T, C>(p, y0 + b, y0 + e, at, stride);
    });
    return bad.load();
}

template <class T>
long run_channels(const Plan& p, const Execution& exec, int y0, int y1, T* out, int channels) {
    return channels == 4 ? run<T, 4>(p, exec, y0, y1, out) : run<T, 3>(p, exec, y0, y1, out);
}

// Validation, height-plane extraction and plan: shared by both entry points.
Status prepare(ConstImageView height, const HeightToNormalOptions& o, Image& storage, Plan& plan) {
    if (Status s = validate_height_input(height, o); !s) return s;
    const ConstImageView plane = detail::height_plane(height, o, storage);
    plan = detail::make_normal_plan(height.width, height.channels, o);
    plan.rows.width = plane.width;
    plan.rows.height = plane.height;
    plan.rows.window = plane.data;
    plan.rows.stride = plane.row_stride;
    plan.rows.count = plane.height;
    plan.source = height;
    return {};
}

// Non-finite slopes are found by the kernel itself (NaN and Inf propagate
// through the taps), so valid inputs pay nothing for the check.
Status check_finite(long bad, ConstImageView height, const HeightToNormalOptions& o) {
    if (bad == 0) return {};
    return detail::nonfinite_height_error(height, o, bad);
}

}  // namespace

namespace detail {

NormalPlan make_normal_plan(int width, int source_channels, const HeightToNormalOptions& o) {
    NormalPlan p;
    p.alpha = o.keep_alpha ? alpha_index(source_channels) : -1;
    p.edge = o.edge;
    p.kernel = o.kernel;
    const double k = texel_gain(o, width) * (o.invert ? -1.0 : 1.0);
    p.gain_x = k;
    p.gain_y = o.y == YConvention::up ? k : -k;
    return p;
}

int normal_output_channels(const HeightToNormalOptions& o) noexcept {
    return o.keep_alpha ? 4 : 3;
}

int kernel_radius(GradientKernel kernel) noexcept {
    switch (kernel) {
    case GradientKernel::sobel5: return kSobel5.radius;
    case GradientKernel::multiscale: return kSobel9.radius;
    default: return 1;
    }
}

long normal_rows(const NormalPlan& plan, const Execution& exec, int y0, int y1, PixelType type,
                 int channels, void* out) {
    switch (type) {
    case PixelType::u8:
        return run_channels(plan, exec, y0, y1, static_cast<std::uint8_t*>(out), channels);
    case PixelType::u16:
        return run_channels(plan, exec, y0, y1, static_cast<std::uint16_t*>(out), channels);
    default: return run_channels(plan, exec, y0, y1, static_cast<float*>(out), channels);
    }
}

}  // namespace detail

Status height_to_normal_encoded(ConstImageView height, const HeightToNormalOptions& o,
                                PixelType type, PixelBuffer& out) {
    Image storage;
    Plan plan;
    if (Status s = prepare(height, o, storage, plan); !s) return s;
    const int c = detail::normal_output_channels(o);
    out.reset(type, height.width, height.height, c);
    plan.stream = out.size_bytes() >= kStreamBytes;
    const long bad = detail::normal_rows(plan, o.exec, 0, height.height, type, c, out.bytes());
    return check_finite(bad, height, o);
}

Status height_to_normal(ConstImageView height, const HeightToNormalOptions& o, Image& out) {
    Image storage;
    Plan plan;
    if (Status s = prepare(height, o, storage, plan); !s) return s;
    const int c = detail::normal_output_channels(o);
    out = Image::uninitialized(height.width, height.height, c);
    return check_finite(run_channels(plan, o.exec, 0, height.height, out.data(), c), height, o);
}

}  // namespace bumpkit
