#pragma once
// `--area-light` of `agglo lightcuts`: the primary lights of a VPL set, on the command line or
// in a light file.

#include <agglo/lightcuts/light_sets.hpp>

#include <glm/vec3.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace agglo::app {

/// Parses "cx,cy,cz,nx,ny,nz,side[,power|,r,g,b]": a square area light of side `side` centred
/// on c, emitting to the side of n, with flux `power` per channel (or r,g,b; `default_power`
/// when left out). Throws InputError naming the bad part.
[[nodiscard]] AreaLight parse_area_light(std::string_view text, const glm::vec3& default_power);

/// --area-light's value: one or more lights separated by ';', or @FILE with one light per line
/// ('#' comments, blank lines and spaces allowed). Errors name the file and the line.
[[nodiscard]] std::vector<AreaLight> area_light_argument(const std::string& text, const glm::vec3& default_power);

} // namespace agglo::app
