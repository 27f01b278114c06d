// Normal map -> height map: slopes, the least-squares right-hand side, and
// the exact FFT (periodic) / DCT (Neumann) Poisson solves with FFTW. The
// float64 conjugate-gradient reference of the same system is in
// to_height_reference.cpp; both share to_height_internal.hpp.
#include <fftw3.h>

#include <charconv>
#include <cmath>
#include <mutex>
#include <numbers>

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
            double nx = t[0], ny = t[1], nz = t[2];
            const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
            if (!std::isfinite(len) || len <= 0.0) {
                ++s.flat_fallback;  // slopes stay 0
                continue;
            }
            nx /= len;
            ny /= len;
            nz /= len;
            if (nz < kMinNz) {
                nz = kMinNz;
                ++s.clamped_nz;
            }
            const std::size_t i = index(x, y, n.width);
            s.p[i] = -nx / (k * nz);
            s.q[i] = ny / (k * nz);
        }
    }
    return s;
}

std::vector<double> right_hand_side(const Slopes& s, bool periodic) {
    std::vector<double> rhs(s.p.size(), 0.0);
    for_each_edge(s, periodic, [&](std::size_t a, std::size_t b, double e) {
        rhs[a] -= e;
        rhs[b] += e;
    });
    return rhs;
}

void finish(const Slopes& s, bool periodic, std::vector<double>& h, NormalToHeightReport* r) {
    double mean = 0;
    for (double v : h)
        mean += v;
    mean /= static_cast<double>(h.size());
    for (double& v : h)
        v -= mean;
    if (!r) return;
    double res2 = 0, e2 = 0;
    std::size_t edges = 0;
    for_each_edge(s, periodic, [&](std::size_t a, std::size_t b, double e) {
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

template <class T>
struct FftwBuffer {
    T* data;
    explicit FftwBuffer(std::size_t n) : data(static_cast<T*>(fftw_malloc(sizeof(T) * n))) {}
    ~FftwBuffer() { fftw_free(data); }
    FftwBuffer(const FftwBuffer&) = delete;
    FftwBuffer& operator=(const FftwBuffer&) = delete;
};

// Eigenvalue of the 1-D graph Laplacian for frequency index k of n points:
// 2 - 2 cos(pi * k / n) (Neumann, DCT-II) or 2 - 2 cos(2 pi * k / n) (periodic).
double eigen(int k, int n, bool periodic) {
    const double w = (periodic ? 2.0 : 1.0) * std::numbers::pi * k / n;
    return 2.0 - 2.0 * std::cos(w);
}

Status solve_periodic(const std::vector<double>& rhs, int w, int h, std::vector<double>& out) {
    const int wc = w / 2 + 1;
    const std::size_t n = rhs.size(), nc = index(0, h, wc);
    FftwBuffer<double> real(n);
    FftwBuffer<fftw_complex> spectrum(nc);
    if (!real.data || !spectrum.data)
        return Status::error(ErrorCode::internal, "to-height", "", "out of memory for the FFT");
    Plan forward, backward;
    {
        const std::lock_guard<std::mutex> lock(planner_mutex());
        forward.plan = fftw_plan_dft_r2c_2d(h, w, real.data, spectrum.data, FFTW_ESTIMATE);
        backward.plan = fftw_plan_dft_c2r_2d(h, w, spectrum.data, real.data, FFTW_ESTIMATE);
    }
    if (!forward.plan || !backward.plan)
        return Status::error(ErrorCode::internal, "to-height", "", "FFTW could not plan the FFT");
    std::copy(rhs.begin(), rhs.end(), real.data);
    fftw_execute(forward.plan);
    std::vector<double> ex(static_cast<std::size_t>(wc));
    for (int kx = 0; kx < wc; ++kx)
        ex[static_cast<std::size_t>(kx)] = eigen(kx, w, true);
    for (int ky = 0; ky < h; ++ky) {
        const double ey = eigen(ky, h, true);
        for (int kx = 0; kx < wc; ++kx) {
            fftw_complex& c = spectrum.data[index(kx, ky, wc)];
            const double lambda = ex[static_cast<std::size_t>(kx)] + ey;
            const double scale = lambda > 0.0 ? 1.0 / (lambda * static_cast<double>(n)) : 0.0;
            c[0] *= scale;
            c[1] *= scale;
        }
    }
    fftw_execute(backward.plan);
    out.assign(real.data, real.data + n);
    return {};
}

Status solve_neumann(const std::vector<double>& rhs, int w, int h, std::vector<double>& out) {
    const std::size_t n = rhs.size();
    FftwBuffer<double> real(n);
    if (!real.data)
        return Status::error(ErrorCode::internal, "to-height", "", "out of memory for the DCT");
    Plan forward, backward;
    {
        const std::lock_guard<std::mutex> lock(planner_mutex());
        forward.plan =
            fftw_plan_r2r_2d(h, w, real.data, real.data, FFTW_REDFT10, FFTW_REDFT10, FFTW_ESTIMATE);
        backward.plan =
            fftw_plan_r2r_2d(h, w, real.data, real.data, FFTW_REDFT01, FFTW_REDFT01, FFTW_ESTIMATE);
    }
    if (!forward.plan || !backward.plan)
        return Status::error(ErrorCode::internal, "to-height", "", "FFTW could not plan the DCT");
    std::copy(rhs.begin(), rhs.end(), real.data);
    fftw_execute(forward.plan);
    std::vector<double> ex(static_cast<std::size_t>(w));
    for (int kx = 0; kx < w; ++kx)
        ex[static_cast<std::size_t>(kx)] = eigen(kx, w, false);
    const double norm = 4.0 * static_cast<double>(n);  // DCT-II then DCT-III: 2n per axis
    for (int ky = 0; ky < h; ++ky) {
        const double ey = eigen(ky, h, false);
        for (int kx = 0; kx < w; ++kx) {
            double& c = real.data[index(kx, ky, w)];
            const double lambda = ex[static_cast<std::size_t>(kx)] + ey;
            c = lambda > 0.0 ? c / (lambda * norm) : 0.0;
        }
    }
    fftw_execute(backward.plan);
    out.assign(real.data, real.data + n);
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
    const bool periodic = o.edge == EdgeMode::wrap;
    const detail::Slopes slopes = detail::slopes_of(normals, to_height_gain(o, normals.width));
    std::vector<double> h;
    if (Status s = periodic ? solve_periodic(detail::right_hand_side(slopes, true), normals.width,
                                             normals.height, h)
                            : solve_neumann(detail::right_hand_side(slopes, false), normals.width,
                                            normals.height, h);
        !s)
        return s;
    detail::finish(slopes, periodic, h, report);
    double lo = h.front(), hi = h.front();
    for (double v : h) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    const double range = hi - lo;
    const bool flat = !(range > kFlatRange);
    const double scale = o.range == HeightRange::normalize ? (flat ? 0.0 : 1.0 / range) : 1.0;
    out = Image::uninitialized(normals.width, normals.height, 1);
    float* dst = out.data();
    for (std::size_t i = 0; i < h.size(); ++i)
        dst[i] = static_cast<float>((h[i] - lo) * scale);
    if (report) {
        report->solver = periodic ? "fft-periodic" : "dct-neumann";
        report->raw_range = range;
    }
    return {};
}

}  // namespace bumpkit
