#pragma once
// `--camera` of `agglo render`: seven numbers on the command line or in a file.

#include <agglo/render/camera.hpp>

#include <string>
#include <string_view>

namespace agglo::app {

/// Parses "ex,ey,ez,tx,ty,tz,fov" (seven finite numbers, eye != target, 0 < fov < 180).
/// Throws InputError naming the bad part.
[[nodiscard]] Camera parse_camera(std::string_view text);

/// --camera's value: the seven numbers, or @FILE whose first line that is not blank or a '#'
/// comment holds them (spaces allowed). Errors name the file and the line.
[[nodiscard]] Camera camera_argument(const std::string& text);

} // namespace agglo::app
