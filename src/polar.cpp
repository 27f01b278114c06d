// Polar maps: normals -> (a, b) angles and back.
//
// The fast path evaluates atan2 with a branch-free float polynomial
// (Cephes atanf: range reduction at tan(pi/8) and tan(3pi/8), degree-9 odd
// polynomial; about 3e-7 rad worst case, i.e. 1/150 of a 16-bit step), so a
// row vectorizes instead of calling libm per texel. The float64 reference
// uses libm atan2; tests hold the fast codes within one code of it.
#include "bumpkit/polar.hpp"

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstdlib>

#include "bumpkit/lut.hpp"
#include "bumpkit/polar_transform.hpp"
#include "interleave.hpp"
#include "parallel.hpp"
#include "short_vectors.hpp"
#include "simd.hpp"

namespace bumpkit {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Channel names: no ".a"/"A" suffix (OIIO would take it for alpha) and in
// alphabetical order (EXR sorts channels by name).
constexpr const char* kChannelNames[2] = {"latitude", "longitude"};
constexpr const char* kParameterization = "a=atan2(Ny,hypot(Nx,Nz)) b=atan2(Nx,Nz)";
constexpr const char* kMapping =
    "angle=index*2pi/table_size; a: index=code-2^(bits-1); b: index=code-2^(bits-1) (b_range 180) "
    "or 2*code (b_range 360); float: radians";

// atan(x) for x >= 0 (x may be +inf).
BUMPKIT_INLINE float atan_positive(float x) {
    const bool big = x > 2.41421356237309504880f;  // tan(3pi/8)
    const bool mid = x > 0.41421356237309504880f;  // tan(pi/8)
    const float xb = -1.0f / x;
    const float xm = (x - 1.0f) / (x + 1.0f);
    const float r = big ? xb : (mid ? xm : x);
    const float base = big ? 1.57079632679489661923f : (mid ? 0.78539816339744830962f : 0.0f);
    const float z = r * r;
    const float p = (((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
                     3.33329491539e-1f) *
                        z * r +
                    r;
    return base + p;
}

// atan2(y, x) with the libm quadrant conventions; (0, 0) gives 0.
BUMPKIT_INLINE float fast_atan2(float y, float x) {
    const float ax = std::fabs(x), ay = std::fabs(y);
    const float t = ay / ax;  // inf when ax == 0; NaN for 0/0, fixed below
    float r = atan_positive(t);
    r = ax + ay == 0.0f ? 0.0f : r;  // one compare: && would stop vectorization
    r = x < 0.0f ? 3.14159265358979323846f - r : r;
    return y < 0.0f ? -r : r;
}

// What one texel contributes, computed from its (x, y, z).
struct Codes {
    float a, b;
};

struct Quantizer {
    bool quantized = true;
    bool full = false;
    float inv_step = 0;       // 2^bits / pi: index units per radian
    float a_offset = 0;       // 2^(bits-1) + 0.5 (rounding by truncation)
    float max_code = 0;       // 2^bits - 1
    float inv_step_full = 0;  // 2^bits / 2pi
    float full_offset = 0;    // 2^bits + 0.5
    int mask = 0;
};

Quantizer make_quantizer(const PolarLayout& l) {
    Quantizer q;
    q.quantized = l.bits != PolarBits::f32;
    q.full = l.b_range == BRange::full;
    const int bits = l.code_bits();
    if (!q.quantized) return q;
    const double n = std::ldexp(1.0, bits);
    q.inv_step = static_cast<float>(n / kPi);
    q.a_offset = static_cast<float>(n / 2 + 0.5);
    q.max_code = static_cast<float>(n - 1);
    q.inv_step_full = static_cast<float>(n / (2 * kPi));
    q.full_offset = static_cast<float>(n + 0.5);
    q.mask = (1 << bits) - 1;
    return q;
}

// Clamps a biased code to [0, max + 0.5) before truncation (NaN -> 0).
BUMPKIT_INLINE float clamp_code(float v, float max) {
    v = v > 0.0f ? v : 0.0f;
    return v < max + 0.5f ? v : max;
}

// One texel: fallback, angles, horizon clamp, codes. Branch-free; the
// layout choices are template parameters so the row loop has no branches.
template <bool Quantized, bool Full>
BUMPKIT_INLINE Codes texel_codes(float x, float y, float z, const Quantizer& q) {
    detail::rescale_short(x, y, z);
    const float len2 = x * x + y * y + z * z;
    const bool valid = (len2 > 0.0f) & (len2 <= FLT_MAX);
    x = valid ? x : 0.0f;
    y = valid ? y : 0.0f;
    z = valid ? z : 1.0f;
    const float a = fast_atan2(y, std::sqrt(x * x + z * z));
    float b = fast_atan2(x, z);
    if constexpr (!Quantized) {
        return {a, b};
    } else {
        // Codes are small non-negative integers: truncation after +0.5 rounds.
        const int ca = static_cast<int>(clamp_code(a * q.inv_step + q.a_offset, q.max_code));
        int cb;
        if constexpr (Full) {
            cb = static_cast<int>(b * q.inv_step_full + q.full_offset) & q.mask;
        } else {
            // Range 180: the Nz < 0 hemisphere cannot be stored; its normals
            // go to the horizon (b = +-pi/2), which the clamp then bounds.
            b = z < 0.0f ? (x < 0.0f ? -1.57079632679489661923f : 1.57079632679489661923f) : b;
            cb = static_cast<int>(clamp_code(b * q.inv_step + q.a_offset, q.max_code));
        }
        return {static_cast<float>(ca), static_cast<float>(cb)};
    }
}

// Rows in chunks: deinterleave to planes (vectorized shuffles), then a
// branch-free loop over planes that the compiler vectorizes fully.
template <bool Quantized, bool Full, bool Avx2>
BUMPKIT_INLINE void polar_rows_layout(ConstImageView in, const Quantizer& qref, ImageView out,
                                      int y0, int y1) {
    const Quantizer q = qref;  // a local copy: stores to `out` cannot alias it
    constexpr int kChunk = 512;
    alignas(32) float px[kChunk], py[kChunk], pz[kChunk];
    const int w = in.width;
    for (int y = y0; y < y1; ++y) {
        for (int x0 = 0; x0 < w; x0 += kChunk) {
            const int n = std::min(kChunk, w - x0);
            detail::deinterleave3<Avx2>(in.row(y) + 3 * x0, px, py, pz, n);
            float* __restrict dst = out.row(y) + 2 * x0;
            for (int i = 0; i < n; ++i) {
                const Codes c = texel_codes<Quantized, Full>(px[i], py[i], pz[i], q);
                dst[2 * i] = c.a;
                dst[2 * i + 1] = c.b;
            }
        }
    }
}

template <bool Avx2>
BUMPKIT_INLINE void polar_rows_impl(ConstImageView in, const Quantizer& q, ImageView out, int y0,
                                    int y1) {
    if (!q.quantized)
        polar_rows_layout<false, true, Avx2>(in, q, out, y0, y1);
    else if (q.full)
        polar_rows_layout<true, true, Avx2>(in, q, out, y0, y1);
    else
        polar_rows_layout<true, false, Avx2>(in, q, out, y0, y1);
}

BUMPKIT_TARGET_AVX2 void polar_rows_avx2(ConstImageView in, const Quantizer& q, ImageView out,
                                         int y0, int y1) {
    polar_rows_impl<true>(in, q, out, y0, y1);
}
void polar_rows_baseline(ConstImageView in, const Quantizer& q, ImageView out, int y0, int y1) {
    polar_rows_impl<false>(in, q, out, y0, y1);
}

Status check_normals(ConstImageView n) {
    if (n.empty()) return Status::error(ErrorCode::input, "polar", "", "the normal map is empty");
    if (n.channels != 3)
        return Status::error(ErrorCode::internal, "polar", "", "normals need 3 channels");
    return {};
}

// True when some finite texel points below the horizon (Nz < 0).
bool any_below_horizon(ConstImageView n, int threads) {
    std::atomic<bool> found{false};
    detail::parallel_rows(n.height, n.width, threads, [&](int y0, int y1) {
        int count = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < n.width; ++x) {
                // Texels that store the +Z fallback (zero, NaN, Inf) do not count.
                const float* p = n.row(y) + 3 * x;
                float vx = p[0], vy = p[1], vz = p[2];
                detail::rescale_short(vx, vy, vz);
                const float len2 = vx * vx + vy * vy + vz * vz;
                count += (vz < 0.0f) & (len2 > 0.0f) & (len2 <= FLT_MAX);
            }
        if (count) found = true;
    });
    return found;
}

PolarLayout resolve_layout(ConstImageView n, const PolarOptions& o) {
    PolarLayout l;
    l.bits = o.bits;
    l.source_y = o.source_y;
    l.b_range = o.b_range;
    if (l.b_range == BRange::automatic)
        l.b_range =
            any_below_horizon(n, resolve_threads(o.exec.threads)) ? BRange::full : BRange::half;
    if (l.bits == PolarBits::f32) l.b_range = BRange::full;  // radians cover the circle
    return l;
}

void unit_from_angles(double a, double b, double n[3]) {
    n[0] = std::cos(a) * std::sin(b);
    n[1] = std::sin(a);
    n[2] = std::cos(a) * std::cos(b);
}

void fill_report(ConstImageView in, const PolarMap& map, int threads, PolarReport& r) {
    r = PolarReport{};
    r.b_range = map.layout.b_range;
    r.texels = static_cast<long>(in.width) * in.height;
    const int h = in.height, w = in.width;
    std::vector<float> errors(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), -1.0f);
    struct RowStats {
        double sum = 0, max = 0;
        long zero = 0, nonfinite = 0, below = 0, clamped = 0, used = 0;
    };
    std::vector<RowStats> rows(static_cast<std::size_t>(h));
    detail::parallel_rows(h, w, threads, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            RowStats& s = rows[static_cast<std::size_t>(y)];
            for (int x = 0; x < w; ++x) {
                const float* p = in.row(y) + 3 * x;
                const double v[3] = {p[0], p[1], p[2]};
                const double len2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
                if (!std::isfinite(len2)) {
                    ++s.nonfinite;
                    continue;
                }
                if (len2 == 0.0) {
                    ++s.zero;
                    continue;
                }
                if (v[2] < 0.0) {
                    ++s.below;
                    if (map.layout.b_range == BRange::half) ++s.clamped;
                }
                double a, b, d[3];
                decode_polar_angles(map.layout, map.angles.at(x, y, 0), map.angles.at(x, y, 1), a,
                                    b);
                unit_from_angles(a, b, d);
                const double e = angle_between_deg(v, d);
                errors[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                       static_cast<std::size_t>(x)] = static_cast<float>(e);
                s.sum += e;
                s.max = std::max(s.max, e);
                ++s.used;
            }
        }
    });
    double sum = 0;
    long used = 0;
    for (const RowStats& s : rows) {  // in row order: identical for any thread count
        sum += s.sum;
        r.max_deg = std::max(r.max_deg, s.max);
        r.zero += s.zero;
        r.nonfinite += s.nonfinite;
        r.below_horizon += s.below;
        r.clamped += s.clamped;
        used += s.used;
    }
    r.mean_deg = used ? sum / static_cast<double>(used) : 0.0;
    errors.erase(std::remove(errors.begin(), errors.end(), -1.0f), errors.end());
    if (!errors.empty()) {
        const auto k = static_cast<std::ptrdiff_t>(static_cast<double>(errors.size() - 1) * 0.99);
        std::nth_element(errors.begin(), errors.begin() + k, errors.end());
        r.p99_deg = errors[static_cast<std::size_t>(k)];
    }
}

}  // namespace

