// Decoding stored normal maps; octahedral encoding.
#include "bumpkit/normal_codec.hpp"

#include <algorithm>
#include <cmath>

namespace bumpkit {

Status decode_normals(ConstImageView in, PixelType type, const NormalDecodeOptions& o, Image& out) {
    if (in.empty()) return Status::error(ErrorCode::input, "decode", "", "the normal map is empty");
    const bool two = in.channels < 3;
    if (two && !o.reconstruct_z)
        return Status::error(
            ErrorCode::usage, "decode", "",
            std::to_string(in.channels) +
                "-channel image: a normal map needs 3 channels (use --reconstruct-z "
                "for X/Y maps)");
    const bool unorm = !is_float(type);
    const float sy = o.y == YConvention::down ? -1.0f : 1.0f;
    out = Image::uninitialized(in.width, in.height, 3);
    for (int y = 0; y < in.height; ++y) {
        const float* src = in.row(y);
        float* dst = out.view().row(y);
        for (int x = 0; x < in.width; ++x) {
            const float* p = src + static_cast<std::ptrdiff_t>(x) * in.channels;
            auto decode = [&](float v) { return unorm ? v * 2.0f - 1.0f : v; };
            const float nx = decode(p[0]);
            const float ny = in.channels >= 2 ? decode(p[1]) : 0.0f;
            float nz;
            if (two) {
                const float r = 1.0f - nx * nx - ny * ny;
                nz = r > 0.0f ? std::sqrt(r) : 0.0f;  // NaN inputs give r = NaN -> 0
            } else {
                nz = decode(p[2]);
            }
            dst[3 * x + 0] = nx;
            dst[3 * x + 1] = sy * ny;
            dst[3 * x + 2] = nz;
        }
    }
    return {};
}

void octahedral_encode(const double n[3], double& u, double& v) noexcept {
    const double l1 = std::abs(n[0]) + std::abs(n[1]) + std::abs(n[2]);
    double px = n[0] / l1, py = n[1] / l1;
    if (n[2] < 0.0) {
        const double ox = (1.0 - std::abs(py)) * (px >= 0.0 ? 1.0 : -1.0);
        const double oy = (1.0 - std::abs(px)) * (py >= 0.0 ? 1.0 : -1.0);
        px = ox;
        py = oy;
    }
    u = px;
    v = py;
}

void octahedral_decode(double u, double v, double n[3]) noexcept {
    double x = u, y = v;
    const double z = 1.0 - std::abs(u) - std::abs(v);
    if (z < 0.0) {
        x = (1.0 - std::abs(v)) * (u >= 0.0 ? 1.0 : -1.0);
        y = (1.0 - std::abs(u)) * (v >= 0.0 ? 1.0 : -1.0);
    }
    const double l = std::sqrt(x * x + y * y + z * z);
    n[0] = x / l;
    n[1] = y / l;
    n[2] = z / l;
}

}  // namespace bumpkit
