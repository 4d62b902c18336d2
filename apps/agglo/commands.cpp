#include "commands.hpp"

// The PNG writer's implementation lives in this translation unit only.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <system_error>

namespace agglo::app {

std::span<const cli::Command* const> all_commands() {
    static const std::array<const cli::Command*, 6> commands{&build_command(),  &cluster_command(),
                                                             &render_command(), &lightcuts_command(),
                                                             &scenes_command(), &time_command()};
    return commands;
}

void write_file(const std::string& path, const std::string& text) {
    errno = 0;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) {
        const int error = errno;
        throw InputError(path +
                         ": cannot write: " + (error != 0 ? std::generic_category().message(error) : "unknown reason"));
    }
    out << text;
    out.close();
    if (!out) throw InputError(path + ": write failed");
}

void write_png(const std::string& path, int width, int height, std::span<const std::uint8_t> rgb) {
    if (rgb.size() != std::size_t(width) * std::size_t(height) * 3)
        throw InternalError("write_png: " + std::to_string(rgb.size()) + " bytes for a " + std::to_string(width) +
                            " x " + std::to_string(height) + " image");
    errno = 0;
    if (stbi_write_png(path.c_str(), width, height, 3, rgb.data(), width * 3) == 0)
        throw InputError(path + ": cannot write" + (errno != 0 ? std::string(": ") + std::strerror(errno) : ""));
}

} // namespace agglo::app