int PolarLayout::code_bits() const noexcept {
    switch (bits) {
    case PolarBits::b8: return 8;
    case PolarBits::b10: return 10;
    case PolarBits::b12: return 12;
    case PolarBits::b16: return 16;
    default: return 0;
    }
}

int PolarLayout::table_size() const noexcept {
    return code_bits() ? 2 << code_bits() : 0;
}

PixelType PolarLayout::storage() const noexcept {
    switch (bits) {
    case PolarBits::b8: return PixelType::u8;
    case PolarBits::f32: return PixelType::f32;
    default: return PixelType::u16;
    }
}

std::vector<std::pair<std::string, std::string>> PolarLayout::metadata() const {
    return {{kPolarVersionKey, "1"},
            {"bumpkit:polar:parameterization", kParameterization},
            {"bumpkit:polar:bits", std::string(to_string(bits))},
            {"bumpkit:polar:b_range", std::string(to_string(b_range))},
            {"bumpkit:polar:table_size", std::to_string(table_size())},
            {"bumpkit:polar:mapping", kMapping},
            {"bumpkit:polar:frame", "y-up"},
            {"bumpkit:polar:source_y", std::string(to_string(source_y))}};
}

Result<PolarLayout> PolarLayout::from_metadata(
    const std::vector<std::pair<std::string, std::string>>& attrs) {
    // An empty value counts as missing.
    auto get = [&](const std::string& key) {
        for (const auto& [k, v] : attrs)
            if (k == key) return v;
        return std::string();
    };
    auto bad = [](const std::string& cause) {
        return Status::error(ErrorCode::input, "polar map", "", cause);
    };
    const std::string version = get(kPolarVersionKey);
    if (version.empty())
        return bad(std::string("not a polar map (no ") + kPolarVersionKey + " metadata)");
    if (version != "1") return bad("unsupported polar map version '" + version + "'");
    for (const char* key :
         {"bumpkit:polar:parameterization", "bumpkit:polar:bits", "bumpkit:polar:b_range",
          "bumpkit:polar:table_size", "bumpkit:polar:frame", "bumpkit:polar:source_y"})
        if (get(key).empty()) return bad(std::string("missing metadata ") + key);
    if (get("bumpkit:polar:parameterization") != kParameterization)
        return bad("unknown parameterization '" + get("bumpkit:polar:parameterization") + "'");
    if (get("bumpkit:polar:frame") != "y-up")
        return bad("unknown frame '" + get("bumpkit:polar:frame") + "'");
    PolarLayout l;
    const auto bits = parse_enum<PolarBits>(get("bumpkit:polar:bits"));
    if (!bits) return bad("unsupported bit count '" + get("bumpkit:polar:bits") + "'");
    l.bits = *bits;
    const auto range = parse_enum<BRange>(get("bumpkit:polar:b_range"));
    if (!range || *range == BRange::automatic)
        return bad("bad b_range '" + get("bumpkit:polar:b_range") + "'");
    l.b_range = *range;
    const auto y = parse_enum<YConvention>(get("bumpkit:polar:source_y"));
    if (!y) return bad("bad source_y '" + get("bumpkit:polar:source_y") + "'");
    l.source_y = *y;
    if (l.bits == PolarBits::f32 && l.b_range != BRange::full)
        return bad("float polar maps have b_range 360");
    if (get("bumpkit:polar:table_size") != std::to_string(l.table_size()))
        return bad("table_size " + get("bumpkit:polar:table_size") + " does not match " +
                   std::string(to_string(l.bits)) + " bits (expected " +
                   std::to_string(l.table_size()) + ")");
    return l;
}

