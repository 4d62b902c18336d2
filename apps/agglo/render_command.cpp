// `agglo render`: ray casts a scene (generated, a mesh file or a Quake III level) through a
// BVH from any builder and writes a PNG.

#include "arena.hpp"
#include "camera_argument.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "option_groups.hpp"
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
#include <agglo/scene_files/spec.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

namespace agglo::app {

namespace {

/// --bvh, the older name of --builder (with_builder_name).
constexpr std::array<cli::OptionSpec, 1> older_builder_name{
    {{"--bvh", "B", "the older name of --builder; give one of them", "Older names"}}};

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

int run_render(const cli::Arguments& arguments) {
    RenderReport report;
    report.scene = arguments.positionals[0];
    BvhRecipe recipe = parse_recipe(with_builder_name(arguments));
    report.builder = recipe.builder;
    report.recipe = recipe;
    report.threads = cli::thread_count(arguments);
    RenderSettings settings;
    const ImageArguments image = image_arguments(arguments);
    settings.width = image.width;
    settings.height = image.height;
    settings.samples_per_pixel = image.samples_per_pixel;
    const std::optional<Camera>& camera = image.camera;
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
    if (show_progress(arguments))
        settings.progress = [](std::size_t done, std::size_t total) { draw_progress("render", done, total); };
    const auto render_start = std::chrono::steady_clock::now();
    arena.run([&] { report.image = render(bvh, settings); });
    report.render_seconds = seconds_since(render_start);

    if (report.out) write_png(*report.out, report.image.width, report.image.height, report.image.rgb);
    if (arguments.flag("--json")) print_json(report);
    else print_summary(report);
    return 0;
}

} // namespace

const cli::Command& render_command() {
    static const cli::Command command{
        "render",
        R"(Builds a BVH over a scene's triangles by a recipe (as 'agglo build' does) and ray casts it:
closest hit, nearer child first, the watertight triangle test (Woop et al. 2013), one point light
and a shadow ray per lit sample. Reports rays per second, nodes visited and triangle tests per ray,
and writes the image as PNG when asked. Every BVH gives the same image (the same image_hash).
)",
        "ray cast a scene through a BVH, write a PNG, report rays per second",
        cli::options_of({scene_input(), recipe_options(), older_builder_name, image_options(), threads_options(),
                         image_output_options()}),
        "",
        R"(  agglo render default --builder parallel --threads 4 --out room.png
  agglo render level.pk3:maps/level.bsp --width 1280 --height 960 --spp 16 --json
  agglo render level.bsp --hybrid 1 --optimize 8 --treelets 3 --json)",
        run_render};
    return command;
}

} // namespace agglo::app
