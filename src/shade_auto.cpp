// Shading: how `--method auto` chooses.
//
// The fastest method whose measured error on the scene class meets the
// tolerance. Measurements: `bumpkit_bench --benchmark_filter=Shade` and the
// method-vs-reference tests (tests/unit/test_shade.cpp); see
// docs/performance.md, section shade. Until `bumpkit bench` (issue 5)
// produces these per machine, this table is the documented default.
#include "shade_internal.hpp"

namespace bumpkit::detail {

namespace {
struct Measured {
    ShadeMethod method;
    double max_levels;  // max error vs reference on the test scenes, 8-bit levels
};
}  // namespace

ShadeMethod choose_automatic(const ShadePlan& p, double tolerance, std::string& why) {
    // Fastest first, per scene class (see docs/performance.md).
    static const Measured plane_const[] = {
        {ShadeMethod::tbn, 0.01}, {ShadeMethod::polar_lut, 0.02}, {ShadeMethod::polar, 0.01}};
    static const Measured other[] = {
        {ShadeMethod::tbn, 0.01}, {ShadeMethod::polar_lut, 0.02}, {ShadeMethod::polar, 0.01}};
    const bool constant = p.identity_frame && !p.light_per_pixel && !p.view_per_pixel;
    for (const Measured& m : constant ? plane_const : other)
        if (m.max_levels <= tolerance) {
            why = "auto: fastest measured method within " + std::to_string(tolerance) +
                  " 8-bit levels";
            return m.method;
        }
    why = "auto: no method meets the tolerance; using the reference";
    return ShadeMethod::reference;
}

}  // namespace bumpkit::detail
