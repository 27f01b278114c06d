// bumpkit: colour conversion (the OpenColorIO adapter).
//
// All colour handling goes through OpenColorIO. Normal, height and polar
// maps never pass through here: they are data. OCIO 2.1 (Debian 12) ships no
// built-in configs, so bumpkit carries its own (builtin_config_text):
//     "Linear Rec.709"  scene_linear, the reference space shading works in
//     "sRGB texture"    sRGB primaries, sRGB transfer (piecewise, 2.4 / 0.055)
//     "Raw"             data, never converted
// A user config comes from --ocio-config FILE or $OCIO.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bumpkit/image.hpp"
#include "bumpkit/status.hpp"

namespace bumpkit {

class ColorConfig {
public:
    /// bumpkit's built-in config.
    static Result<ColorConfig> builtin();
    /// A config file (OCIO YAML).
    static Result<ColorConfig> from_file(const std::string& path);
    /// `path` when not empty, else $OCIO when set, else the built-in config.
    static Result<ColorConfig> resolve(const std::string& path);

    /// The YAML text of the built-in config.
    static const char* builtin_config_text() noexcept;

    /// "built-in" or the file the config came from.
    const std::string& source() const noexcept { return source_; }
    std::vector<std::string> colorspaces() const;
    bool has_colorspace(const std::string& name) const;
    /// The name of the scene_linear role's colour space.
    std::string scene_linear() const;

    /// Converts the first 3 channels of `image` in place (alpha untouched).
    Status convert(ImageView image, const std::string& from, const std::string& to) const;

    /// Converts float RGB(A) samples and stores them as `type` (OCIO does the
    /// quantization for 8 and 16 bits); alpha is copied (quantized).
    Status convert_to_buffer(ConstImageView image, const std::string& from, const std::string& to,
                             PixelType type, PixelBuffer& out) const;

private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
    std::string source_;
};

}  // namespace bumpkit
