// bumpkit: synthetic height maps for tests, benchmarks and demos.
//
// Every pattern is deterministic (same options, same image, on every machine)
// and periodic over the image, so it tiles. Heights are in [0, 1].
#pragma once

#include <cstdint>

#include "bumpkit/enum_names.hpp"
#include "bumpkit/image.hpp"

namespace bumpkit {

enum class HeightPattern {
    flat,   ///< constant 0.5
    ramp,   ///< h = x / width (not periodic: a ramp cannot tile)
    bumps,  ///< sum of a few smooth periodic sinusoids (low frequency)
    noise,  ///< periodic value noise over 4 octaves (high frequency)
    steep,  ///< a grid of cones and sharp steps (large slopes, edges)
    dome,   ///< a hemisphere of radius min(w, h) / 2 in the centre, 0 outside
};

template <>
struct EnumNames<HeightPattern> {
    static constexpr std::array<std::pair<HeightPattern, std::string_view>, 6> table{{
        {HeightPattern::flat, "flat"},
        {HeightPattern::ramp, "ramp"},
        {HeightPattern::bumps, "bumps"},
        {HeightPattern::noise, "noise"},
        {HeightPattern::steep, "steep"},
        {HeightPattern::dome, "dome"},
    }};
};

struct SynthOptions {
    HeightPattern pattern = HeightPattern::bumps;
    int width = 256;
    int height = 256;
    std::uint32_t seed = 1;
};

/// A one-channel height image of the requested pattern. Returns an empty
/// image for non-positive sizes.
Image synth_height(const SynthOptions& options);

}  // namespace bumpkit
