// Normal map -> height map: slopes, the least-squares right-hand side, and
// the exact FFT (periodic) / DCT (Neumann) Poisson solves with FFTW. The
// float64 conjugate-gradient reference of the same system is in
// to_height_reference.cpp; both share to_height_internal.hpp.
#include <fftw3.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <mutex>
#include <numbers>

#include "bumpkit/allocator.hpp"
#include "bumpkit/to_height.hpp"
#include "to_height_internal.hpp"

namespace bumpkit {
namespace {

// Row-major index of (x, y) in rows `width` long (all non-negative).
std::size_t index(int x, int y, int width) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(x);
}

}  // namespace

namespace detail {

Status check_to_height_input(ConstImageView n, const NormalToHeightOptions& o) {
    if (n.empty())
        return Status::error(ErrorCode::input, "to-height", "", "the normal map is empty");
    if (n.channels < 3)
        return Status::error(ErrorCode::usage, "to-height", "",
                             "needs 3-channel normals, not " + std::to_string(n.channels));
    const double k = to_height_gain(o, n.width);
    if (!std::isfinite(k) || k <= 0.0)
        return Status::error(ErrorCode::usage, "to-height", "",
                             "the strength must be finite and greater than 0");
    return {};
}

Slopes slopes_of(ConstImageView n, double k) {
    Slopes s;
    s.width = n.width;
    s.height = n.height;
    const std::size_t count =
        static_cast<std::size_t>(n.width) * static_cast<std::size_t>(n.height);
    s.p.assign(count, 0.0);
    s.q.assign(count, 0.0);
    for (int y = 0; y < n.height; ++y) {
        const float* row = n.row(y);
        for (int x = 0; x < n.width; ++x) {
            const float* t = row + static_cast<std::ptrdiff_t>(x) * n.channels;
            const double nx = t[0], ny = t[1], nz = t[2];
            const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
            if (!std::isfinite(len) || len <= 0.0) {
                ++s.flat_fallback;  // slopes stay 0
                continue;
            }
            // The slopes are ratios, so the length only enters the clamp.
            double z = nz;
            if (z < kMinNz * len) {
                z = kMinNz * len;
                ++s.clamped_nz;
            }
            const double inv = 1.0 / (k * z);
            const std::size_t i = index(x, y, n.width);
            s.p[i] = -nx * inv;
            s.q[i] = ny * inv;
        }
    }
    return s;
}

void right_hand_side(const Slopes& s, bool periodic_x, bool periodic_y, double* rhs) {
    std::fill(rhs, rhs + s.p.size(), 0.0);
    for_each_edge(s, periodic_x, periodic_y, [&](std::size_t a, std::size_t b, double e) {
        rhs[a] -= e;
        rhs[b] += e;
    });
}

void finish(const Slopes& s, bool periodic_x, bool periodic_y, double* h, NormalToHeightReport* r) {
    const std::size_t n = s.p.size();
    double mean = 0;
    for (std::size_t i = 0; i < n; ++i)
        mean += h[i];
    mean /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i)
        h[i] -= mean;
    if (!r) return;
    double res2 = 0, e2 = 0;
    std::size_t edges = 0;
    for_each_edge(s, periodic_x, periodic_y, [&](std::size_t a, std::size_t b, double e) {
        const double d = h[b] - h[a] - e;
        res2 += d * d;
        e2 += e * e;
        ++edges;
    });
    r->residual_rms = edges ? std::sqrt(res2 / static_cast<double>(edges)) : 0.0;
    r->residual_relative = e2 > 0 ? std::sqrt(res2 / e2) : 0.0;
    r->clamped_nz = s.clamped_nz;
    r->flat_fallback = s.flat_fallback;
}

}  // namespace detail

