// bumpkit: measuring the speed/accuracy trade of every shading method.
//
// A sweep renders each configuration (method, table size and lookup, polar
// bit depth) of each scene on each map, interleaving repetitions so the
// machine's drift hits all configurations alike, and compares every output
// with the float64 reference of the same scene and map. Times are medians
// of repetitions after a warm-up; speeds are ratios against `tbn` measured
// in the same run.
#pragma once

#include <string>
#include <vector>

#include "bumpkit/image.hpp"
#include "bumpkit/shade.hpp"

namespace bumpkit {

/// One point of the sweep.
struct BenchConfig {
    ShadeMethod method = ShadeMethod::tbn;
    int lut_size = 0;                      ///< polar-lut only
    LutInterp interp = LutInterp::linear;  ///< polar-lut only
    PolarBits bits = PolarBits::f32;       ///< polar methods: angle storage of the polar map
    /// e.g. "polar-lut K=4096 linear 16-bit".
    std::string name() const;
};

/// A standard scene: plane or sphere, directional or point light.
struct BenchScene {
    std::string name;  ///< "plane-dir", "plane-point", "sphere-dir", "sphere-point"
    ShadeScene scene;
};
std::vector<BenchScene> bench_scenes();  ///< the four standard scenes

struct BenchMap {
    std::string name;
    Image normals;  ///< 3 channels, Y-up frame
};

/// The built-in corpus: flat, smooth bumps, high-frequency noise and steep
/// normals (synthetic, `size` x `size`), then `real_maps` (normal maps the
/// caller has read and decoded: the library reads no file; the CLI's
/// --corpus-dir and --corpus-map).
std::vector<BenchMap> bench_corpus(int size, std::vector<BenchMap> real_maps, Status* status);

struct BenchOptions {
    std::vector<ShadeMethod> methods{ShadeMethod::tbn, ShadeMethod::polar, ShadeMethod::polar_lut};
    std::vector<int> lut_sizes{256, 1024, 4096, 16384, 65536};
    std::vector<LutInterp> interps{LutInterp::nearest, LutInterp::linear};
    std::vector<PolarBits> bits{PolarBits::b8, PolarBits::b12, PolarBits::b16, PolarBits::f32};
    /// Specular exponents each scene is measured at (every scene once per
    /// value); empty: each scene's own. The auto table is measured at
    /// 1, 64, 1000 and 10000 (scripts/auto-table-inc.sh).
    std::vector<double> shininess;
    int repetitions = 5;
    Execution exec;
};

/// The configurations a sweep runs (every method; each table size, lookup
/// and bit depth for the polar methods), in a fixed order.
std::vector<BenchConfig> bench_configs(const BenchOptions& options);

struct BenchResult {
    std::string scene, map;  ///< map "all" in the aggregated rows
    double shininess = 64;   ///< the scene's specular exponent n
    BenchConfig config;
    double ns_per_pixel = 0;  ///< median over repetitions
    double ns_spread = 0;     ///< (max - min) / median over repetitions
    double speed_vs_tbn = 0;  ///< > 1: faster than tbn in the same run; 0: tbn not measured
    double err8_max = 0, err8_mean = 0,
           err8_p999 = 0;  ///< vs reference, 8-bit levels of linear output
    double err16_max = 0;  ///< vs reference, 16-bit levels
    /// Max error (8-bit levels) against the reference rendered from the same
    /// polar map the method read: the method's own error, without the
    /// storage error of the angles (what a polar-map input sees). tbn: err8_max.
    double err8_codes = 0;
    double transform_deg_l = 0, transform_deg_h = 0;  ///< max angle error of L' and H'
    long nonfinite = 0;                               ///< NaN/Inf samples in the output (must be 0)
    OpCounts ops;
    bool pareto = false;  ///< no other config is both faster and more accurate (per scene)
};

/// Runs the sweep. Returns per (scene, shininess, map, config) rows followed
/// by one aggregated row per (scene, shininess, config) with map "all":
/// median time over maps, worst errors; the Pareto front is marked on the
/// aggregated rows (per scene and shininess).
Result<std::vector<BenchResult>> run_bench(const std::vector<BenchMap>& maps,
                                           const std::vector<BenchScene>& scenes,
                                           const BenchOptions& options);

/// Max angle error (degrees) of the tangent-space vectors a method computes
/// (L' from eq. 5 or the 3x3 transform) against float64, over random
/// frames and vectors.
double transform_error_deg(const BenchConfig& config, int samples = 20000);

/// Output formats of a sweep.
std::string bench_table(const std::vector<BenchResult>& results, bool aggregated_only);
std::string bench_json(const std::vector<BenchResult>& results, const std::string& machine);
std::string bench_csv(const std::vector<BenchResult>& results);
/// Error (log scale) against time per pixel per scene and shininess, the front drawn.
std::string bench_svg(const std::vector<BenchResult>& results);

/// The auto table `shade --method auto` reads (version 2): aggregated rows as
/// "scene,shininess,method,lut_size,interp,bits,ns_per_pixel,err8_max,err8_codes"
/// lines under a "# bumpkit auto table v2" header. shade also reads version 1
/// (7 columns, no shininess, no err8_codes: taken as measured at n = 64).
std::string bench_auto_table(const std::vector<BenchResult>& results);

/// The adversarial corpus: worst case per method (see bench_extremes.cpp).
struct ExtremeResult {
    std::string method;
    long nonfinite = 0;       ///< NaN/Inf outputs (must be 0)
    double worst_levels = 0;  ///< max error vs reference over the finite cases, 8-bit levels
    std::string worst_case;   ///< which case gave it
    /// (n, worst error at that shininess) for n = 1, 64, 1000, 10000.
    std::vector<std::pair<double, double>> worst_by_shininess;
};
std::vector<ExtremeResult> run_extremes(const Execution& exec);
std::string extremes_table(const std::vector<ExtremeResult>& results);

}  // namespace bumpkit
