// Normal-aware MIP chains: filters, level sizes and the float32 path (see
// include/bumpkit/mip.hpp; the float64 reference is mip_reference.cpp).
#include "bumpkit/mip.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "mip_internal.hpp"
#include "parallel.hpp"
#include "short_vectors.hpp"

namespace bumpkit {
namespace {

constexpr double kPi = 3.14159265358979323846;

int resolve_edge(int i, int n, EdgeMode edge) noexcept {
    switch (edge) {
    case EdgeMode::clamp: return std::clamp(i, 0, n - 1);
    case EdgeMode::mirror: {
        const int period = 2 * n;
        const int m = ((i % period) + period) % period;
        return m < n ? m : period - 1 - m;
    }
    default: return ((i % n) + n) % n;
    }
}

// Modified Bessel function of the first kind, order 0 (power series).
double bessel_i0(double x) noexcept {
    double sum = 1.0, term = 1.0;
    const double q = x * x / 4.0;
    for (int k = 1; k < 64 && term > 1e-17 * sum; ++k) {
        term *= q / (static_cast<double>(k) * k);
        sum += term;
    }
    return sum;
}

double kaiser(double t, double width, double alpha) noexcept {
    if (std::abs(t) >= width) return 0.0;
    const double sinc = t == 0.0 ? 1.0 : std::sin(kPi * t) / (kPi * t);
    const double r = t / width;
    return sinc * bessel_i0(alpha * std::sqrt(1.0 - r * r)) / bessel_i0(alpha);
}

void add_tap(std::vector<MipTap>& taps, int index, double weight) {
    for (MipTap& t : taps)
        if (t.index == index) {
            t.weight += weight;
            return;
        }
    taps.push_back({index, weight});
}

}  // namespace

int mip_level_count(int width, int height) noexcept {
    int n = 1;
    for (int s = std::max(width, height); s > 1; s /= 2)
        ++n;
    return n;
}

int mip_level_size(int size, int level) noexcept {
    return level >= 31 ? 1 : std::max(1, size >> level);
}

std::vector<MipTap> mip_taps(MipFilter filter, EdgeMode edge, int src, int dst, int index,
                             double kaiser_width, double kaiser_alpha) {
    std::vector<MipTap> taps;
    if (src <= 0 || dst <= 0 || index < 0 || index >= dst) return taps;
    const double ratio = static_cast<double>(src) / dst;
    const double lo = index * ratio, hi = (index + 1) * ratio;
    if (filter == MipFilter::box || src == dst) {
        // The source interval [lo, hi) by overlap (src == dst: the texel itself).
        for (int k = static_cast<int>(std::floor(lo)); k < static_cast<int>(std::ceil(hi)); ++k) {
            const double w = std::min<double>(k + 1, hi) - std::max<double>(k, lo);
            if (w > 0) add_tap(taps, resolve_edge(k, src, edge), w);
        }
    } else {
        const double centre = (index + 0.5) * ratio, reach = kaiser_width * ratio;
        const int first = static_cast<int>(std::floor(centre - reach - 0.5));
        const int last = static_cast<int>(std::ceil(centre + reach));
        for (int k = first; k <= last; ++k) {
            const double w = kaiser((k + 0.5 - centre) / ratio, kaiser_width, kaiser_alpha);
            if (w != 0.0) add_tap(taps, resolve_edge(k, src, edge), w);
        }
    }
    double sum = 0;
    for (const MipTap& t : taps)
        sum += t.weight;
    for (MipTap& t : taps)
        t.weight /= sum;
    return taps;
}

Status validate_mip_options(const MipOptions& o, int width, int height) {
    if (width <= 0 || height <= 0)
        return Status::error(ErrorCode::input, "mip", "", "the normal map is empty");
    const int full = mip_level_count(width, height);
    if (o.levels < 0 || o.levels > full)
        return Status::error(ErrorCode::usage, "mip", "",
                             "MipOptions::levels " + std::to_string(o.levels) + " is outside 0.." +
                                 std::to_string(full) + " for a " + std::to_string(width) + "x" +
                                 std::to_string(height) + " map");
    if (!(o.kaiser_width > 0.0 && o.kaiser_width <= 8.0) ||
        !(o.kaiser_alpha >= 0.0 && o.kaiser_alpha <= 64.0))
        return Status::error(ErrorCode::usage, "mip", "",
                             "Kaiser width must be in (0, 8] and alpha in [0, 64]");
    return {};
}

double toksvig_factor(double length, double shininess) noexcept {
    const double len = std::clamp(std::isfinite(length) ? length : 0.0, 0.0, 1.0);
    if (len <= 0.0) return 0.0;
    return len / (len + shininess * (1.0 - len));
}

Image toksvig_map(ConstImageView length, double shininess) {
    Image out = Image::uninitialized(length.width, length.height, 1);
    for (int y = 0; y < length.height; ++y)
        for (int x = 0; x < length.width; ++x)
            out.view().row(y)[x] =
                static_cast<float>(toksvig_factor(length.row(y)[x * length.channels], shininess));
    return out;
}

namespace detail {

MipTaps all_mip_taps(const MipOptions& o, EdgeMode edge, int src, int dst) {
    MipTaps t;
    t.start.push_back(0);
    for (int i = 0; i < dst; ++i) {
        const auto taps = mip_taps(o.filter, edge, src, dst, i, o.kaiser_width, o.kaiser_alpha);
        t.taps.insert(t.taps.end(), taps.begin(), taps.end());
        t.start.push_back(static_cast<int>(t.taps.size()));
    }
    return t;
}

int levels_to_make(const MipOptions& o, int width, int height) {
    return o.levels > 0 ? o.levels : mip_level_count(width, height);
}

bool make_unit(double& x, double& y, double& z) noexcept {
    const double len = std::sqrt(x * x + y * y + z * z);
    if (!std::isfinite(len) || len <= 0.0) {
        x = y = 0.0;
        z = 1.0;
        return true;
    }
    x /= len;
    y /= len;
    z /= len;
    return false;
}

bool reshape(Image& img, int w, int h, int c) {
    if (img.width() == w && img.height() == h && img.channels() == c) return false;
    img = Image::uninitialized(w, h, c);
    return true;
}

long first_level(ConstImageView in, int threads, MipLevel& level) {
    reshape(level.normals, in.width, in.height, 3);
    reshape(level.length, in.width, in.height, 1);
    std::fill_n(level.length.data(), level.length.sample_count(), 1.0f);
    std::vector<long> replaced(static_cast<std::size_t>(in.height), 0);
    parallel_rows(in.height, in.width, threads, [&](int begin, int end) {
        for (int y = begin; y < end; ++y) {
            float* dst = level.normals.view().row(y);
            for (int x = 0; x < in.width; ++x) {
                const float* p = in.row(y) + static_cast<std::ptrdiff_t>(x) * in.channels;
                float vx = p[0], vy = p[1], vz = p[2];
                detail::rescale_short(vx, vy, vz);
                const float l = std::sqrt(vx * vx + vy * vy + vz * vz);
                const bool ok = l > 0.0f && std::isfinite(l);
                replaced[static_cast<std::size_t>(y)] += ok ? 0 : 1;
                const float inv = ok ? 1.0f / l : 0.0f;
                dst[3 * x] = ok ? vx * inv : 0.0f;  // NaN * 0 is NaN
                dst[3 * x + 1] = ok ? vy * inv : 0.0f;
                dst[3 * x + 2] = ok ? vz * inv : 1.0f;
            }
        }
    });
    level.mean_length = level.min_length = 1.0;
    long total = 0;
    for (long r : replaced)
        total += r;
    return total;
}

void level_stats(MipLevel& level) {
    const ConstImageView l = level.length.view();
    double sum = 0, lowest = 1;
    for (int y = 0; y < l.height; ++y) {
        double row = 0;
        for (int x = 0; x < l.width; ++x) {
            row += double{l.row(y)[x]};
            lowest = std::min<double>(lowest, l.row(y)[x]);
        }
        sum += row;
    }
    level.mean_length = sum / (static_cast<double>(l.width) * l.height);
    level.min_length = lowest;
}

}  // namespace detail

namespace {

struct FloatTaps {
    std::vector<int> start, index;
    std::vector<float> weight;
};

FloatTaps float_taps(const MipOptions& o, EdgeMode edge, int src, int dst) {
    const detail::MipTaps t = detail::all_mip_taps(o, edge, src, dst);
    FloatTaps f;
    f.start = t.start;
    for (const MipTap& tap : t.taps) {
        f.index.push_back(tap.index);
        f.weight.push_back(static_cast<float>(tap.weight));
    }
    return f;
}

// Unit normals and lengths of one row of average vectors.
void finish_row(const float* avg, int width, float* nrm, float* len) {
    for (int i = 0; i < width; ++i) {
        const float x = avg[3 * i], y = avg[3 * i + 1], z = avg[3 * i + 2];
        const float l = std::sqrt(x * x + y * y + z * z);
        const bool ok = l > 0.0f && std::isfinite(l);
        const float inv = ok ? 1.0f / l : 0.0f;
        nrm[3 * i] = ok ? x * inv : 0.0f;
        nrm[3 * i + 1] = ok ? y * inv : 0.0f;
        nrm[3 * i + 2] = ok ? z * inv : 1.0f;
        len[i] = ok ? std::min(l, 1.0f) : 0.0f;
    }
}

// Box filter, both sizes even: each output the 2x2 average. The same
// operations in the same order as separable() with its 0.5 taps (down the
// columns, then across), so the results are those of the general path.
void box_pairs(const Image& src, int threads, Image& avg, MipLevel& level) {
    const int dw = avg.width();
    detail::parallel_rows(avg.height(), dw, threads, [&](int begin, int end) {
        for (int j = begin; j < end; ++j) {
            const float* a = src.view().row(2 * j);
            const float* b = src.view().row(2 * j + 1);
            float* out = avg.view().row(j);
            for (int i = 0; i < 3 * dw; i += 3)
                for (int c = 0; c < 3; ++c) {
                    const float v0 = 0.5f * a[2 * i + c] + 0.5f * b[2 * i + c];
                    const float v1 = 0.5f * a[2 * i + 3 + c] + 0.5f * b[2 * i + 3 + c];
                    out[i + c] = 0.5f * v0 + 0.5f * v1;
                }
            finish_row(out, dw, level.normals.view().row(j), level.length.view().row(j));
        }
    });
}

// Separable filtering through tap tables, one output row at a time: down
// the columns of `src` (contiguous rows, vectorizable) into a scratch row,
// then across it. Every sample is summed in tap order.
void separable(const Image& src, const MipOptions& o, int threads, Image& avg, MipLevel& level) {
    const int sw = src.width(), sh = src.height(), dw = avg.width(), dh = avg.height();
    const FloatTaps tx = float_taps(o, o.edge.x, sw, dw), ty = float_taps(o, o.edge.y, sh, dh);
    const int n = 3 * sw;
    detail::parallel_rows(dh, sw, threads, [&](int begin, int end) {
        std::vector<float> col(static_cast<std::size_t>(n));
        for (int j = begin; j < end; ++j) {
            const int k0 = ty.start[static_cast<std::size_t>(j)];
            const int k1 = ty.start[static_cast<std::size_t>(j) + 1];
            {
                const float w = ty.weight[static_cast<std::size_t>(k0)];
                const float* in = src.view().row(ty.index[static_cast<std::size_t>(k0)]);
                for (int i = 0; i < n; ++i)
                    col[static_cast<std::size_t>(i)] = w * in[i];
            }
            for (int k = k0 + 1; k < k1; ++k) {
                const float w = ty.weight[static_cast<std::size_t>(k)];
                const float* in = src.view().row(ty.index[static_cast<std::size_t>(k)]);
                for (int i = 0; i < n; ++i)
                    col[static_cast<std::size_t>(i)] += w * in[i];
            }
            float* out = avg.view().row(j);
            for (int i = 0; i < dw; ++i) {
                float a0 = 0, a1 = 0, a2 = 0;
                for (int k = tx.start[static_cast<std::size_t>(i)];
                     k < tx.start[static_cast<std::size_t>(i) + 1]; ++k) {
                    const float w = tx.weight[static_cast<std::size_t>(k)];
                    const float* p = col.data() + 3 * static_cast<std::ptrdiff_t>(
                                                          tx.index[static_cast<std::size_t>(k)]);
                    a0 += w * p[0];
                    a1 += w * p[1];
                    a2 += w * p[2];
                }
                out[3 * i] = a0;
                out[3 * i + 1] = a1;
                out[3 * i + 2] = a2;
            }
            finish_row(out, dw, level.normals.view().row(j), level.length.view().row(j));
        }
    });
}

// One level down: `src` (average vectors, 3 floats a texel) -> `avg` of the
// next size, and the level's unit normals and lengths from it.
void downsample(const Image& src, const MipOptions& o, int threads, Image& avg, MipLevel& level) {
    const int sw = src.width(), sh = src.height();
    const int dw = std::max(1, sw / 2), dh = std::max(1, sh / 2);
    detail::reshape(avg, dw, dh, 3);
    detail::reshape(level.normals, dw, dh, 3);
    detail::reshape(level.length, dw, dh, 1);
    if (o.filter == MipFilter::box && sw == 2 * dw && sh == 2 * dh)
        box_pairs(src, threads, avg, level);
    else
        separable(src, o, threads, avg, level);
}

}  // namespace

Status mip_chain(ConstImageView in, const MipOptions& o, MipChain& out) {
    if (in.empty() || in.channels < 3)
        return Status::error(ErrorCode::input, "mip", "",
                             "needs a normal map with 3 or more channels");
    if (Status s = validate_mip_options(o, in.width, in.height); !s) return s;
    const int threads = resolve_threads(o.exec.threads);
    const int count = detail::levels_to_make(o, in.width, in.height);
    out.levels.resize(static_cast<std::size_t>(count));  // images of a reused chain are kept
    out.replaced = detail::first_level(in, threads, out.levels[0]);
    // Level 1 filters the unit input (it averages to itself), every later
    // level the previous level's unnormalized averages.
    std::vector<Image> avg(2);
    const Image* src = &out.levels[0].normals;
    for (int k = 1; k < count; ++k) {
        Image& next = avg[static_cast<std::size_t>(k % 2)];
        downsample(*src, o, threads, next, out.levels[static_cast<std::size_t>(k)]);
        detail::level_stats(out.levels[static_cast<std::size_t>(k)]);
        src = &next;
    }
    return {};
}

}  // namespace bumpkit
