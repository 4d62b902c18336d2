#pragma once
// The agglo subcommands. Each is a table of options (cli::Command) and a function that prints its
// results on stdout and reports bad input by throwing agglo::InputError (main turns it into exit code 2).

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

/// The commands of the app, each one table (cli::Command): `agglo build SCENE`, a BVH over a
/// scene's triangle boxes; `cluster POINTS.csv`, the SciPy linkage matrix of a CSV point file;
/// `render SCENE`, a ray cast through a BVH; `lightcuts SCENE`, a light tree and a Lightcuts
/// render; `scenes fetch|list`, real scenes in a cache folder; `time [SCENE...]`, every builder
/// timed, with its error.
[[nodiscard]] const cli::Command& build_command();
[[nodiscard]] const cli::Command& cluster_command();
[[nodiscard]] const cli::Command& render_command();
[[nodiscard]] const cli::Command& lightcuts_command();
[[nodiscard]] const cli::Command& scenes_command();
[[nodiscard]] const cli::Command& time_command();

/// Every command, in the order 'agglo --help' lists them: the one list main dispatches on.
[[nodiscard]] std::span<const cli::Command* const> all_commands();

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