void decode_polar_angles(const PolarLayout& l, float code_a, float code_b, double& a,
                         double& b) noexcept {
    if (l.bits == PolarBits::f32) {
        a = code_a;
        b = code_b;
        return;
    }
    const int bits = l.code_bits();
    const double step = kPi / std::ldexp(1.0, bits);
    const double ca = code_a, cb = code_b, half = std::ldexp(1.0, bits - 1);
    a = (ca - half) * step;
    b = l.b_range == BRange::full ? cb * 2.0 * step : (cb - half) * step;
}

Status normals_to_polar(ConstImageView in, const PolarOptions& o, PolarMap& out,
                        PolarReport* report) {
    if (Status s = check_normals(in); !s) return s;
    out.layout = resolve_layout(in, o);
    out.angles = Image::uninitialized(in.width, in.height, 2);
    const Quantizer q = make_quantizer(out.layout);
    const bool avx2 = detail::use_avx2(o.exec.simd);
    ImageView dst = out.angles.view();
    const int threads = resolve_threads(o.exec.threads);
    detail::parallel_rows(in.height, in.width, threads, [&](int y0, int y1) {
        if (avx2)
            polar_rows_avx2(in, q, dst, y0, y1);
        else
            polar_rows_baseline(in, q, dst, y0, y1);
    });
    if (report) fill_report(in, out, threads, *report);
    return {};
}

