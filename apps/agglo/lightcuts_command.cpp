// `agglo lightcuts`: a light set on a scene (an area light and instant-radiosity VPLs, or omni
// lights), a light tree over it (agglomerative under the light metric, divisive 3D/6D, or the
// SAOH light BVH), a Lightcuts render, and its error against the reference at sampled pixels.

#include "arena.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "light_argument.hpp"
#include "option_groups.hpp"
#include "progress.hpp"
#include "recipe_options.hpp"
#include "scene_bvh.hpp"
#include "stopwatch.hpp"

#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/dissimilarity/light_cluster.hpp>
#include <agglo/lightcuts/light_sets.hpp>
#include <agglo/lightcuts/light_tree.hpp>
#include <agglo/lightcuts/lightcuts.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/runtime/light_tree.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

namespace agglo::app {

namespace {

constexpr std::string_view lights_group = "Lights", tree_group = "Light tree", cut_group = "Cut and reference";

/// What lightcuts adds to the shared groups: the light set, the light tree, the cut and the
/// reference.
constexpr std::array<cli::OptionSpec, 15> lightcuts_specs{{
    {"--lights", "N", "lights in the set, 1 to 2^26 (the paper renders about 200000)", lights_group, "20000"},
    {"--light-kind", "K",
     "vpl: an area light where 'agglo render' puts its point light, facing the scene centre, sampled by --direct "
     "oriented lights, and the instant-radiosity VPLs its light paths leave; omni: omni lights uniform in the scene "
     "bounds",
     lights_group, "vpl", "vpl|omni"},
    {"--direct", "K", "vpl sets: how many lights sample the area lights (default 1024, at most N)", lights_group},
    {"--area-light", "L",
     "vpl sets: the primary lights instead of the default one, each a square cx,cy,cz,nx,ny,nz,side[,power|,r,g,b] "
     "(centre, the normal it emits along, side, flux per channel; default flux: the scene diagonal squared), several "
     "separated by ';', or @FILE with one per line ('#' comments allowed); samples and light paths are shared in "
     "proportion to power",
     lights_group, "", "L|@FILE"},
    {"--mono", "", "one intensity channel (the mean of the three) instead of RGB", lights_group},
    {"--seed", "S", "seed of the light set and of the representatives", lights_group, "1"},
    {"--tree", "T",
     "agglomerative (the light metric), divisive3d (middle splits of positions), divisive6d (positions and "
     "directions; vpl sets only) or saoh (pbrt-v4's top-down light BVH, surface area orientation heuristic)",
     tree_group, "agglomerative", "agglomerative|divisive3d|divisive6d|saoh"},
    {"--builder", "B",
     "agglomerative only: naive (at most 5000 lights), heap, local (default) or parallel; all give the same tree",
     tree_group, "", "naive|heap|local|parallel"},
    {"--c", "C",
     "the light metric's scene constant: positions are measured in C light-set diagonals before the tree is built",
     tree_group, "1"},
    {"--full-summary", "",
     "omni sets, agglomerative tree: build with the oriented lights' summary (direction box, 6-D key) to measure what "
     "leaving it out saves; same tree",
     tree_group},
    {"--threshold", "T", "the error ratio of the cut, 0 to 1", cut_group, "0.02"},
    {"--max-cut", "M",
     "most nodes in one cut: a cut that reaches M nodes is not refined further, whatever the error bounds of its "
     "nodes",
     cut_group, "1000"},
    {"--min-distance", "D", "light distances clamp to at least D (default: 1% of the scene diagonal)", cut_group},
    {"--reference-pixels", "K", "pixels where the reference sums every light (0: none)", cut_group, "64"},
    {"--reference-out", "FILE", "write the whole reference image as PNG (every pixel, every light)", cut_group, "",
     "FILE.png"},
}};

/// --bvh: the shadow rays' BVH.
constexpr std::array<cli::OptionSpec, 1> shadow_bvh{
    {{"--bvh", "B", "the builder of the shadow rays' BVH, as for 'agglo render --builder'", "Image", "local"}}};

/// What the command was asked for.
struct Request {
    std::string scene;
    LightTreeKind tree = LightTreeKind::agglomerative;
    BuilderKind builder = BuilderKind::local;
    BuilderKind bvh = BuilderKind::local; ///< --bvh: the builder of the shadow rays' BVH
    std::size_t lights = 20000, direct = 1024;
    bool omni = false, mono = false;
    std::optional<std::string> area_lights; ///< --area-light's value: the primary lights of a vpl set
    bool full_summary = false;              ///< omni sets: build the tree with the oriented lights' summary
    double c = 1;
    std::uint64_t seed = 1;
    std::size_t reference_pixels = 64;
    std::optional<std::string> out, reference_out;
    int threads = 1;
};

/// What the report shows.
struct Report {
    std::size_t triangles = 0, lights = 0, area_lights = 0;
    double bvh_seconds = 0, lights_seconds = 0, tree_build_seconds = 0, light_tree_seconds = 0;
    double render_seconds = 0, reference_seconds = 0;
    std::uint64_t tree_hash = 0;
    BuildStats tree_stats; ///< the light tree builder's work counters
    std::size_t bytes_per_cluster = 0, bytes_per_summary = 0;
    LightcutsResult image;
    std::vector<double> errors;
};

template <class Light>
void build_and_render(const Request& request, const std::vector<Light>& lights, const RayBvh& bvh,
                      const LightcutsSettings& settings, ThreadArena& arena, Report& report) {
    report.lights = lights.size();
    const std::vector<Light> scaled = in_scene_units(lights, request.c);
    auto start = std::chrono::steady_clock::now();
    const LightTreeChoice choice{request.tree, request.builder, request.full_summary, &report.tree_stats};
    const ClusterTree tree = arena.run([&] { return build_light_tree<Light>(choice, std::span<const Light>(scaled)); });
    report.tree_build_seconds = seconds_since(start);
    if (const Validation check = validate(tree, lights.size(), request.tree == LightTreeKind::agglomerative); !check)
        throw InternalError("the light tree is invalid: " + check.problem);
    report.tree_hash = agglo::tree_hash(tree);
    start = std::chrono::steady_clock::now();
    const LightTree<Light> light_tree = make_light_tree(tree, std::span<const Light>(lights), request.seed);
    report.light_tree_seconds = seconds_since(start);
    report.bytes_per_cluster = sizeof(typename LightTree<Light>::Node);
    report.bytes_per_summary = request.full_summary
                                   ? sizeof(typename LightCluster<OrientedLight<Light::channels>>::Summary)
                                   : sizeof(typename LightCluster<Light>::Summary);

    start = std::chrono::steady_clock::now();
    report.image = arena.run([&] { return render_lightcuts(bvh, light_tree, settings); });
    report.render_seconds = seconds_since(start);

    start = std::chrono::steady_clock::now();
    LightcutsSettings quiet = settings;
    quiet.progress = nullptr;
    if (request.reference_pixels > 0) {
        const auto pixels = sample_pixels(settings.width, settings.height, request.reference_pixels, request.seed);
        const auto reference =
            arena.run([&] { return reference_radiance(bvh, std::span<const Light>(lights), quiet, pixels); });
        std::vector<glm::vec3> estimate;
        for (const auto p : pixels) estimate.push_back(report.image.radiance[p]);
        report.errors = relative_errors(estimate, reference);
        std::sort(report.errors.begin(), report.errors.end());
    }
    report.reference_seconds = seconds_since(start);
    if (request.reference_out) {
        std::vector<std::uint32_t> all(std::size_t(settings.width) * std::size_t(settings.height));
        std::iota(all.begin(), all.end(), 0u);
        const auto reference =
            arena.run([&] { return reference_radiance(bvh, std::span<const Light>(lights), quiet, all); });
        // The Lightcuts image's exposure and coverage, so that the two compare pixel by pixel.
        const auto rgb = encode_radiance(reference, report.image.coverage, report.image.exposure);
        write_png(*request.reference_out, settings.width, settings.height, rgb);
    }
}

double mean_of(const std::vector<double>& v) {
    return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}
double percentile_99(const std::vector<double>& sorted) {
    return sorted.empty() ? 0.0 : sorted[(sorted.size() - 1) * 99 / 100];
}

void print_json(const Request& request, const LightcutsSettings& settings, const Report& r) {
    nlohmann::ordered_json json;
    json["scene"] = request.scene;
    json["triangles"] = r.triangles;
    json["lights"] = r.lights;
    json["light_kind"] = request.omni ? "omni" : "vpl";
    json["area_lights"] = r.area_lights;
    json["channels"] = request.mono ? 1 : 3;
    json["summary"] = request.full_summary || !request.omni ? "oriented" : "omni";
    json["tree"] = std::string(name_of(request.tree));
    json["builder"] = request.tree == LightTreeKind::agglomerative
                          ? nlohmann::ordered_json(std::string(agglo::name_of(request.builder)))
                          : nlohmann::ordered_json(nullptr);
    json["c"] = request.c;
    json["threads"] = request.threads;
    json["width"] = settings.width;
    json["height"] = settings.height;
    json["spp"] = settings.samples_per_pixel;
    json["threshold"] = settings.error_ratio;
    json["max_cut"] = settings.max_cut;
    json["min_distance"] = settings.min_distance;
    json["bvh"] = agglo::name_of(request.bvh);
    json["bvh_seconds"] = r.bvh_seconds;
    json["lights_seconds"] = r.lights_seconds;
    json["tree_build_seconds"] = r.tree_build_seconds;
    json["light_tree_seconds"] = r.light_tree_seconds;
    json["tree_best_match_queries"] = r.tree_stats.best_match_queries;
    json["tree_nodes_visited"] = r.tree_stats.nodes_visited;
    json["tree_distance_evaluations"] = r.tree_stats.distance_evaluations;
    json["bytes_per_cluster"] = r.bytes_per_cluster;
    json["bytes_per_summary"] = r.bytes_per_summary;
    json["tree_hash"] = hex64(r.tree_hash);
    json["avg_cut_size"] = r.image.average_cut_size();
    json["cuts_at_max"] = r.image.cuts_at_maximum;
    json["shadow_rays"] = r.image.shadow.rays;
    json["render_seconds"] = r.render_seconds;
    json["reference_pixels"] = r.errors.size();
    json["relative_error_mean"] = mean_of(r.errors);
    json["relative_error_p99"] = percentile_99(r.errors);
    json["reference_seconds"] = r.reference_seconds;
    json["out"] = request.out ? nlohmann::ordered_json(*request.out) : nlohmann::ordered_json(nullptr);
    std::printf("%s\n", json.dump().c_str());
}

void print_summary(const Request& request, const LightcutsSettings& settings, const Report& r) {
    std::printf("scene %s: %zu triangles; %zu %s%s lights placed in %.3f s", request.scene.c_str(), r.triangles,
                r.lights, request.omni ? "omni" : "oriented (area light and VPL)", request.mono ? " mono" : "",
                r.lights_seconds);
    if (r.area_lights > 0) std::printf(" from %zu area light%s", r.area_lights, r.area_lights == 1 ? "" : "s");
    std::printf("\n");
    std::printf(
        "light tree %s%s%s: built in %.3f s (annotated in %.3f s), %zu bytes per cluster, hash %s\n",
        std::string(name_of(request.tree)).c_str(), request.tree == LightTreeKind::agglomerative ? ", builder " : "",
        request.tree == LightTreeKind::agglomerative ? std::string(agglo::name_of(request.builder)).c_str() : "",
        r.tree_build_seconds, r.light_tree_seconds, r.bytes_per_cluster, hex64(r.tree_hash).c_str());
    std::printf("%d x %d x %d spp, threshold %g: average cut %.1f nodes, %llu shadow rays, %.3f s\n", settings.width,
                settings.height, settings.samples_per_pixel, double(settings.error_ratio), r.image.average_cut_size(),
                static_cast<unsigned long long>(r.image.shadow.rays), r.render_seconds);
    if (!r.errors.empty())
        std::printf("relative error against every light at %zu pixels: mean %.4f, 99th percentile %.4f\n",
                    r.errors.size(), mean_of(r.errors), percentile_99(r.errors));
    if (request.out) std::printf("wrote %s\n", request.out->c_str());
    if (request.reference_out) std::printf("wrote %s\n", request.reference_out->c_str());
}

int run_lightcuts(const cli::Arguments& arguments) {
    Request request;
    request.scene = arguments.positionals[0];
    request.tree = cli::naming_option("--tree", [&] { return parse_light_tree(arguments.get("--tree")); });
    if (const auto builder = arguments.value("--builder")) {
        if (request.tree != LightTreeKind::agglomerative)
            throw InputError("--builder picks the agglomerative builder; the " + std::string(name_of(request.tree)) +
                             " tree has none");
        if (*builder != "naive" && *builder != "heap" && *builder != "local" && *builder != "parallel")
            throw InputError("option --builder: '" + *builder + "' is not one of naive, heap, local or parallel");
        request.builder = parse_builder(*builder);
    }
    request.lights = std::size_t(cli::positive_int("--lights", arguments.get("--lights"), 1 << 26));
    const std::string kind = arguments.get("--light-kind");
    if (kind != "vpl" && kind != "omni")
        throw InputError("option --light-kind: unknown kind '" + kind + "' (expected vpl or omni)");
    request.omni = kind == "omni";
    if (const auto direct = arguments.value("--direct")) {
        if (request.omni) throw InputError("--direct is the area light's share of a vpl set; omni sets have none");
        request.direct = std::size_t(cli::positive_int("--direct", *direct, 1 << 26));
        if (request.direct > request.lights)
            throw InputError("option --direct: " + *direct + " is more than the " + std::to_string(request.lights) +
                             " lights");
    }
    request.direct = std::min(request.direct, request.lights);
    request.area_lights = arguments.value("--area-light");
    if (request.area_lights && request.omni)
        throw InputError("--area-light gives the primary lights of a vpl set; omni sets have none");
    request.mono = arguments.flag("--mono");
    request.full_summary = arguments.flag("--full-summary");
    if (request.full_summary && (!request.omni || request.tree != LightTreeKind::agglomerative))
        throw InputError("--full-summary compares the agglomerative tree of an omni set with the oriented summary: "
                         "give it with --light-kind omni and --tree agglomerative");
    request.c = cli::number_in("--c", arguments.get("--c"), 1e-6, 1e6);
    request.seed = std::uint64_t(cli::positive_int("--seed", arguments.get("--seed"), 1 << 30));
    request.reference_pixels =
        arguments.value("--reference-pixels") == "0"
            ? 0
            : std::size_t(cli::positive_int("--reference-pixels", arguments.get("--reference-pixels"), 1 << 28));
    request.out = arguments.value("--out");
    request.reference_out = arguments.value("--reference-out");
    request.threads = cli::thread_count(arguments);
    request.bvh = parse_bvh_builder(arguments.get("--bvh"));
    if (request.tree == LightTreeKind::agglomerative)
        check_element_count(request.builder, request.lights, recipe_option);

    LightcutsSettings settings;
    const ImageArguments image = image_arguments(arguments);
    settings.width = image.width;
    settings.height = image.height;
    settings.samples_per_pixel = image.samples_per_pixel;
    settings.error_ratio = float(cli::number_in("--threshold", arguments.get("--threshold"), 0, 1));
    settings.max_cut = std::size_t(cli::positive_int("--max-cut", arguments.get("--max-cut"), 1 << 28));
    const std::optional<Camera>& camera = image.camera;

    ThreadArena arena(request.threads);
    Report report;
    BvhRecipe recipe;
    recipe.builder = request.bvh;
    BvhRunOptions no_costs;
    no_costs.costs = false;
    const SceneBvh built = build_scene_bvh(request.scene, recipe, arena, no_costs);
    report.triangles = built.boxes.size();
    report.bvh_seconds = built.bvh.build.seconds;
    const RayBvh bvh(built.bvh.tree, built.scene.triangles);
    const View view = default_view(bvh, built.scene.viewpoint);
    settings.camera = camera ? *camera : view.camera;
    if (camera && built.scene.viewpoint) settings.camera.up = built.scene.viewpoint->up;
    const float diagonal = glm::length(bvh.bounds().upper - bvh.bounds().lower);
    settings.min_distance = float(cli::number_in(
        "--min-distance", arguments.value("--min-distance").value_or(std::to_string(0.01 * diagonal)), 0, 1e30));
    if (show_progress(arguments))
        settings.progress = [](std::size_t done, std::size_t total) { draw_progress("lightcuts", done, total); };

    const auto start = std::chrono::steady_clock::now();
    if (request.omni) {
        const auto lights =
            random_omni_lights(bvh.bounds(), request.lights, 1.0f / float(request.lights), request.seed);
        report.lights_seconds = seconds_since(start);
        if (request.mono) build_and_render(request, monochrome<OmniLight>(lights), bvh, settings, arena, report);
        else build_and_render(request, lights, bvh, settings, arena, report);
    } else {
        const std::vector<AreaLight> primary =
            request.area_lights ? area_light_argument(*request.area_lights, glm::vec3(diagonal * diagonal))
                                : std::vector<AreaLight>{area_light_facing(bvh.bounds(), view.light)};
        report.area_lights = primary.size();
        if (request.direct < primary.size())
            throw InputError("option --direct: " + std::to_string(request.direct) + " samples cannot cover the " +
                             std::to_string(primary.size()) + " area lights (at least one each)");
        std::vector<OrientedLight<3>> lights = area_light_samples(primary, request.direct, request.seed);
        const auto vpls = instant_radiosity(bvh, primary, request.lights - request.direct, request.seed);
        if (vpls.size() < request.lights - request.direct)
            std::fprintf(stderr,
                         "agglo: warning: instant radiosity placed %zu of %zu VPLs: most light paths leave the "
                         "scene (%zu lights in all)\n",
                         vpls.size(), request.lights - request.direct, request.direct + vpls.size());
        lights.insert(lights.end(), vpls.begin(), vpls.end());
        report.lights_seconds = seconds_since(start);
        if (request.mono) build_and_render(request, monochrome<OrientedLight>(lights), bvh, settings, arena, report);
        else build_and_render(request, lights, bvh, settings, arena, report);
    }
    if (request.out) write_png(*request.out, report.image.width, report.image.height, report.image.rgb);
    if (arguments.flag("--json")) print_json(request, settings, report);
    else print_summary(request, settings, report);
    return 0;
}

} // namespace

const cli::Command& lightcuts_command() {
    static const cli::Command command{
        "lightcuts",
        R"(Renders SCENE with many point lights through a light tree (Lightcuts, Walter et al. 2005):
places a light set, builds the tree (agglomerative under the light metric of Walter et al.
2008, a divisive middle split, or pbrt-v4's SAOH light BVH), cuts it per eye ray until every
cut node's error bound is below the threshold of the estimate, and measures the relative error
against the sum of every light at sampled pixels. Shadow rays go through a BVH of agglo's own builders.
)",
        "render with many lights through a light tree (Lightcuts), measure cut size and error",
        cli::options_of(
            {scene_input(), lightcuts_specs, image_options(), shadow_bvh, threads_options(), image_output_options()}),
        "",
        R"(  agglo lightcuts default --lights 100000 --threads 4 --out lightcuts.png
  agglo lightcuts default --tree divisive6d --threshold 0.01 --json)",
        run_lightcuts};
    return command;
}

} // namespace agglo::app
