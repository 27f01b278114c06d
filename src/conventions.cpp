#include "bumpkit/conventions.hpp"

namespace bumpkit {

double angle_between_deg(const double a[3], const double b[3]) {
    const double cx = a[1] * b[2] - a[2] * b[1];
    const double cy = a[2] * b[0] - a[0] * b[2];
    const double cz = a[0] * b[1] - a[1] * b[0];
    const double cross = std::sqrt(cx * cx + cy * cy + cz * cz);
    const double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    if (cross == 0.0 && dot == 0.0) return 0.0;
    return std::atan2(cross, dot) * (180.0 / 3.14159265358979323846);
}

}  // namespace bumpkit