Status normals_to_polar_reference(ConstImageView in, const PolarOptions& o, PolarMap& out) {
    if (Status s = check_normals(in); !s) return s;
    out.layout = resolve_layout(in, o);
    out.angles = Image(in.width, in.height, 2);
    const bool quantized = out.layout.bits != PolarBits::f32;
    const int bits = out.layout.code_bits();
    const double n = std::ldexp(1.0, bits), max_code = n - 1;
    for (int y = 0; y < in.height; ++y)
        for (int x = 0; x < in.width; ++x) {
            const float* p = in.row(y) + 3 * x;
            double v[3] = {p[0], p[1], p[2]};
            const double len2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            if (!(len2 > 0.0) || !std::isfinite(len2)) v[0] = v[1] = 0.0, v[2] = 1.0;
            double a, b;
            polar_angles(v[0], v[1], v[2], a, b);
            if (!quantized) {
                out.angles.at(x, y, 0) = static_cast<float>(a);
                out.angles.at(x, y, 1) = static_cast<float>(b);
                continue;
            }
            const double ca = std::clamp(std::floor(a * n / kPi + n / 2 + 0.5), 0.0, max_code);
            double cb;
            if (out.layout.b_range == BRange::full) {
                cb = std::fmod(std::floor(b * n / (2 * kPi) + 0.5) + n, n);
            } else {
                if (v[2] < 0.0) b = v[0] < 0.0 ? -kPi / 2 : kPi / 2;
                cb = std::clamp(std::floor(b * n / kPi + n / 2 + 0.5), 0.0, max_code);
            }
            out.angles.at(x, y, 0) = static_cast<float>(ca);
            out.angles.at(x, y, 1) = static_cast<float>(cb);
        }
    return {};
}

