// The speed/accuracy sweep behind `bumpkit bench`.
#include "bumpkit/bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "bumpkit/height_to_normal.hpp"
#include "bumpkit/normal_codec.hpp"
#include "bumpkit/polar_transform.hpp"
#include "bumpkit/synth.hpp"

namespace bumpkit {
namespace {

constexpr double kPi = 3.14159265358979323846;

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool uses_polar(ShadeMethod m) {
    return m == ShadeMethod::polar || m == ShadeMethod::polar_lut;
}

struct ErrorStats {
    double max8 = 0, mean8 = 0, p999 = 0, max16 = 0;
    long nonfinite = 0;
};

ErrorStats compare(const Image& out, const Image& ref) {
    ErrorStats e;
    std::vector<float> d;
    d.reserve(out.sample_count());
    double sum = 0;
    for (std::size_t i = 0; i < std::min(out.sample_count(), ref.sample_count()); ++i) {
        const double v = out.data()[i];
        if (!std::isfinite(v)) {
            ++e.nonfinite;
            continue;
        }
        const double diff = std::abs(v - static_cast<double>(ref.data()[i]));
        e.max8 = std::max(e.max8, 255 * diff);
        e.max16 = std::max(e.max16, 65535 * diff);
        sum += 255 * diff;
        d.push_back(static_cast<float>(255 * diff));
    }
    if (d.empty()) return e;
    e.mean8 = sum / static_cast<double>(d.size());
    const auto k = static_cast<std::ptrdiff_t>(static_cast<double>(d.size() - 1) * 0.999);
    std::nth_element(d.begin(), d.begin() + k, d.end());
    e.p999 = d[static_cast<std::size_t>(k)];
    return e;
}

// Deterministic uniform [0, 1).
struct Rng {
    std::uint64_t s;
    double next() {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<double>(s >> 11) / 9007199254740992.0;
    }
};

// One vector into one frame, the way `method` computes it in float.
void transform_float(const BenchConfig& c, const SinCosTable* t, double ag, double bg,
                     const double v[3], float out[3]) {
    const float sa = static_cast<float>(std::sin(ag)), ca = static_cast<float>(std::cos(ag));
    const float sb = static_cast<float>(std::sin(bg)), cb = static_cast<float>(std::cos(bg));
    const float x = static_cast<float>(v[0]), y = static_cast<float>(v[1]),
                z = static_cast<float>(v[2]);
    if (c.method == ShadeMethod::tbn || c.method == ShadeMethod::reference) {
        float a0 = cb * x - sb * z, a1 = -sa * sb * x + ca * y - sa * cb * z,
              a2 = ca * sb * x + sa * y + ca * cb * z;
        const float inv = 1.0f / std::sqrt(a0 * a0 + a1 * a1 + a2 * a2);
        out[0] = a0 * inv, out[1] = a1 * inv, out[2] = a2 * inv;
        return;
    }
    double av, bv;
    polar_angles(v[0], v[1], v[2], av, bv);
    float sav, cav, sag, cag, sdb, cdb;
    if (c.method == ShadeMethod::polar_lut && t) {
        t->sincos(turn_from_radians(av), c.interp, sav, cav);
        t->sincos(turn_from_radians(ag), c.interp, sag, cag);
        t->sincos(static_cast<Turn>(turn_from_radians(bv) - turn_from_radians(bg)), c.interp, sdb,
                  cdb);
    } else {
        sav = std::sin(static_cast<float>(av)), cav = std::cos(static_cast<float>(av));
        sag = sa, cag = ca;
        sdb = std::sin(static_cast<float>(bv - bg)), cdb = std::cos(static_cast<float>(bv - bg));
    }
    polar_transform(sav, cav, sag, cag, sdb, cdb, out);
}

double transform_error(const BenchConfig& c, const BenchScene& s, bool half_vector, int samples) {
    std::optional<SinCosTable> table;
    if (c.method == ShadeMethod::polar_lut) table = SinCosTable::make(c.lut_size).value();
    Rng rng{99};
    double worst = 0;
    const bool plane = s.scene.geometry == Geometry::plane;
    const bool point = s.scene.light_type == LightType::point;
    for (int i = 0; i < samples; ++i) {
        const double ag = plane ? 0 : (rng.next() - 0.5) * kPi,
                     bg = plane ? 0 : (rng.next() - 0.5) * kPi;
        double v[3];
        if (point) {  // light directions vary per pixel: sample the upper hemisphere
            const double z = rng.next(), phi = 2 * kPi * rng.next(), r = std::sqrt(1 - z * z);
            v[0] = r * std::cos(phi), v[1] = r * std::sin(phi), v[2] = z;
        } else {
            const Vec3 l = s.scene.lights[0].vector;
            const double len = std::sqrt(l.x * l.x + l.y * l.y + l.z * l.z);
            v[0] = l.x / len, v[1] = l.y / len, v[2] = l.z / len;
        }
        if (half_vector) {
            v[2] += 1.0;  // + V (0, 0, 1)
            const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            for (double& x : v)
                x /= len;
        }
        const double sa = std::sin(ag), ca = std::cos(ag), sb = std::sin(bg), cb = std::cos(bg);
        const double exact[3] = {cb * v[0] - sb * v[2],
                                 -sa * sb * v[0] + ca * v[1] - sa * cb * v[2],
                                 ca * sb * v[0] + sa * v[1] + ca * cb * v[2]};
        float f[3];
        transform_float(c, table ? &*table : nullptr, ag, bg, v, f);
        const double fd[3] = {f[0], f[1], f[2]};
        worst = std::max(worst, angle_between_deg(exact, fd));
        if (plane && !point) break;  // one frame, one vector
    }
    return worst;
}

}  // namespace

std::string BenchConfig::name() const {
    // Built with append: GCC 12 warns falsely (-Wrestrict) on "literal" + string.
    std::string s(to_string(method));
    if (method == ShadeMethod::polar_lut) {
        s.append(" K=").append(std::to_string(lut_size)).append(" ");
        s.append(to_string(interp));
    }
    if (uses_polar(method)) {
        s.append(" ").append(to_string(bits));
        if (bits != PolarBits::f32) s.append("-bit");
    }
    return s;
}

std::vector<BenchScene> bench_scenes() {
    std::vector<BenchScene> s(4);
    s[0].name = "plane-dir";
    s[1].name = "plane-point";
    s[1].scene.light_type = LightType::point;
    s[1].scene.lights[0].vector = {-1.2, 1.5, 2.0};
    s[2].name = "sphere-dir";
    s[2].scene.geometry = Geometry::sphere;
    s[3].name = "sphere-point";
    s[3].scene.geometry = Geometry::sphere;
    s[3].scene.light_type = LightType::point;
    s[3].scene.lights[0].vector = {-1.2, 1.5, 2.0};
    for (BenchScene& b : s)
        if (b.scene.geometry != Geometry::plane) b.scene.width = b.scene.height = 384;
    return s;
}

std::vector<BenchMap> bench_corpus(int size, std::vector<BenchMap> real_maps, Status* status) {
    std::vector<BenchMap> maps;
    const struct {
        const char* name;
        HeightPattern pattern;
        double strength;
    } synthetic[] = {{"flat", HeightPattern::flat, 0.0},
                     {"bumps", HeightPattern::bumps, 0.3},
                     {"noise", HeightPattern::noise, 0.2},
                     {"steep", HeightPattern::steep, 1.0}};
    for (const auto& s : synthetic) {
        SynthOptions o;
        o.pattern = s.pattern;
        o.width = o.height = size;
        HeightToNormalOptions h;
        h.strength = s.strength;
        BenchMap m;
        m.name = s.name;
        if (Status st = height_to_normal(synth_height(o).view(), h, m.normals); !st) {
            if (status) *status = st;
            return {};
        }
        maps.push_back(std::move(m));
    }
    for (BenchMap& m : real_maps)
        maps.push_back(std::move(m));
    return maps;
}

std::vector<BenchConfig> bench_configs(const BenchOptions& o) {
    std::vector<BenchConfig> configs;
    for (ShadeMethod m : o.methods) {
        if (m == ShadeMethod::tbn || m == ShadeMethod::reference) {
            configs.push_back({m, 0, LutInterp::linear, PolarBits::f32});
        } else if (m == ShadeMethod::polar) {
            for (PolarBits b : o.bits)
                configs.push_back({m, 0, LutInterp::linear, b});
        } else if (m == ShadeMethod::polar_lut) {
            for (PolarBits b : o.bits)
                for (int k : o.lut_sizes)
                    for (LutInterp in : o.interps)
                        configs.push_back({m, k, in, b});
        }
    }
    return configs;
}

double transform_error_deg(const BenchConfig& config, int samples) {
    return transform_error(config, bench_scenes()[2], false, samples);
}

Result<std::vector<BenchResult>> run_bench(const std::vector<BenchMap>& maps,
                                           const std::vector<BenchScene>& scenes,
                                           const BenchOptions& o) {
    const std::vector<BenchConfig> configs = bench_configs(o);
    if (configs.empty()) return Status::error(ErrorCode::usage, "bench", "", "the sweep is empty");
    if (maps.empty()) return Status::error(ErrorCode::usage, "bench", "", "no maps to measure");
    if (o.repetitions < 1)
        return Status::error(ErrorCode::usage, "bench", "",
                             "BenchOptions::repetitions must be >= 1");
    // Every scene at every shininess of the sweep (or at its own).
    std::vector<BenchScene> sweep;
    for (const BenchScene& scene : scenes) {
        if (o.shininess.empty()) sweep.push_back(scene);
        for (double n : o.shininess) {
            if (!(n >= 1 && n <= 100000))
                return Status::error(ErrorCode::usage, "bench", "",
                                     "shininess must be in [1, 100000]");
            sweep.push_back(scene);
            sweep.back().scene.shininess = n;
        }
    }
    std::vector<BenchResult> rows;
    for (const BenchScene& scene : sweep) {
        for (const BenchMap& map : maps) {
            ShadeInputs normal_in;
            normal_in.normals = &map.normals;
            ShadeOptions ro;
            ro.method = ShadeMethod::reference;
            ro.exec = o.exec;
            Image reference;
            if (Status s = shade(normal_in, scene.scene, ro, reference); !s) return s;
            // Polar maps at every bit depth the sweep needs, made once.
            std::map<PolarBits, PolarMap> polar;
            for (const BenchConfig& c : configs)
                if (uses_polar(c.method) && !polar.count(c.bits)) {
                    PolarOptions po;
                    po.bits = c.bits;
                    po.exec = o.exec;
                    if (Status s = normals_to_polar(map.normals.view(), po, polar[c.bits], nullptr);
                        !s)
                        return s;
                }
            // The reference of each polar map: what a polar-map input is held to.
            std::map<PolarBits, Image> polar_reference;
            for (auto& [bits, pm] : polar) {
                ShadeInputs pin;
                pin.polar = &pm;
                if (Status s = shade(pin, scene.scene, ro, polar_reference[bits]); !s) return s;
            }
            std::vector<PreparedShade> prepared;
            for (const BenchConfig& c : configs) {
                ShadeInputs in;
                if (uses_polar(c.method))
                    in.polar = &polar[c.bits];
                else
                    in.normals = &map.normals;
                ShadeOptions so;
                so.method = c.method;
                so.lut_size = c.lut_size ? c.lut_size : 4096;
                so.lut_interp = c.interp;
                so.exec = o.exec;
                auto p = prepare_shade(in, scene.scene, so);
                if (!p) return p.status();
                prepared.push_back(std::move(p).value());
            }
            std::vector<Image> outputs(configs.size());
            std::vector<std::vector<double>> times(configs.size());
            for (std::size_t i = 0; i < configs.size(); ++i)  // warm-up (and the output's pages)
                if (Status s = prepared[i].render(outputs[i]); !s) return s;
            for (int rep = 0; rep < o.repetitions; ++rep)
                for (std::size_t i = 0; i < configs.size();
                     ++i) {  // interleaved: drift hits all alike
                    const auto t0 = std::chrono::steady_clock::now();
                    if (Status s = prepared[i].render(outputs[i]); !s) return s;
                    const auto t1 = std::chrono::steady_clock::now();
                    times[i].push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
                }
            const double pixels = static_cast<double>(outputs[0].width()) * outputs[0].height();
            double tbn_ns = 0;
            for (std::size_t i = 0; i < configs.size(); ++i)
                if (configs[i].method == ShadeMethod::tbn) tbn_ns = median(times[i]) / pixels;
            for (std::size_t i = 0; i < configs.size(); ++i) {
                BenchResult r;
                r.scene = scene.name;
                r.shininess = scene.scene.shininess;
                r.map = map.name;
                r.config = configs[i];
                const double med = median(times[i]);
                r.ns_per_pixel = med / pixels;
                const auto [lo, hi] = std::minmax_element(times[i].begin(), times[i].end());
                r.ns_spread = med > 0 ? (*hi - *lo) / med : 0;
                r.speed_vs_tbn = tbn_ns > 0 && r.ns_per_pixel > 0 ? tbn_ns / r.ns_per_pixel : 0;
                const ErrorStats e = compare(outputs[i], reference);
                r.err8_max = e.max8, r.err8_mean = e.mean8, r.err8_p999 = e.p999,
                r.err16_max = e.max16;
                r.err8_codes = uses_polar(configs[i].method)
                                   ? compare(outputs[i], polar_reference[configs[i].bits]).max8
                                   : e.max8;
                r.nonfinite = e.nonfinite;
                r.ops = prepared[i].plan().ops;
                rows.push_back(r);
            }
        }
    }
    // Aggregated rows: per (scene, shininess, config), median time over maps,
    // worst errors.
    std::vector<BenchResult> all;
    for (const BenchScene& scene : sweep)
        for (const BenchConfig& c : configs) {
            BenchResult a;
            a.scene = scene.name;
            a.shininess = scene.scene.shininess;
            a.map = "all";
            a.config = c;
            std::vector<double> ns, speed;
            for (const BenchResult& r : rows)
                if (r.scene == scene.name && r.shininess == a.shininess &&
                    r.config.name() == c.name()) {
                    ns.push_back(r.ns_per_pixel);
                    speed.push_back(r.speed_vs_tbn);
                    a.ns_spread = std::max(a.ns_spread, r.ns_spread);
                    a.err8_max = std::max(a.err8_max, r.err8_max);
                    a.err8_mean = std::max(a.err8_mean, r.err8_mean);
                    a.err8_p999 = std::max(a.err8_p999, r.err8_p999);
                    a.err16_max = std::max(a.err16_max, r.err16_max);
                    a.err8_codes = std::max(a.err8_codes, r.err8_codes);
                    a.nonfinite += r.nonfinite;
                    a.ops = r.ops;
                }
            a.ns_per_pixel = median(ns);
            a.speed_vs_tbn = median(speed);
            a.transform_deg_l = transform_error(c, scene, false, 2000);
            a.transform_deg_h = transform_error(c, scene, true, 2000);
            all.push_back(a);
        }
    for (BenchResult& a : all) {
        a.pareto = true;
        for (const BenchResult& b : all)
            if (b.scene == a.scene && b.shininess == a.shininess && &b != &a &&
                b.ns_per_pixel <= a.ns_per_pixel && b.err8_max <= a.err8_max &&
                (b.ns_per_pixel < a.ns_per_pixel || b.err8_max < a.err8_max))
                a.pareto = false;
    }
    rows.insert(rows.end(), all.begin(), all.end());
    return rows;
}

}  // namespace bumpkit
