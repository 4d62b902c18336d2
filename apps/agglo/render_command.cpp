// `agglo render`: ray casts a scene (generated, a mesh file or a Quake III level) through a BVH from any builder and writes a PNG.

#include "cli.hpp"
#include "commands.hpp"

#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/frontend/build.hpp>
#include <agglo/frontend/raycast.hpp>
#include <agglo/frontend/sah.hpp>
#include <agglo/frontend/scene.hpp>
#include <agglo/io/scene_file.hpp>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

// The PNG writer's implementation lives in this translation unit only.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>

namespace agglo::app {

namespace {

constexpr const char* render_usage =
    "Usage: agglo render SCENE [--bvh naive|heap|local|parallel|binned-sah|median] [--width W] [--height H]\n"
    "                    [--spp N] [--threads N] [--camera ex,ey,ez,tx,ty,tz,fov|@FILE] [--out FILE.png]\n"
    "                    [--progress] [--json]\n"
    "\n"
    "Builds a BVH over a scene's triangles, ray casts it (closest hit, nearer child first, the\n"
    "watertight triangle test) with one point light and shadow rays, and reports rays per second,\n"
    "nodes visited and triangle tests per ray. Every BVH gives the same image.\n"
    "\n"
    "SCENE: default, random:N[:SEED], grid:N, a mesh file, FILE.pk3:maps/NAME.bsp or subdivide:K:SCENE\n"
    "(see 'agglo build --help').\n"
    "\n"
    "Options:\n"
    "  --bvh B        the builder of the BVH (default local; naive takes at most 5000 triangles)\n"
    "  --width W      image width in pixels (default 320)\n"
    "  --height H     image height in pixels (default 240)\n"
    "  --spp N        eye rays per pixel, each with one shadow ray when lit (default 1;\n"
    "                 the paper's images are 1280 x 960 with 16)\n"
    "  --threads N    worker threads of the oneTBB arena the build and the render run in (default 1)\n"
    "  --camera C     eye x,y,z, target x,y,z and vertical field of view in degrees, or @FILE\n"
    "                 holding them on its first line that is not blank or a # comment (default: just\n"
    "                 inside a top corner of the scene bounds for a closed scene, outside on the same\n"
    "                 diagonal for an object; looking at the centre, 60 degrees)\n"
    "  --out FILE     write the image as PNG (default: no file)\n"
    "  --progress     draw a progress bar on stderr (default: only when stderr is a terminal)\n"
    "  --json         print one JSON object on one line instead of the summary\n"
    "  -h, --help     print this help\n";

constexpr std::array<cli::OptionSpec, 9> render_options{{{"--bvh", "naive|heap|local|parallel|binned-sah|median"},
                                                          {"--width", "W"},
                                                          {"--height", "H"},
                                                          {"--spp", "N"},
                                                          {"--threads", "N"},
                                                          {"--camera", "ex,ey,ez,tx,ty,tz,fov"},
                                                          {"--out", "FILE.png"},
                                                          {"--progress", ""},
                                                          {"--json", ""}}};
constexpr std::array<std::string_view, 1> render_positionals{"SCENE"};

/// Everything the report shows about one render.
struct RenderReport {
    std::string scene;
    std::size_t elements = 0;
    BuilderKind bvh{};
    int threads = 1;
    double build_seconds = 0;
    double sah_cost = 0;
    double render_seconds = 0;
    RenderResult image;
    std::optional<std::string> out;
};

double per_ray(std::uint64_t count, std::uint64_t rays) { return rays == 0 ? 0.0 : double(count) / double(rays); }

void print_json(const RenderReport& r) {
    const TraversalCounters& eye = r.image.eye;
    const TraversalCounters& shadow = r.image.shadow;
    const std::uint64_t rays = eye.rays + shadow.rays;
    std::string line = "{";
    auto field = [&](std::string_view key, const std::string& value) {
        if (line.size() > 1) line += ",";
        line += json_string(key) + ":" + value;
    };
    field("scene", json_string(r.scene));
    field("elements", std::to_string(r.elements));
    field("bvh", json_string(name_of(r.bvh)));
    field("threads", std::to_string(r.threads));
    field("width", std::to_string(r.image.width));
    field("height", std::to_string(r.image.height));
    field("spp", std::to_string(eye.rays / std::uint64_t(r.image.width) / std::uint64_t(r.image.height)));
    field("build_seconds", shortest_double(r.build_seconds));
    field("sah_cost", shortest_double(r.sah_cost));
    field("render_seconds", shortest_double(r.render_seconds));
    field("eye_rays", std::to_string(eye.rays));
    field("shadow_rays", std::to_string(shadow.rays));
    field("rays_per_second", shortest_double(r.render_seconds > 0 ? double(rays) / r.render_seconds : 0.0));
    field("nodes_per_ray", shortest_double(per_ray(eye.nodes_visited + shadow.nodes_visited, rays)));
    field("triangle_tests_per_ray", shortest_double(per_ray(eye.triangle_tests + shadow.triangle_tests, rays)));
    field("eye_nodes_per_ray", shortest_double(per_ray(eye.nodes_visited, eye.rays)));
    field("eye_triangle_tests_per_ray", shortest_double(per_ray(eye.triangle_tests, eye.rays)));
    field("shadow_nodes_per_ray", shortest_double(per_ray(shadow.nodes_visited, shadow.rays)));
    field("shadow_triangle_tests_per_ray", shortest_double(per_ray(shadow.triangle_tests, shadow.rays)));
    field("image_hash", json_string(hex64(image_hash(r.image))));
    field("out", r.out ? json_string(*r.out) : "null");
    std::printf("%s}\n", line.c_str());
}

void print_summary(const RenderReport& r) {
    const TraversalCounters& eye = r.image.eye;
    const TraversalCounters& shadow = r.image.shadow;
    const std::uint64_t rays = eye.rays + shadow.rays;
    std::printf("scene %s: %zu triangles, %s BVH built in %.3f s, SAH cost %.6g\n", r.scene.c_str(), r.elements,
                std::string(name_of(r.bvh)).c_str(), r.build_seconds, r.sah_cost);
    std::printf("%d x %d: %llu eye + %llu shadow rays in %.3f s, %.3g rays/s\n", r.image.width, r.image.height,
                static_cast<unsigned long long>(eye.rays), static_cast<unsigned long long>(shadow.rays), r.render_seconds,
                r.render_seconds > 0 ? double(rays) / r.render_seconds : 0.0);
    std::printf("per ray: %.2f nodes visited, %.2f triangle tests\n",
                per_ray(eye.nodes_visited + shadow.nodes_visited, rays),
                per_ray(eye.triangle_tests + shadow.triangle_tests, rays));
    if (r.out) std::printf("wrote %s\n", r.out->c_str());
}

/// A one-line bar redrawn in place on stderr: "render [#######.............]  35%".
void draw_progress(std::size_t done, std::size_t total) {
    constexpr std::size_t width = 40;
    const std::size_t filled = total == 0 ? width : done * width / total;
    std::string bar(filled, '#');
    bar.append(width - filled, '.');
    std::fprintf(stderr, "\rrender [%s] %3zu%%%s", bar.c_str(), total == 0 ? 100 : done * 100 / total,
                 done == total ? "\n" : "");
    std::fflush(stderr);
}

/// --camera's value: the seven numbers, or @FILE whose first line that is not blank or a
/// '#' comment holds them (spaces allowed). Errors name the file and the line.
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

} // namespace

int run_render(const std::vector<std::string>& args) {
    const cli::Arguments arguments = cli::parse("agglo render", args, render_options, render_positionals);
    if (arguments.help) {
        std::fputs(render_usage, stdout);
        return 0;
    }
    RenderReport report;
    report.scene = arguments.positionals[0];
    report.bvh = parse_bvh_builder(arguments.value("--bvh").value_or("local"));
    report.threads = cli::positive_int("--threads", arguments.value("--threads").value_or("1"), 1024);
    RenderSettings settings;
    settings.width = cli::positive_int("--width", arguments.value("--width").value_or("320"), 16384);
    settings.height = cli::positive_int("--height", arguments.value("--height").value_or("240"), 16384);
    settings.samples_per_pixel = cli::positive_int("--spp", arguments.value("--spp").value_or("1"), 4096);
    std::optional<Camera> camera;
    if (const auto text = arguments.value("--camera")) camera = camera_argument(*text);
    report.out = arguments.value("--out");
    const Scene scene = load_scene(report.scene); // generators, mesh files, Quake III levels
    const std::vector<Box> boxes = triangle_boxes(scene.triangles);
    report.elements = boxes.size();
    check_builder_size(report.bvh, boxes.size());

    // The builders and the renderer never start threads: both run in this arena.
    const tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                          static_cast<std::size_t>(report.threads));
    tbb::task_arena arena(report.threads);
    ClusterTree tree;
    const auto build_start = std::chrono::steady_clock::now();
    arena.execute([&] { tree = build_boxes(report.bvh, BoxMetric::area, boxes); });
    report.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();
    report.sah_cost = sah_cost(tree, boxes);

    const RayBvh bvh(tree, scene.triangles);
    const View view = default_view(bvh, scene.viewpoint);
    settings.camera = camera ? *camera : view.camera;
    if (camera && scene.viewpoint) settings.camera.up = scene.viewpoint->up; // a level's own up (z)
    settings.light = view.light;
    if (arguments.flag("--progress") || isatty(fileno(stderr))) settings.progress = draw_progress;
    const auto render_start = std::chrono::steady_clock::now();
    arena.execute([&] { report.image = render(bvh, settings); });
    report.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - render_start).count();

    if (report.out) {
        errno = 0;
        if (stbi_write_png(report.out->c_str(), report.image.width, report.image.height, 3, report.image.rgb.data(),
                           report.image.width * 3) == 0)
            throw InputError(*report.out + ": cannot write" + (errno != 0 ? std::string(": ") + std::strerror(errno) : ""));
    }
    if (arguments.flag("--json"))
        print_json(report);
    else
        print_summary(report);
    return 0;
}

} // namespace agglo::app