Status polar_to_normals(const PolarMap& p, const Execution& exec, Image& out) {
    const ConstImageView in = p.angles.view();
    if (in.empty() || in.channels != 2)
        return Status::error(ErrorCode::input, "polar", "", "a polar map has 2 channels (a, b)");
    out = Image::uninitialized(in.width, in.height, 3);
    ImageView dst = out.view();
    const PolarLayout& l = p.layout;
    if (l.bits == PolarBits::f32) {
        detail::parallel_rows(
            in.height, in.width, resolve_threads(exec.threads), [&](int y0, int y1) {
                for (int y = y0; y < y1; ++y)
                    for (int x = 0; x < in.width; ++x) {
                        double n[3];
                        unit_from_angles(in.row(y)[2 * x], in.row(y)[2 * x + 1], n);
                        for (int c = 0; c < 3; ++c)
                            dst.row(y)[3 * x + c] = static_cast<float>(n[c]);
                    }
            });
        return {};
    }
    auto table = SinCosTable::make(l.table_size());
    if (!table) return table.status();
    const SinCosTable& t = table.value();
    const int bits = l.code_bits();
    const int half = 1 << (bits - 1), mask = l.table_size() - 1, max_code = (1 << bits) - 1;
    const bool full = l.b_range == BRange::full;
    bool bad = false;
    for (int y = 0; y < in.height && !bad; ++y)
        for (int x = 0; x < in.width; ++x) {
            const float fa = in.row(y)[2 * x], fb = in.row(y)[2 * x + 1];
            if (!(fa >= 0.0f && fa <= static_cast<float>(max_code) && fb >= 0.0f &&
                  fb <= static_cast<float>(max_code) && fa == std::floor(fa) &&
                  fb == std::floor(fb))) {
                bad = true;
                break;
            }
        }
    if (bad)
        return Status::error(ErrorCode::input, "polar", "",
                             "codes outside [0, " + std::to_string(max_code) + "] for " +
                                 std::string(to_string(l.bits)) + "-bit angles");
    detail::parallel_rows(in.height, in.width, resolve_threads(exec.threads), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < in.width; ++x) {
                const int ca = static_cast<int>(in.row(y)[2 * x]),
                          cb = static_cast<int>(in.row(y)[2 * x + 1]);
                const auto ia = static_cast<std::size_t>((ca - half) & mask);
                const auto ib = static_cast<std::size_t>((full ? 2 * cb : cb - half) & mask);
                const float sa = t.sin_data()[ia], ca_ = t.cos_data()[ia];
                const float sb = t.sin_data()[ib], cb_ = t.cos_data()[ib];
                float* d = dst.row(y) + 3 * x;
                d[0] = ca_ * sb;
                d[1] = sa;
                d[2] = ca_ * cb_;
            }
    });
    return {};
}

