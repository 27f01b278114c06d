// bumpkit: parsers for the small values options carry ("x,y,z", "r,g,b",
// "U,V", "WxH"). One spelling each, shared by the CLI and any other front
// end; they accept finite decimal numbers only and reject everything else.
#pragma once

#include <optional>
#include <string_view>

#include "bumpkit/shade.hpp"

namespace bumpkit {

/// "x,y,z": three finite numbers separated by commas (spaces allowed).
std::optional<Vec3> parse_vec3(std::string_view text);

/// "r,g,b" or a single "v" meaning v,v,v.
std::optional<Vec3> parse_rgb(std::string_view text);

/// "a,b": two finite numbers.
std::optional<std::pair<double, double>> parse_pair(std::string_view text);

/// "WxH" or "N" (N x N): positive integers up to 65536.
std::optional<std::pair<int, int>> parse_size(std::string_view text);

}  // namespace bumpkit
