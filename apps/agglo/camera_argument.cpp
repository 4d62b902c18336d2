#include "camera_argument.hpp"

#include "argument_file.hpp"

#include <agglo/core/error.hpp>

#include <string>
#include <vector>

namespace agglo::app {

Camera parse_camera(std::string_view text) {
    const std::string quoted = "camera '" + std::string(text) + "': ";
    const std::vector<float> values = parse_number_list(text, quoted);
    if (values.size() != 7)
        throw InputError(quoted + "expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found " + std::to_string(values.size()));
    Camera camera;
    camera.eye = {values[0], values[1], values[2]};
    camera.target = {values[3], values[4], values[5]};
    camera.vertical_fov_degrees = values[6];
    if (camera.eye == camera.target) throw InputError(quoted + "the eye and the target are the same point");
    if (!(camera.vertical_fov_degrees > 0 && camera.vertical_fov_degrees < 180))
        throw InputError(quoted + "the field of view must be between 0 and 180 degrees");
    return camera;
}

Camera camera_argument(const std::string& text) {
    if (!text.starts_with('@')) return parse_camera(text);
    const std::string path = text.substr(1);
    const std::vector<ArgumentLine> lines = argument_file_lines(path);
    if (lines.empty()) throw InputError(path + ": no camera line (ex,ey,ez,tx,ty,tz,fov)");
    try {
        return parse_camera(lines.front().text);
    } catch (const InputError& error) {
        throw InputError(path + ":" + std::to_string(lines.front().number) + ": " + error.what());
    }
}

} // namespace agglo::app