namespace {

// FFTW's planner is not thread-safe (plans are: fftw_execute may run
// concurrently); batch runs stages on several threads.
std::mutex& planner_mutex() {
    static std::mutex m;
    return m;
}

struct Plan {
    fftw_plan plan = nullptr;
    ~Plan() {
        const std::lock_guard<std::mutex> lock(planner_mutex());
        if (plan) fftw_destroy_plan(plan);
    }
};

// SIMD-aligned memory for FFTW: fftw_malloc, or for 4 MiB and more the image
// allocator, whose blocks of that size are 2 MiB aligned transparent huge
// pages (allocator.hpp; far fewer page faults). Both satisfy every alignment
// FFTW looks for, so the plan, and the result, does not depend on which.
template <class T>
class FftwBuffer {
public:
    explicit FftwBuffer(std::size_t count)
        : bytes_(sizeof(T) * count),
          data_(static_cast<T*>(large() ? detail::allocate_large(bytes_) : fftw_malloc(bytes_))) {}
    ~FftwBuffer() {
        if (large())
            detail::deallocate_large(data_, bytes_);
        else
            fftw_free(data_);
    }
    FftwBuffer(const FftwBuffer&) = delete;
    FftwBuffer& operator=(const FftwBuffer&) = delete;
    T* data() const { return data_; }

private:
    bool large() const { return bytes_ >= (std::size_t{4} << 20); }
    std::size_t bytes_;
    T* data_;
};

// Eigenvalue of the 1-D graph Laplacian for frequency index k of n points:
// 2 - 2 cos(pi * k / n) (Neumann, DCT-II) or 2 - 2 cos(2 pi * k / n) (periodic).
double eigen(int k, int n, bool periodic) {
    const double w = (periodic ? 2.0 : 1.0) * std::numbers::pi * k / n;
    return 2.0 - 2.0 * std::cos(w);
}

// Solves L h = rhs in place (`real` holds rhs on entry, h on return).
Status solve_periodic(double* real, int w, int h) {
    const int wc = w / 2 + 1;
    const std::size_t n = index(0, h, w);
    FftwBuffer<fftw_complex> spectrum(index(0, h, wc));
    if (!spectrum.data())
        return Status::error(ErrorCode::internal, "to-height", "", "out of memory for the FFT");
    Plan forward, backward;
    {
        const std::lock_guard<std::mutex> lock(planner_mutex());
        // FFTW_ESTIMATE plans without touching the arrays, so rhs survives.
        forward.plan = fftw_plan_dft_r2c_2d(h, w, real, spectrum.data(), FFTW_ESTIMATE);
        backward.plan = fftw_plan_dft_c2r_2d(h, w, spectrum.data(), real, FFTW_ESTIMATE);
    }
    if (!forward.plan || !backward.plan)
        return Status::error(ErrorCode::internal, "to-height", "", "FFTW could not plan the FFT");
    fftw_execute(forward.plan);
    std::vector<double> ex(static_cast<std::size_t>(wc));
    for (int kx = 0; kx < wc; ++kx)
        ex[static_cast<std::size_t>(kx)] = eigen(kx, w, true);
    for (int ky = 0; ky < h; ++ky) {
        const double ey = eigen(ky, h, true);
        for (int kx = 0; kx < wc; ++kx) {
            fftw_complex& c = spectrum.data()[index(kx, ky, wc)];
            const double lambda = ex[static_cast<std::size_t>(kx)] + ey;
            const double scale = lambda > 0.0 ? 1.0 / (lambda * static_cast<double>(n)) : 0.0;
            c[0] *= scale;
            c[1] *= scale;
        }
    }
    fftw_execute(backward.plan);
    return {};
}

Status solve_neumann(double* real, int w, int h) {
    const std::size_t n = index(0, h, w);
    Plan forward, backward;
    {
        const std::lock_guard<std::mutex> lock(planner_mutex());
        forward.plan =
            fftw_plan_r2r_2d(h, w, real, real, FFTW_REDFT10, FFTW_REDFT10, FFTW_ESTIMATE);
        backward.plan =
            fftw_plan_r2r_2d(h, w, real, real, FFTW_REDFT01, FFTW_REDFT01, FFTW_ESTIMATE);
    }
    if (!forward.plan || !backward.plan)
        return Status::error(ErrorCode::internal, "to-height", "", "FFTW could not plan the DCT");
    fftw_execute(forward.plan);
    std::vector<double> ex(static_cast<std::size_t>(w));
    for (int kx = 0; kx < w; ++kx)
        ex[static_cast<std::size_t>(kx)] = eigen(kx, w, false);
    const double norm = 4.0 * static_cast<double>(n);  // DCT-II then DCT-III: 2n per axis
    for (int ky = 0; ky < h; ++ky) {
        const double ey = eigen(ky, h, false);
        for (int kx = 0; kx < w; ++kx) {
            double& c = real[index(kx, ky, w)];
            const double lambda = ex[static_cast<std::size_t>(kx)] + ey;
            c = lambda > 0.0 ? c / (lambda * norm) : 0.0;
        }
    }
    fftw_execute(backward.plan);
    return {};
}

// One axis periodic, the other Neumann (`periodic_x`: wrap across x, e.g. a
// latitude-longitude map): FFTW's r2r transforms per dimension, R2HC / HC2R
// along the periodic axis and REDFT10 / REDFT01 along the other. The graph
// Laplacian is the sum of the two 1-D ones, each diagonal in its transform;
// a halfcomplex entry k (real part for k <= n/2, imaginary part of n - k
// beyond) has the eigenvalue of frequency k, which 2 - 2 cos(2 pi k / n)
// gives for either index.
Status solve_mixed(double* real, int w, int h, bool periodic_x) {
    const std::size_t n = index(0, h, w);
    const fftw_r2r_kind fx = periodic_x ? FFTW_R2HC : FFTW_REDFT10,
                        fy = periodic_x ? FFTW_REDFT10 : FFTW_R2HC;
    const fftw_r2r_kind bx = periodic_x ? FFTW_HC2R : FFTW_REDFT01,
                        by = periodic_x ? FFTW_REDFT01 : FFTW_HC2R;
    Plan forward, backward;
    {
        const std::lock_guard<std::mutex> lock(planner_mutex());
        forward.plan = fftw_plan_r2r_2d(h, w, real, real, fy, fx, FFTW_ESTIMATE);
        backward.plan = fftw_plan_r2r_2d(h, w, real, real, by, bx, FFTW_ESTIMATE);
    }
    if (!forward.plan || !backward.plan)
        return Status::error(ErrorCode::internal, "to-height", "",
                             "FFTW could not plan the FFT/DCT");
    fftw_execute(forward.plan);
    std::vector<double> ex(static_cast<std::size_t>(w));
    for (int kx = 0; kx < w; ++kx)
        ex[static_cast<std::size_t>(kx)] = eigen(kx, w, periodic_x);
    // R2HC then HC2R: n; REDFT10 then REDFT01: 2n (per axis).
    const double norm = static_cast<double>(n) * 2.0;
    for (int ky = 0; ky < h; ++ky) {
        const double ey = eigen(ky, h, !periodic_x);
        for (int kx = 0; kx < w; ++kx) {
            double& c = real[index(kx, ky, w)];
            const double lambda = ex[static_cast<std::size_t>(kx)] + ey;
            c = lambda > 0.0 ? c / (lambda * norm) : 0.0;
        }
    }
    fftw_execute(backward.plan);
    return {};
}

// Heights below this range (height units) are a flat result: normalizing
// would only magnify rounding noise.
constexpr double kFlatRange = 1e-9;

}  // namespace

