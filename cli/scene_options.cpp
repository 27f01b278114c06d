// Scene options shared by shade and bench.
#include "scene_options.hpp"

namespace bumpkit::cli {

void add_scene_options(CLI::App* sub, SceneArgs& a) {
    const auto vec3 =
        parsed_as([](const std::string& s) { return parse_vec3(s).has_value(); }, "x,y,z");
    const auto rgb = parsed_as([](const std::string& s) { return parse_rgb(s).has_value(); },
                               "r,g,b or one value");
    add_enum(sub, "--geometry", a.scene.geometry, "Surface the map is applied to");
    sub->add_option("--tile", a.tile, "Repeat the map U,V times (default 1,1)")
        ->check(parsed_as([](const std::string& s) { return parse_pair(s).has_value(); }, "U,V"));
    sub->add_option("--size", a.size,
                    "Output size WxH (default: the map's size for plane, 512x512)")
        ->check(parsed_as([](const std::string& s) { return parse_size(s).has_value(); }, "WxH"));
    sub->add_option("--background", a.background,
                    "Linear RGB outside the object, or 'transparent' (RGBA)")
        ->check(parsed_as(
            [](const std::string& s) { return s == "transparent" || parse_rgb(s).has_value(); },
            "r,g,b or transparent"));
    sub->add_option("--light", a.lights,
                    "Direction toward the light (or position for point lights); repeatable")
        ->check(vec3)
        ->type_name("x,y,z");
    add_enum(sub, "--light-type", a.scene.light_type, "Light kind (all lights)");
    sub->add_option("--light-color", a.light_colors,
                    "Linear RGB per light (once for all, or once per light)")
        ->check(rgb);
    sub->add_option("--intensity", a.intensities,
                    "Intensity per light (once for all, or once per light)")
        ->check(Range(0.0, 1e6));
    sub->add_option("--ambient", a.ambient, "Ambient linear RGB (default 0.03)")->check(rgb);
    sub->add_option("--view", a.view, "Direction toward the viewer (default 0,0,1)")->check(vec3);
    add_enum(sub, "--projection", a.scene.projection,
             "ortho: V constant; perspective: V per pixel");
    sub->add_option("--distance", a.scene.camera_distance, "Perspective camera distance (> 1)")
        ->check(Range(1.0001, 1e6))
        ->capture_default_str();
    sub->add_option("--kd", a.scene.kd, "Diffuse coefficient")
        ->check(Range(0.0, 1e3))
        ->capture_default_str();
    sub->add_option("--ks", a.scene.ks, "Specular coefficient (0: no specular term)")
        ->check(Range(0.0, 1e3))
        ->capture_default_str();
    sub->add_option("--shininess", a.scene.shininess, "Specular exponent n")
        ->check(Range(1.0, 100000.0))
        ->capture_default_str();
}

// Turns the option strings into the scene (CLI11 already checked the forms).
Status build_scene(SceneArgs& a) {
    ShadeScene& s = a.scene;
    if (!a.lights.empty()) {
        s.lights.clear();
        for (const std::string& l : a.lights)
            s.lights.push_back(Light{*parse_vec3(l), {1, 1, 1}, 1.0});
    }
    auto per_light = [&](std::size_t count, const char* name) -> Status {
        if (count > 1 && count != s.lights.size())
            return Status::error(ErrorCode::usage, name, "",
                                 "give it once (all lights) or once per --light (" +
                                     std::to_string(s.lights.size()) + " lights, " +
                                     std::to_string(count) + " values)");
        return {};
    };
    if (Status st = per_light(a.light_colors.size(), "--light-color"); !st) return st;
    if (Status st = per_light(a.intensities.size(), "--intensity"); !st) return st;
    for (std::size_t i = 0; i < s.lights.size(); ++i) {
        if (!a.light_colors.empty())
            s.lights[i].color = *parse_rgb(a.light_colors[a.light_colors.size() > 1 ? i : 0]);
        if (!a.intensities.empty())
            s.lights[i].intensity = a.intensities[a.intensities.size() > 1 ? i : 0];
    }
    if (!a.ambient.empty()) s.ambient = *parse_rgb(a.ambient);
    if (!a.view.empty()) s.view = *parse_vec3(a.view);
    if (!a.tile.empty()) std::tie(s.tile_u, s.tile_v) = *parse_pair(a.tile);
    if (!a.size.empty()) std::tie(s.width, s.height) = *parse_size(a.size);
    if (a.background == "transparent")
        s.transparent_background = true;
    else if (!a.background.empty())
        s.background = *parse_rgb(a.background);
    return {};
}

}  // namespace bumpkit::cli
