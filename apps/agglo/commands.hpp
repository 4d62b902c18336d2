#pragma once
// The agglo subcommands. Each takes the words after its name, prints its results on stdout
// and reports bad input by throwing agglo::InputError (main turns it into exit code 2).

#include "cli.hpp"

#include <agglo/core/error.hpp>

#include <array>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace agglo::app {

/// `agglo build SCENE ...`: a BVH over the triangle boxes of a generated scene.
int run_build(const std::vector<std::string>& args);
/// `agglo cluster POINTS.csv ...`: the SciPy linkage matrix of a CSV point file.
int run_cluster(const std::vector<std::string>& args);
/// `agglo scenes fetch|list`: real scenes (CGAL meshes, OpenArena levels) in a cache folder.
int run_scenes(const std::vector<std::string>& args);

/// `agglo render SCENE ...`: ray casts a scene through a BVH, writes a PNG.
int run_render(const std::vector<std::string>& args);

/// `agglo time [SCENE...] ...`: every builder on every thread count, timed, with its error.
int run_time(const std::vector<std::string>& args);

/// `agglo lightcuts SCENE ...`: a light set, a light tree over it and a Lightcuts render.
int run_lightcuts(const std::vector<std::string>& args);

/// `value` as 16 lower-case hex digits (tree and image hashes in reports).
[[nodiscard]] inline std::string hex64(std::uint64_t value) {
    std::array<char, 17> text{};
    std::snprintf(text.data(), text.size(), "%016llx", static_cast<unsigned long long>(value));
    return text.data();
}

/// Writes `text` to `path` (replacing it), or throws InputError naming the file and the reason.
void write_file(const std::string& path, const std::string& text);

/// Writes a width x height RGB image (3 bytes per pixel, rows top to bottom) as PNG, or throws
/// InputError naming the file and the reason.
void write_png(const std::string& path, int width, int height, std::span<const std::uint8_t> rgb);

} // namespace agglo::app
