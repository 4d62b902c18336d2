#pragma once
// The option groups several commands share, each defined once: the SCENE argument, the threads,
// the image and camera, and the outputs. (The BVH recipe's group is in recipe_options.hpp.)

#include "cli.hpp"

#include <agglo/render/camera.hpp>

#include <optional>
#include <span>

namespace agglo::app {

/// SCENE: a scene spec (generators, mesh files, Quake III levels), with its grammar.
[[nodiscard]] std::span<const cli::OptionSpec> scene_input();

/// --threads N: the threads of the oneTBB arena the command runs in (cli::thread_count).
[[nodiscard]] std::span<const cli::OptionSpec> threads_options();

/// --width W, --height H, --spp N and --camera C: what an image is and where it looks from.
[[nodiscard]] std::span<const cli::OptionSpec> image_options();

/// The values of image_options, each checked; no camera when --camera is not given.
struct ImageArguments {
    int width = 0, height = 0, samples_per_pixel = 0;
    std::optional<Camera> camera;
};
[[nodiscard]] ImageArguments image_arguments(const cli::Arguments& arguments);

/// --out FILE.png, --progress and --json: the outputs of a command that renders.
[[nodiscard]] std::span<const cli::OptionSpec> image_output_options();

/// --progress alone, and --json alone (a flag: one JSON object instead of the summary lines).
[[nodiscard]] std::span<const cli::OptionSpec> progress_option();
[[nodiscard]] std::span<const cli::OptionSpec> json_option();

/// Whether to draw a progress bar: --progress, or stderr is a terminal.
[[nodiscard]] bool show_progress(const cli::Arguments& arguments);

} // namespace agglo::app