std::vector<std::string> polar_channel_names() {
    return {kChannelNames[0], kChannelNames[1]};
}

PixelBuffer polar_storage(const PolarMap& p) {
    const PixelType t = p.layout.storage();
    const ConstImageView v = p.angles.view();
    PixelBuffer out(t, v.width, v.height, 2);
    for (int y = 0; y < v.height; ++y) {
        const float* src = v.row(y);
        for (int i = 0; i < 2 * v.width; ++i) {
            if (t == PixelType::u8)
                out.row<std::uint8_t>(y)[i] = static_cast<std::uint8_t>(src[i]);
            else if (t == PixelType::u16)
                out.row<std::uint16_t>(y)[i] = static_cast<std::uint16_t>(src[i]);
            else
                out.row<float>(y)[i] = src[i];
        }
    }
    return out;
}

Result<PolarMap> polar_from_stored(
    const Image& stored, PixelType type,
    const std::vector<std::pair<std::string, std::string>>& attributes,
    const std::vector<std::string>& channel_names) {
    auto layout = PolarLayout::from_metadata(attributes);
    if (!layout) return layout.status();
    const PolarLayout& l = layout.value();
    auto bad = [](const std::string& cause) {
        return Status::error(ErrorCode::input, "polar map", "", cause);
    };
    if (stored.channels() != 2)
        return bad(std::to_string(stored.channels()) + " channels; a polar map has 2 (a, b)");
    const bool float_ok = l.bits == PolarBits::f32 && is_float(type);
    const bool int_ok = l.bits != PolarBits::f32 && type == l.storage();
    if (!float_ok && !int_ok)
        return bad(std::string(to_string(type)) + "-bit samples cannot hold " +
                   std::string(to_string(l.bits)) + "-bit angles");
    PolarMap p;
    p.layout = l;
    p.angles = stored;
    // Formats that sort channels by name (EXR) may hand them back in another
    // order: put latitude first when the names say where it is.
    if (channel_names.size() == 2 && channel_names[0] == kChannelNames[1] &&
        channel_names[1] == kChannelNames[0])
        for (std::size_t i = 0; i < p.angles.sample_count(); i += 2)
            std::swap(p.angles.data()[i], p.angles.data()[i + 1]);
    if (l.bits == PolarBits::f32) {
        for (std::size_t i = 0; i < p.angles.sample_count(); ++i)
            if (!std::isfinite(p.angles.data()[i]) || std::fabs(p.angles.data()[i]) > 4.0f)
                return bad("float angles must be finite radians in [-pi, pi]");
        return p;
    }
    const float max = static_cast<float>(unorm_max(type)),
                limit = static_cast<float>((1 << l.code_bits()) - 1);
    for (std::size_t i = 0; i < p.angles.sample_count(); ++i) {
        const float code = std::nearbyint(p.angles.data()[i] * max);
        if (!(code >= 0.0f && code <= limit))
            return bad("code " + std::to_string(code) + " is outside [0, " +
                       std::to_string(static_cast<int>(limit)) + "] for " +
                       std::string(to_string(l.bits)) + "-bit angles");
        p.angles.data()[i] = code;
    }
    return p;
}

}  // namespace bumpkit
