// Scene options shared by shade and bench: geometry, lights, view, material.
#pragma once

#include "common.hpp"

namespace bumpkit::cli {

struct SceneArgs {
    ShadeScene scene;
    std::vector<std::string> lights, light_colors;
    std::vector<double> intensities;
    std::string ambient, view, tile, size, background;
};

/// Registers --geometry, --tile, --size, --background, --light, --light-type,
/// --light-color, --intensity, --ambient, --view, --projection, --distance,
/// --kd, --ks, --shininess.
void add_scene_options(CLI::App* sub, SceneArgs& a);

/// Turns the option strings into a.scene (CLI11 already checked their forms).
Status build_scene(SceneArgs& a);

}  // namespace bumpkit::cli