double to_height_gain(const NormalToHeightOptions& o, int width) noexcept {
    HeightToNormalOptions forward;
    forward.strength = o.strength;
    forward.texel_strength = o.texel_strength;
    return texel_gain(forward, width);
}

std::string describe(const NormalToHeightOptions& o) {
    char buf[32];
    const double v = o.texel_strength ? *o.texel_strength : o.strength;
    const auto end = std::to_chars(buf, buf + sizeof buf, v).ptr;
    return std::string(o.texel_strength ? "texel-strength=" : "strength=") + std::string(buf, end) +
           " edge=" + std::string(to_string(o.edge)) + " range=" + std::string(to_string(o.range));
}

Status normals_to_height(ConstImageView normals, const NormalToHeightOptions& o, Image& out,
                         NormalToHeightReport* report) {
    if (Status s = detail::check_to_height_input(normals, o); !s) return s;
    const bool px = o.edge.x == EdgeMode::wrap, py = o.edge.y == EdgeMode::wrap;
    const detail::Slopes slopes = detail::slopes_of(normals, to_height_gain(o, normals.width));
    const int w = normals.width, rows = normals.height;
    FftwBuffer<double> buffer(index(0, rows, w));
    double* h = buffer.data();
    if (!h) return Status::error(ErrorCode::internal, "to-height", "", "out of memory for the FFT");
    detail::right_hand_side(slopes, px, py, h);
    if (Status s = px && py   ? solve_periodic(h, w, rows)
                   : px || py ? solve_mixed(h, w, rows, px)
                              : solve_neumann(h, w, rows);
        !s)
        return s;
    detail::finish(slopes, px, py, h, report);
    const std::size_t n = slopes.p.size();
    double lo = h[0], hi = h[0];
    for (std::size_t i = 0; i < n; ++i) {
        lo = std::min(lo, h[i]);
        hi = std::max(hi, h[i]);
    }
    const double range = hi - lo;
    const bool flat = !(range > kFlatRange);
    const double scale = o.range == HeightRange::normalize ? (flat ? 0.0 : 1.0 / range) : 1.0;
    out = Image::uninitialized(w, rows, 1);
    float* dst = out.data();
    for (std::size_t i = 0; i < n; ++i)
        dst[i] = static_cast<float>((h[i] - lo) * scale);
    if (report) {
        report->solver = px && py ? "fft-periodic"
                         : px     ? "fft-x-dct-y"
                         : py     ? "dct-x-fft-y"
                                  : "dct-neumann";
        report->raw_range = range;
    }
    return {};
}

}  // namespace bumpkit
