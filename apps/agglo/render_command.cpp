// `agglo render`: ray casts a scene (generated, a mesh file or a Quake III level) through a
// BVH from any builder and writes a PNG.

#include "arena.hpp"
#include "camera_argument.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "progress.hpp"
#include "recipe_options.hpp"
#include "scene_bvh.hpp"
#include "stopwatch.hpp"

#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/render/render.hpp>
#include <agglo/runtime/bvh_recipe.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene/spec.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

namespace agglo::app {

namespace {

std::string render_usage() {
    return "Usage: agglo render SCENE [--builder " + bvh_builder_choices() +
           "]\n"
           "                    [--radius R] [--delta D] [--epsilon E] [--metric area|volume] [--hybrid S]\n"
           "                    [--hybrid-weight unit|cost|elements] [--hybrid-binned] [--optimize R]\n"
           "                    [--treelets R] [--treelet-leaves K] [--leaves N] [--threads N]\n"
           "                    [--width W] [--height H] [--spp N] [--camera ex,ey,ez,tx,ty,tz,fov|@FILE]\n"
           "                    [--out FILE.png] [--progress] [--json]\n"
           "\n"
           "Builds a BVH over a scene's triangles by a recipe (as 'agglo build' does) and ray casts it:\n"
           "closest hit, nearer child first, the watertight triangle test (Woop et al. 2013), one point light\n"
           "and a shadow ray per lit sample. Reports rays per second, nodes visited and triangle tests per ray,\n"
           "and writes the image as PNG when asked. Every BVH gives the same image (the same image_hash).\n"
           "\n"
           "Input:\n"
           "  SCENE            default, random:N[:SEED], grid:N, a mesh file, FILE.bsp,\n"
           "                   FILE.pk3:maps/NAME.bsp or subdivide:K:SCENE (see 'agglo build --help')\n"
           "\n" +
           cli::option_help(recipe_options()) +
           "  --bvh B          the older name of --builder\n"
           "\n"
           "Image:\n"
           "  --width W        image width in pixels, 1 to 16384 (default 320)\n"
           "  --height H       image height in pixels, 1 to 16384 (default 240)\n"
           "  --spp N          eye rays per pixel, 1 to 4096 (default 1; the paper uses 1280 x 960 with 16)\n"
           "  --camera C       eye x,y,z, target x,y,z and vertical field of view in degrees, or @FILE whose\n"
           "                   first line that is not blank or a # comment holds them (default: a level's\n"
           "                   player start; just inside a top corner of a closed scene; outside an object\n"
           "                   on the same diagonal; looking at the centre, 60 degrees)\n"
           "\n"
           "Threads:\n"
           "  --threads N      threads of the oneTBB arena the build and the render run in, 1 to 1024\n"
           "                   (default 1)\n"
           "\n"
           "Output:\n"
           "  --out FILE       write the image as PNG (default: no file)\n"
           "  --progress       draw a progress bar on stderr (default: only when stderr is a terminal)\n"
           "  --json           one JSON object on one line instead of the summary lines\n"
           "  -h, --help       print this help\n"
           "\n"
           "Examples:\n"
           "  agglo render default --builder parallel --threads 4 --out room.png\n"
           "  agglo render level.pk3:maps/level.bsp --width 1280 --height 960 --spp 16 --json\n";
}

constexpr std::array<cli::OptionSpec, 9> render_own_options{{{"--bvh", "BUILDER"},
                                                             {"--width", "W"},
                                                             {"--height", "H"},
                                                             {"--spp", "N"},
                                                             {"--threads", "N"},
                                                             {"--camera", "ex,ey,ez,tx,ty,tz,fov"},
                                                             {"--out", "FILE.png"},
                                                             {"--progress", ""},
                                                             {"--json", ""}}};
const std::vector<cli::OptionSpec> render_options = cli::options_of({recipe_options(), render_own_options});
constexpr std::array<std::string_view, 1> render_positionals{"SCENE"};

/// Everything the report shows about one render.
struct RenderReport {
    std::string scene;
    std::size_t elements = 0;
    BuilderKind builder{};
    BvhRecipe recipe;
    double built_sah_cost = 0; ///< before the recipe's stages
    int threads = 1;
    double build_seconds = 0;
    double sah_cost = 0;
    std::uint32_t max_leaf_size = 1; ///< 1: one triangle per leaf, no collapse
    std::size_t leaves = 0;          ///< leaves of the traced BVH
    double sah_cost_with_leaves = 0; ///< collapse_leaves's cost when max_leaf_size > 1
    double render_seconds = 0;
    RenderResult image;
    std::optional<std::string> out;
};

/// `arguments` with --bvh, the older name of --builder, given as --builder.
cli::Arguments with_builder_name(const cli::Arguments& arguments) {
    cli::Arguments renamed = arguments;
    if (const auto older_name = arguments.value("--bvh")) {
        if (arguments.value("--builder")) throw InputError("--bvh is the older name of --builder: give one of them");
        renamed.values.erase("--bvh");
        renamed.values["--builder"] = *older_name;
    }
    return renamed;
}

double per_ray(std::uint64_t count, std::uint64_t rays) { return rays == 0 ? 0.0 : double(count) / double(rays); }

void print_json(const RenderReport& r) {
    const TraversalCounters& eye = r.image.eye;
    const TraversalCounters& shadow = r.image.shadow;
    const std::uint64_t rays = eye.rays + shadow.rays;
    nlohmann::ordered_json json;
    json["scene"] = r.scene;
    json["elements"] = r.elements;
    json["builder"] = name_of(r.builder);
    json["threads"] = r.threads;
    json["width"] = r.image.width;
    json["height"] = r.image.height;
    json["spp"] = eye.rays / std::uint64_t(r.image.width) / std::uint64_t(r.image.height);
    json["build_seconds"] = r.build_seconds;
    if (r.recipe.has_stages())
        json.update(nlohmann::ordered_json{{"hybrid_cluster_size", r.recipe.hybrid_size},
                                           {"optimize_rounds", r.recipe.reinsertion_rounds},
                                           {"treelet_rounds", r.recipe.treelet_rounds},
                                           {"sah_cost_before_stages", r.built_sah_cost}});
    json["sah_cost"] = r.sah_cost;
    json["max_leaf_size"] = r.max_leaf_size;
    json["leaves"] = r.leaves;
    if (r.max_leaf_size > 1) json["sah_cost_with_leaves"] = r.sah_cost_with_leaves;
    json["render_seconds"] = r.render_seconds;
    json["eye_rays"] = eye.rays;
    json["shadow_rays"] = shadow.rays;
    json["rays_per_second"] = r.render_seconds > 0 ? double(rays) / r.render_seconds : 0.0;
    json["nodes_per_ray"] = per_ray(eye.nodes_visited + shadow.nodes_visited, rays);
    json["triangle_tests_per_ray"] = per_ray(eye.triangle_tests + shadow.triangle_tests, rays);
    json["eye_nodes_per_ray"] = per_ray(eye.nodes_visited, eye.rays);
    json["eye_triangle_tests_per_ray"] = per_ray(eye.triangle_tests, eye.rays);
    json["shadow_nodes_per_ray"] = per_ray(shadow.nodes_visited, shadow.rays);
    json["shadow_triangle_tests_per_ray"] = per_ray(shadow.triangle_tests, shadow.rays);
    json["image_hash"] = hex64(image_hash(r.image));
    json["out"] = r.out ? nlohmann::ordered_json(*r.out) : nlohmann::ordered_json(nullptr);
    std::printf("%s\n", json.dump().c_str());
}

void print_summary(const RenderReport& r) {
    const TraversalCounters& eye = r.image.eye;
    const TraversalCounters& shadow = r.image.shadow;
    const std::uint64_t rays = eye.rays + shadow.rays;
    std::printf("scene %s: %zu triangles, %s BVH built in %.3f s, SAH cost %.6g\n", r.scene.c_str(), r.elements,
                std::string(name_of(r.builder)).c_str(), r.build_seconds, r.sah_cost);
    if (r.max_leaf_size > 1)
        std::printf("SAH leaf collapse, up to %u per leaf: %zu leaves, SAH cost %.6g\n", r.max_leaf_size, r.leaves,
                    r.sah_cost_with_leaves);
    std::printf("%d x %d: %llu eye + %llu shadow rays in %.3f s, %.3g rays/s\n", r.image.width, r.image.height,
                static_cast<unsigned long long>(eye.rays), static_cast<unsigned long long>(shadow.rays),
                r.render_seconds, r.render_seconds > 0 ? double(rays) / r.render_seconds : 0.0);
    std::printf("per ray: %.2f nodes visited, %.2f triangle tests\n",
                per_ray(eye.nodes_visited + shadow.nodes_visited, rays),
                per_ray(eye.triangle_tests + shadow.triangle_tests, rays));
    if (r.out) std::printf("wrote %s\n", r.out->c_str());
}

} // namespace

int run_render(const std::vector<std::string>& args) {
    const cli::Arguments arguments = cli::parse("agglo render", args, render_options, render_positionals);
    if (arguments.help) {
        std::fputs(render_usage().c_str(), stdout);
        return 0;
    }
    RenderReport report;
    report.scene = arguments.positionals[0];
    BvhRecipe recipe = parse_recipe(with_builder_name(arguments));
    report.builder = recipe.builder;
    report.recipe = recipe;
    report.threads = cli::thread_count(arguments);
    RenderSettings settings;
    settings.width = cli::positive_int("--width", arguments.value("--width").value_or("320"), 16384);
    settings.height = cli::positive_int("--height", arguments.value("--height").value_or("240"), 16384);
    settings.samples_per_pixel = cli::positive_int("--spp", arguments.value("--spp").value_or("1"), 4096);
    std::optional<Camera> camera;
    if (const auto text = arguments.value("--camera")) camera = camera_argument(*text);
    report.out = arguments.value("--out");
    // One triangle per leaf unless --leaves asks for more: a collapse up to 1 traces the same BVH.
    report.max_leaf_size = std::max<std::uint32_t>(recipe.leaf_size, 1);
    if (recipe.leaf_size == 1) recipe.leaf_size = 0;
    ThreadArena arena(report.threads); // the build and the render
    const SceneBvh built = build_scene_bvh(report.scene, recipe, arena);
    const Scene& scene = built.scene;
    report.elements = built.boxes.size();
    report.build_seconds = built.bvh.build.seconds;
    report.sah_cost = built.bvh.sah_cost;
    report.built_sah_cost = built.bvh.build.cost_after;
    report.sah_cost_with_leaves = built.bvh.leaves.cost;
    report.leaves = report.max_leaf_size > 1 ? built.bvh.leaves.leaf_count : built.boxes.size();
    const RayBvh bvh(built.bvh.tree, scene.triangles, built.bvh.leaves);
    const View view = default_view(bvh, scene.viewpoint);
    settings.camera = camera ? *camera : view.camera;
    if (camera && scene.viewpoint) settings.camera.up = scene.viewpoint->up; // a level's own up (z)
    settings.light = view.light;
    if (arguments.flag("--progress") || stderr_is_terminal())
        settings.progress = [](std::size_t done, std::size_t total) { draw_progress("render", done, total); };
    const auto render_start = std::chrono::steady_clock::now();
    arena.run([&] { report.image = render(bvh, settings); });
    report.render_seconds = seconds_since(render_start);

    if (report.out) write_png(*report.out, report.image.width, report.image.height, report.image.rgb);
    if (arguments.flag("--json")) print_json(report);
    else print_summary(report);
    return 0;
}

} // namespace agglo::app
