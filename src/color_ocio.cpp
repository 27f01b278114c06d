// The OpenColorIO adapter: the only code in bumpkit that touches colour.
// OCIO exceptions stop here and become a Status.
#include <OpenColorIO/OpenColorIO.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "bumpkit/color.hpp"

#include "bumpkit/execution.hpp"
#include "parallel.hpp"

namespace OCIO = OCIO_NAMESPACE;

namespace bumpkit {

struct ColorConfig::Impl {
    OCIO::ConstConfigRcPtr config;
};

namespace {

constexpr const char* kBuiltin = R"(ocio_profile_version: 2

description: bumpkit built-in config (Linear Rec.709 reference, sRGB texture, Raw)

roles:
  default: Raw
  scene_linear: Linear Rec.709
  data: Raw
  reference: Linear Rec.709
  color_picking: sRGB texture
  texture_paint: sRGB texture
  matte_paint: sRGB texture
  color_timing: sRGB texture
  compositing_log: sRGB texture

file_rules:
  - !<Rule> {name: Default, colorspace: default}

displays:
  sRGB:
    - !<View> {name: Standard, colorspace: sRGB texture}
    - !<View> {name: Raw, colorspace: Raw}

active_displays: [sRGB]
active_views: [Standard, Raw]

colorspaces:
  - !<ColorSpace>
    name: Linear Rec.709
    family: Linear
    encoding: scene-linear
    description: Scene-linear Rec.709 / sRGB primaries, the reference space
    isdata: false

  - !<ColorSpace>
    name: sRGB texture
    family: Texture
    encoding: sdr-video
    description: sRGB primaries with the piecewise sRGB transfer (IEC 61966-2-1)
    isdata: false
    to_scene_reference: !<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055}

  - !<ColorSpace>
    name: Raw
    family: Data
    encoding: data
    description: Data (normal, height, gloss maps), never converted
    isdata: true
)";

Status color_error(const std::string& what, const std::string& file, const std::string& cause) {
    std::string one = cause;
    std::replace(one.begin(), one.end(), '\n', ' ');
    return Status::error(ErrorCode::input, what, file, one);
}

}  // namespace

const char* ColorConfig::builtin_config_text() noexcept {
    return kBuiltin;
}

Result<ColorConfig> ColorConfig::builtin() {
    try {
        std::istringstream text(kBuiltin);
        auto impl = std::make_shared<Impl>();
        impl->config = OCIO::Config::CreateFromStream(text);
        impl->config->validate();
        ColorConfig c;
        c.impl_ = impl;
        c.source_ = "built-in";
        return c;
    } catch (const OCIO::Exception& e) {
        return Status::error(ErrorCode::internal, "color", "built-in config", e.what());
    }
}

Result<ColorConfig> ColorConfig::from_file(const std::string& path) {
    try {
        auto impl = std::make_shared<Impl>();
        impl->config = OCIO::Config::CreateFromFile(path.c_str());
        impl->config->validate();
        ColorConfig c;
        c.impl_ = impl;
        c.source_ = path;
        return c;
    } catch (const OCIO::Exception& e) {
        return color_error("ocio config", path, std::string("cannot load: ") + e.what());
    }
}

Result<ColorConfig> ColorConfig::resolve(const std::string& path) {
    if (!path.empty()) return from_file(path);
    const char* env = std::getenv("OCIO");
    if (env != nullptr && *env != '\0') return from_file(env);
    return builtin();
}

std::vector<std::string> ColorConfig::colorspaces() const {
    std::vector<std::string> names;
    for (int i = 0; i < impl_->config->getNumColorSpaces(); ++i)
        names.emplace_back(impl_->config->getColorSpaceNameByIndex(i));
    return names;
}

bool ColorConfig::has_colorspace(const std::string& name) const {
    return impl_->config->getColorSpace(name.c_str()) != nullptr;
}

std::string ColorConfig::scene_linear() const {
    auto cs = impl_->config->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
    return cs ? cs->getName() : std::string();
}

namespace {

Result<OCIO::ConstProcessorRcPtr> processor(const OCIO::ConstConfigRcPtr& config,
                                            const std::string& source, const std::string& from,
                                            const std::string& to) {
    for (const std::string* name : {&from, &to})
        if (!config->getColorSpace(name->c_str()))
            return color_error("color", source,
                               "no colour space named '" + *name + "' in this config");
    try {
        return config->getProcessor(from.c_str(), to.c_str());
    } catch (const OCIO::Exception& e) {
        return color_error("color", source, e.what());
    }
}

OCIO::BitDepth bit_depth(PixelType t) {
    switch (t) {
    case PixelType::u8: return OCIO::BIT_DEPTH_UINT8;
    case PixelType::u16: return OCIO::BIT_DEPTH_UINT16;
    default: return OCIO::BIT_DEPTH_F32;
    }
}

}  // namespace

Status ColorConfig::convert(ImageView image, const std::string& from, const std::string& to) const {
    if (from == to) return {};
    auto p = processor(impl_->config, source_, from, to);
    if (!p) return p.status();
    try {
        auto cpu = p.value()->getDefaultCPUProcessor();
        for (int y = 0; y < image.height; ++y) {
            OCIO::PackedImageDesc desc(image.row(y), image.width, 1, image.channels);
            cpu->apply(desc);
        }
    } catch (const OCIO::Exception& e) {
        return color_error("color", source_, e.what());
    }
    return {};
}

Status ColorConfig::convert_to_buffer(ConstImageView image, const std::string& from,
                                      const std::string& to, PixelType type,
                                      PixelBuffer& out) const {
    auto p = processor(impl_->config, source_, from, to);
    if (!p) return p.status();
    out.reset(type, image.width, image.height, image.channels);
    try {
        auto cpu = p.value()->getOptimizedCPUProcessor(OCIO::BIT_DEPTH_F32, bit_depth(type),
                                                       OCIO::OPTIMIZATION_DEFAULT);
        const auto stride = static_cast<std::ptrdiff_t>(out.row_bytes());
        // Rows in parallel: a CPU processor is immutable and its apply()
        // thread-safe; each row is converted alone, so the bytes do not
        // depend on the thread count.
        std::byte* bytes = out.bytes();
        detail::parallel_rows(image.height, image.width, resolve_threads(0), [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                OCIO::PackedImageDesc src(const_cast<float*>(image.row(y)), image.width, 1,
                                          image.channels);
                OCIO::PackedImageDesc dst(bytes + y * stride, image.width, 1, image.channels,
                                          bit_depth(type), OCIO::AutoStride, OCIO::AutoStride,
                                          OCIO::AutoStride);
                cpu->apply(src, dst);
            }
        });
    } catch (const OCIO::Exception& e) {
        return color_error("color", source_, e.what());
    }
    return {};
}

}  // namespace bumpkit
