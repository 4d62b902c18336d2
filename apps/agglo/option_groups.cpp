#include "option_groups.hpp"

#include "camera_argument.hpp"
#include "progress.hpp"

#include <array>

namespace agglo::app {

namespace {

constexpr std::array<cli::OptionSpec, 1> scene_specs{{
    {"SCENE", "",
     "default: a furnished room, about 50k triangles\n"
     "random:N[:SEED]: N small random triangles in the unit cube (SEED default 1)\n"
     "grid:N: N unit right triangles on an integer grid (many exact ties)\n"
     "FILE: a mesh file, .obj .ply .off .stl .gltf .glb\n"
     "FILE.bsp or FILE.pk3:maps/NAME.bsp: a Quake III level (patches tessellated)\n"
     "subdivide:K:SCENE: SCENE with every triangle split into 4, K times\n"
     "('agglo scenes fetch' downloads real meshes and levels, 'list' names them)",
     "Input"},
}};

constexpr std::array<cli::OptionSpec, 1> threads_specs{{
    {"--threads", "N",
     "threads of the oneTBB arena the command's work (builds, passes, renders) runs in, 1 to 1024; the sequential "
     "builders use one of them",
     "Threads", "1"},
}};

constexpr std::array<cli::OptionSpec, 4> image_specs{{
    {"--width", "W", "image width in pixels, 1 to 16384", "Image", "320"},
    {"--height", "H", "image height in pixels, 1 to 16384", "Image", "240"},
    {"--spp", "N", "eye rays per pixel, 1 to 4096 (the papers use 16)", "Image", "1"},
    {"--camera", "C",
     "eye x,y,z, target x,y,z and vertical field of view in degrees, or @FILE whose first line that is not blank or "
     "a # comment holds them (default: a level's player start; just inside a top corner of a closed scene; outside "
     "an object on the same diagonal; looking at the centre, 60 degrees)",
     "Image", "", "ex,ey,ez,tx,ty,tz,fov|@FILE"},
}};

constexpr std::array<cli::OptionSpec, 3> output_specs{{
    {"--out", "FILE", "write the image as PNG (default: no file)", "Output", "", "FILE.png"},
    {"--progress", "", "draw a progress bar on stderr (default: only when stderr is a terminal)", "Output"},
    {"--json", "", "one JSON object on one line instead of the summary lines", "Output"},
}};

} // namespace

std::span<const cli::OptionSpec> scene_input() { return scene_specs; }
std::span<const cli::OptionSpec> threads_options() { return threads_specs; }
std::span<const cli::OptionSpec> image_options() { return image_specs; }
std::span<const cli::OptionSpec> image_output_options() { return output_specs; }
std::span<const cli::OptionSpec> progress_option() { return std::span(output_specs).subspan(1, 1); }
std::span<const cli::OptionSpec> json_option() { return std::span(output_specs).subspan(2, 1); }

ImageArguments image_arguments(const cli::Arguments& arguments) {
    ImageArguments image;
    image.width = cli::positive_int("--width", arguments.get("--width"), 16384);
    image.height = cli::positive_int("--height", arguments.get("--height"), 16384);
    image.samples_per_pixel = cli::positive_int("--spp", arguments.get("--spp"), 4096);
    if (const auto text = arguments.value("--camera")) image.camera = camera_argument(*text);
    return image;
}

bool show_progress(const cli::Arguments& arguments) { return arguments.flag("--progress") || stderr_is_terminal(); }

} // namespace agglo::app
