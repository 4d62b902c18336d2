#include "light_argument.hpp"

#include "argument_file.hpp"

#include <agglo/core/error.hpp>

#include <string>

namespace agglo::app {

namespace {

/// Enough for any hand-written light rig, small enough that a wrong file fails fast.
constexpr std::size_t max_area_lights = 4096;

} // namespace

AreaLight parse_area_light(std::string_view text, const glm::vec3& default_power) {
    const std::string quoted = "area light '" + std::string(text) + "': ";
    const std::vector<float> v = parse_number_list(text, quoted);
    if (v.size() != 7 && v.size() != 8 && v.size() != 10)
        throw InputError(quoted + "expected 7, 8 or 10 numbers cx,cy,cz,nx,ny,nz,side[,power|,r,g,b], found " +
                         std::to_string(v.size()));
    const glm::vec3 power = v.size() == 7   ? default_power
                            : v.size() == 8 ? glm::vec3(v[7])
                                            : glm::vec3(v[7], v[8], v[9]);
    if (power.x < 0 || power.y < 0 || power.z < 0 || !(power.x + power.y + power.z > 0))
        throw InputError(quoted + "the power must not be negative and not all zero");
    const glm::vec3 normal(v[3], v[4], v[5]);
    if (normal == glm::vec3(0)) throw InputError(quoted + "the normal nx,ny,nz is zero");
    if (!(v[6] > 0)) throw InputError(quoted + "the side must be positive");
    try {
        return square_area_light({v[0], v[1], v[2]}, normal, v[6], power);
    } catch (const InputError& error) {
        throw InputError(quoted + error.what());
    }
}

std::vector<AreaLight> area_light_argument(const std::string& text, const glm::vec3& default_power) {
    std::vector<AreaLight> lights;
    const auto add = [&](const AreaLight& light, const std::string& where) {
        if (lights.size() == max_area_lights)
            throw InputError(where + "more than " + std::to_string(max_area_lights) + " area lights");
        lights.push_back(light);
    };
    if (text.starts_with('@')) {
        const std::string path = text.substr(1);
        for (const ArgumentLine& line : argument_file_lines(path)) {
            const std::string where = path + ":" + std::to_string(line.number) + ": ";
            try {
                add(parse_area_light(line.text, default_power), where);
            } catch (const InputError& error) {
                if (std::string_view(error.what()).starts_with(where)) throw;
                throw InputError(where + error.what());
            }
        }
        if (lights.empty()) throw InputError(path + ": no area light line (cx,cy,cz,nx,ny,nz,side[,power|,r,g,b])");
        return lights;
    }
    for (std::size_t start = 0;;) {
        const std::size_t end = text.find(';', start);
        add(parse_area_light(std::string_view(text).substr(start, end == std::string::npos ? end : end - start),
                             default_power),
            "option --area-light: ");
        if (end == std::string::npos) return lights;
        start = end + 1;
    }
}

} // namespace agglo::app
