#include "camera_argument.hpp"

#include <agglo/core/error.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace agglo::app {

Camera parse_camera(std::string_view text) {
    const std::string quoted = "camera '" + std::string(text) + "': ";
    std::array<float, 7> values{};
    std::size_t count = 0;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = text.find(',', start);
        const std::string_view part = text.substr(start, comma == std::string_view::npos ? comma : comma - start);
        if (count == values.size()) throw InputError(quoted + "expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found more");
        float value = 0;
        const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), value);
        if (part.empty() || error != std::errc{} || end != part.data() + part.size() || !std::isfinite(value))
            throw InputError(quoted + "'" + std::string(part) + "' is not a finite number");
        values[count++] = value;
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
    if (count != values.size())
        throw InputError(quoted + "expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found " + std::to_string(count));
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
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) throw InputError(path + ": cannot open: " + std::strerror(errno));
    std::string content;
    std::array<char, 4096> chunk{};
    constexpr std::size_t max_bytes = 1 << 16; // a camera is one short line; refuse anything huge
    for (std::size_t got; (got = std::fread(chunk.data(), 1, chunk.size(), file)) > 0 && content.size() <= max_bytes;)
        content.append(chunk.data(), got);
    std::fclose(file);
    if (content.size() > max_bytes) throw InputError(path + ": more than 65536 bytes, not a camera file");
    std::size_t line_number = 0;
    for (std::size_t begin = 0; begin < content.size();) {
        const std::size_t end = std::min(content.find('\n', begin), content.size());
        std::string line = content.substr(begin, end - begin);
        begin = end + 1;
        ++line_number;
        line = line.substr(0, line.find('#'));
        std::erase_if(line, [](char c) { return c == ' ' || c == '\t' || c == '\r'; });
        if (line.empty()) continue;
        try {
            return parse_camera(line);
        } catch (const InputError& error) {
            throw InputError(path + ":" + std::to_string(line_number) + ": " + error.what());
        }
    }
    throw InputError(path + ": no camera line (ex,ey,ez,tx,ty,tz,fov)");
}

} // namespace agglo::app
