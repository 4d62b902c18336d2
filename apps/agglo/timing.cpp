// `agglo time`'s workload: the settings, the timed builds of each on a scene (build_bvh) or a
// point set (cluster_points), and the checks of every tree.

#include "timing.hpp"

#include "allocation_meter.hpp"
#include "arena.hpp"
#include "commands.hpp"
#include "recipe_options.hpp"
#include "stopwatch.hpp"

#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/io/csv_points.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/leaf_collapse.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/render/render.hpp>
#include <agglo/render/sah_cost.hpp>
#include <agglo/runtime/bvh_recipe.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene_files/spec.hpp>

#if AGGLO_HAS_EMBREE
#include "peers/embree_bvh.hpp"
#endif

#include <tbb/task_arena.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <optional>
#include <span>
#include <thread>

namespace agglo::app {

namespace {

double median_of(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/// Eye-ray cost of a tree: nodes visited plus triangle tests per primary ray, on a 64 x 48 image
/// of the default view (the quality measure of Walter et al., Sec. 5).
double ray_cost_of(const ClusterTree& tree, const Scene& scene, ThreadArena& arena) {
    const RayBvh bvh(tree, scene.triangles);
    const View view = default_view(bvh, scene.viewpoint);
    RenderSettings settings;
    settings.width = 64;
    settings.height = 48;
    settings.camera = view.camera;
    settings.light = view.light;
    const RenderResult image = arena.run([&] { return render(bvh, settings); });
    return image.eye.rays == 0 ? 0.0
                               : double(image.eye.nodes_visited + image.eye.triangle_tests) / double(image.eye.rays);
}

/// One build of a setting: its tree, the builder's own tree before any stage (when the first
/// build keeps it), and the times of the build and of the stages after it.
struct TimedBuild {
    ClusterTree tree;
    ClusterTree built;
    double build_seconds = 0;
    std::optional<double> hybrid_seconds; ///< hybrid_size > 0
    std::optional<double> pass_seconds;   ///< has_pass(): reinsertion and treelets
    double cost_before_pass = 0;          ///< SAH cost before the pass (first build, has_pass())
    std::optional<double> collapsed_cost; ///< SAH cost after the leaf collapse (first build, leaf_size > 0)
};

/// What a scene or a point set gives its rows: how a setting builds on it (`first`: the build
/// whose trees and costs the row keeps), the cost of a tree and, for scenes with --rays, the ray
/// cost.
struct Workload {
    std::string spec;
    std::size_t elements = 0;
    std::size_t dimension = 3;
    CostKind cost_kind = CostKind::sah;
    std::function<TimedBuild(const BuilderSetting&, bool first)> build;
    std::function<double(const ClusterTree&)> cost;
    std::function<double(const ClusterTree&, ThreadArena&)> ray_cost; ///< empty: not measured
};

/// The setting's builder alone, without a hybrid top or a pass: what the allocation meter measures.
BuilderSetting builder_only(const BuilderSetting& setting) {
    BuilderSetting only{setting.builder, setting.knobs};
    only.peer = setting.peer;
    return only;
}

/// One row: `repeat` timed builds, then one more of the builder alone with the allocation meter
/// (untimed).
TimingRow time_setting(const Workload& work, const ClusterTree& greedy, double greedy_cost,
                       const BuilderSetting& setting, int threads, const TimingOptions& options, unsigned cores) {
    TimingRow row;
    row.scene = work.spec;
    row.elements = work.elements;
    row.dimension = work.dimension;
    row.setting = setting;
    row.threads = threads;
    row.oversubscribed = cores != 0 && unsigned(threads) > cores;
    ThreadArena arena(threads);
    std::vector<double> seconds, hybrid_seconds, pass_seconds;
    TimedBuild first;
    for (int r = 0; r < options.repeat; ++r) {
        TimedBuild timed = arena.run([&] { return work.build(setting, r == 0); });
        seconds.push_back(timed.build_seconds);
        if (timed.hybrid_seconds) hybrid_seconds.push_back(*timed.hybrid_seconds);
        if (timed.pass_seconds) pass_seconds.push_back(*timed.pass_seconds);
        if (r == 0) first = std::move(timed);
        else if (!setting.peer && !bitwise_equal(timed.tree, first.tree)) // Embree's 2-thread builds may differ
            throw InternalError("the " + setting_name(setting) + " builder gave two different trees of " + work.spec);
    }
    row.median_seconds = median_of(seconds);
    if (!hybrid_seconds.empty()) row.hybrid_median_seconds = median_of(hybrid_seconds);
    if (!pass_seconds.empty()) row.pass_median_seconds = median_of(pass_seconds);
    row.min_seconds = *std::min_element(seconds.begin(), seconds.end());
    row.max_seconds = *std::max_element(seconds.begin(), seconds.end());
    if (AllocationMeter::installed() && !setting.peer) { // Embree allocates outside operator new
        const AllocationMeter meter;
        (void)arena.run([&] { return work.build(builder_only(setting), false); });
        row.peak_bytes = meter.peak();
    }
    const ClusterTree& tree = first.tree;
    // Approximate builders and Ward linkage (not non-decreasing) may invert heights; BVHs of the
    // exact and divisive builders have monotone ones.
    const bool monotone = !is_approximate(setting.builder) && work.cost_kind == CostKind::sah;
    if (const Validation check = validate(tree, work.elements, monotone); !check)
        throw InternalError("the " + setting_name(setting) + " builder produced an invalid tree: " + check.problem);
    row.cost_kind = work.cost_kind;
    row.cost = work.cost(tree);
    row.greedy_cost = greedy_cost;
    row.excess = greedy_cost > 0 ? (row.cost - greedy_cost) / greedy_cost : 0.0;
    row.foreign_share = foreign_cluster_share(tree, greedy);
    const ClusterTree& built = setting.has_pass() || setting.hybrid_size > 0 ? first.built : tree;
    if (!setting.peer && is_exact(setting.builder) && foreign_cluster_share(built, greedy) != 0.0) // 0: identical
        throw InternalError("the exact " + setting_name(setting) + " builder missed the greedy tree of " + work.spec);
    if (setting.has_pass() && row.cost > first.cost_before_pass)
        throw InternalError("the optimizing pass raised the SAH cost of the " + setting_name(setting) + " tree of " +
                            work.spec);
    if (options.rays && work.ray_cost) row.ray_cost = work.ray_cost(tree, arena);
    row.collapsed_cost = first.collapsed_cost;
    return row;
}

/// The recipe of a setting over a scene: the shared fields of `shared` where they apply to the
/// setting (the metric to agglomerative builders, hybrid and treelet settings to rows with those
/// stages), its builder with that builder's own knobs, its hybrid top and passes. A preset's row
/// takes its recipe whole, with the shared leaf collapse.
BvhRecipe recipe_of(const BuilderSetting& s, const BvhRecipe& shared) {
    if (s.preset) {
        BvhRecipe recipe = preset_recipe(*s.preset);
        recipe.leaf_size = shared.leaf_size;
        return recipe;
    }
    BvhRecipe recipe = shared;
    recipe.builder = s.builder;
    recipe.knobs = {};
    if (is_divisive(s.builder)) recipe.metric.reset();
    if (s.builder == BuilderKind::ploc) recipe.knobs.ploc_radius = s.knobs.ploc_radius;
    if (s.builder == BuilderKind::aac) {
        recipe.knobs.aac_delta = s.knobs.aac_delta;
        recipe.knobs.aac_epsilon = s.knobs.aac_epsilon;
    }
    recipe.hybrid_size = s.hybrid_size;
    if (s.hybrid_size == 0) {
        recipe.hybrid_weight.reset();
        recipe.hybrid_binned = false;
    }
    recipe.reinsertion_rounds = s.pass_rounds;
    if (s.pass_rounds == 0) recipe.reinsertion_share.reset();
    recipe.treelet_rounds = s.treelet_rounds;
    if (s.treelet_rounds == 0) recipe.treelet_leaves.reset();
    return recipe;
}

#if AGGLO_HAS_EMBREE
using PeerDevice = peers::EmbreeDevice;
#else
/// No peer: nothing to keep.
struct PeerDevice {
    explicit PeerDevice(int) {}
};
#endif

/// One build of a peer's builder over `boxes` in the kept `device`, in the calling arena's
/// thread count, with the shared leaf collapse for the first.
TimedBuild build_peer(PeerBuilder peer, const BvhRecipe& shared, const std::vector<Box>& boxes, bool first,
                      PeerDevice& device) {
    TimedBuild timed;
#if AGGLO_HAS_EMBREE
    peers::EmbreeResult built = peers::embree_build(
        device, boxes, peer == PeerBuilder::embree_low ? RTC_BUILD_QUALITY_LOW : RTC_BUILD_QUALITY_MEDIUM,
        tbb::this_task_arena::max_concurrency());
    timed.tree = std::move(built.tree);
    timed.build_seconds = built.seconds;
    if (first && shared.leaf_size > 0) {
        LeafCollapseConfig config;
        config.max_leaf_size = shared.leaf_size;
        timed.collapsed_cost = collapse_leaves(timed.tree, boxes, config).cost;
    }
#else
    (void)peer, (void)shared, (void)boxes, (void)first, (void)device;
    throw InternalError("a peer row in an agglo without Embree 3 (peer_setting refuses it)");
#endif
    return timed;
}

/// One build of a setting's recipe over `boxes` (build_bvh): SAH costs and the builder's own tree
/// only for the first.
TimedBuild build_scene(const BuilderSetting& s, const BvhRecipe& shared, const std::vector<Box>& boxes, bool first,
                       PeerDevice* device) {
    if (s.peer) {
        if (!device) throw InternalError("a peer row without its device");
        return build_peer(*s.peer, shared, boxes, first, *device);
    }
    BvhRunOptions run;
    run.costs = first;
    run.keep_built = first && (s.has_pass() || s.hybrid_size > 0);
    run.check = false; // time_setting validates the first tree itself
    const BvhRecipe recipe = recipe_of(s, shared);
    BvhResult bvh = build_bvh(recipe, boxes, run, recipe_option);
    TimedBuild timed;
    timed.tree = std::move(bvh.tree);
    timed.built = std::move(bvh.built);
    timed.build_seconds = bvh.build.seconds;
    if (s.hybrid_size > 0) timed.hybrid_seconds = bvh.hybrid.seconds;
    if (s.has_pass()) {
        timed.pass_seconds = bvh.reinsertion.seconds + bvh.treelets.seconds;
        timed.cost_before_pass = s.pass_rounds > 0 ? bvh.reinsertion.cost_before : bvh.treelets.cost_before;
    }
    if (first && recipe.leaf_size > 0) timed.collapsed_cost = bvh.collapse.cost_after;
    return timed;
}

/// A point file: a path ending in .csv, any case.
bool is_point_file(const std::string& spec) {
    if (spec.size() < 4) return false;
    std::string tail = spec.substr(spec.size() - 4);
    std::transform(tail.begin(), tail.end(), tail.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return tail == ".csv";
}

/// Whether a setting runs on a point file (Ward linkage, no pass, no hybrid top) or on a scene (BVHs).
bool applies(bool point_file, const BuilderSetting& s) {
    if (s.peer) return !point_file;
    return point_file ? clusters_points(s.builder) && !s.has_pass() && s.hybrid_size == 0 : builds_boxes(s.builder);
}

/// Sum of the merge heights on SciPy's scale (scipy_linkage).
double height_sum(const ClusterTree& tree) {
    double sum = 0;
    for (const LinkageRow& row : scipy_linkage(Linkage::ward, tree)) sum += row.height;
    return sum;
}

/// The knobs `agglo time` takes beside its builder list: each for a builder of the list, none
/// with the sweep, which runs every value.
void check_knobs(const std::vector<BuilderKind>& builders, bool sweep, const BuilderKnobs& knobs) {
    auto check = [&](bool set, RecipeField field, BuilderKind builder) {
        if (!set) return;
        const std::string option(recipe_option(field));
        if (sweep) throw InputError("option " + option + ": --sweep runs every value of it");
        if (std::find(builders.begin(), builders.end(), builder) == builders.end())
            throw InputError("option " + option + ": " + std::string(name_of(builder)) + " only, and it is not timed");
    };
    check(knobs.ploc_radius.has_value(), RecipeField::ploc_radius, BuilderKind::ploc);
    check(knobs.aac_delta.has_value(), RecipeField::aac_delta, BuilderKind::aac);
    check(knobs.aac_epsilon.has_value(), RecipeField::aac_epsilon, BuilderKind::aac);
    check(knobs.flann_checks.has_value(), RecipeField::flann_checks, BuilderKind::flann);
}

} // namespace

const char* name_of(CostKind kind) { return kind == CostKind::sah ? "sah" : "height_sum"; }

const char* name_of(PeerBuilder peer) { return peer == PeerBuilder::embree_low ? "embree-low" : "embree-medium"; }

bool has_embree_peer() { return AGGLO_HAS_EMBREE != 0; }

BuilderSetting peer_setting(PeerBuilder peer) {
    if (!has_embree_peer()) throw InputError(std::string(name_of(peer)) + ": this agglo was built without Embree 3");
    BuilderSetting setting;
    setting.peer = peer;
    return setting;
}

std::string_view builder_name(const BuilderSetting& s) { return s.peer ? name_of(*s.peer) : name_of(s.builder); }

std::string setting_name(const BuilderSetting& s) {
    if (s.peer) return name_of(*s.peer);
    const std::string knobs = knobs_text(s.builder, s.knobs);
    std::string share;
    if (s.preset && s.pass_rounds > 0)
        if (const auto part = preset_recipe(*s.preset).reinsertion_share) {
            char text[32];
            std::snprintf(text, sizeof text, " over %g", *part);
            share = text;
        }
    return (s.preset ? "preset " + std::string(name_of(*s.preset)) + ": " : std::string()) +
           std::string(name_of(s.builder)) + (knobs.empty() ? "" : " " + knobs) +
           (s.hybrid_size > 0 ? " + hybrid top S=" + std::to_string(s.hybrid_size) : "") +
           (s.pass_rounds > 0 ? " + pass " + std::to_string(s.pass_rounds) + share : "") +
           (s.treelet_rounds > 0 ? " + treelets " + std::to_string(s.treelet_rounds) : "");
}

BuilderSetting preset_setting(BvhPreset preset) {
    const BvhRecipe recipe = preset_recipe(preset);
    BuilderSetting setting{recipe.builder, recipe.knobs.values()};
    setting.hybrid_size = static_cast<std::uint32_t>(recipe.hybrid_size);
    setting.pass_rounds = recipe.reinsertion_rounds;
    setting.treelet_rounds = recipe.treelet_rounds;
    setting.preset = preset;
    return setting;
}

MachineInfo machine_info() {
    MachineInfo machine;
    machine.cores = std::thread::hardware_concurrency();
    machine.cpu = "unknown";
    std::ifstream cpuinfo("/proc/cpuinfo");
    for (std::string line; std::getline(cpuinfo, line);)
        if (line.rfind("model name", 0) == 0) {
            if (const std::size_t colon = line.find(':'); colon != std::string::npos) {
                const std::size_t begin = line.find_first_not_of(' ', colon + 1);
                if (begin != std::string::npos) machine.cpu = line.substr(begin);
            }
            break;
        }
    std::ifstream loadavg("/proc/loadavg");
    if (double load = 0; loadavg >> load) machine.load_before = load;
    return machine;
}

std::vector<BuilderKind> default_timing_builders() {
    std::vector<BuilderKind> builders;
    for (const BuilderKind builder : all_builders)
        if (builder != BuilderKind::naive) builders.push_back(builder);
    return builders;
}

std::vector<BuilderSetting> timing_settings(const std::vector<BuilderKind>& builders, bool sweep,
                                            const std::vector<int>& pass_rounds, const std::vector<int>& hybrid_sizes,
                                            int treelet_rounds, const BuilderKnobs& knobs) {
    check_knobs(builders, sweep, knobs);
    const ApproximateKnobs values = knobs.values();
    const bool one_aac = knobs.aac_delta || knobs.aac_epsilon;
    std::vector<BuilderSetting> settings;
    for (const BuilderKind builder : builders) {
        if (builder == BuilderKind::ploc && sweep) {
            for (const std::uint32_t radius : sweep_radii) {
                BuilderSetting setting{builder, {}};
                setting.knobs.ploc_radius = radius;
                settings.push_back(setting);
            }
        } else if (builder == BuilderKind::flann && sweep) {
            for (const std::uint32_t checks : sweep_checks) {
                BuilderSetting setting{builder, {}};
                setting.knobs.flann_checks = checks;
                settings.push_back(setting);
            }
        } else if (builder == BuilderKind::aac && one_aac) {
            settings.push_back({builder, values});
        } else if (builder == BuilderKind::aac) {
            for (const AacSetting& aac :
                 sweep ? std::span<const AacSetting>(sweep_aac) : std::span<const AacSetting>(aac_settings)) {
                BuilderSetting setting{builder, {}};
                setting.knobs.aac_delta = aac.delta;
                setting.knobs.aac_epsilon = aac.epsilon;
                settings.push_back(setting);
            }
        } else {
            settings.push_back({builder, values});
        }
    }
    if (pass_rounds.empty() && hybrid_sizes.empty() && treelet_rounds == 0) return settings;
    std::vector<BuilderSetting> with_passes;
    auto push_with_treelets = [&](const BuilderSetting& setting) {
        with_passes.push_back(setting);
        if (treelet_rounds == 0) return;
        BuilderSetting restructured = setting;
        restructured.treelet_rounds = static_cast<std::uint32_t>(treelet_rounds);
        with_passes.push_back(restructured);
    };
    auto push_with_passes = [&](const BuilderSetting& setting) {
        push_with_treelets(setting);
        for (const int rounds : pass_rounds) {
            BuilderSetting passed = setting;
            passed.pass_rounds = static_cast<std::uint32_t>(rounds);
            push_with_treelets(passed);
        }
    };
    for (const BuilderSetting& setting : settings) {
        if (!builds_boxes(setting.builder)) {
            with_passes.push_back(setting);
            continue;
        }
        push_with_passes(setting);
        for (const int size : hybrid_sizes) {
            BuilderSetting hybrid = setting;
            hybrid.hybrid_size = static_cast<std::uint32_t>(size);
            push_with_passes(hybrid);
        }
    }
    return with_passes;
}

TimingResults run_timing(const TimingOptions& options) {
    if (options.scenes.empty() || options.settings.empty() || options.threads.empty())
        throw InputError("nothing to time: no scene, builder or thread count");
    TimingResults results;
    results.machine = machine_info();
    results.repeat = options.repeat;
    results.recipe = options.recipe;
    const int most_threads = *std::max_element(options.threads.begin(), options.threads.end());
    std::size_t total = 0;
    for (const std::string& spec : options.scenes)
        for (const BuilderSetting& setting : options.settings)
            if (applies(is_point_file(spec), setting)) total += options.threads.size();
    // One peer device for every peer row, kept as a renderer keeps one, for the most threads.
    std::optional<PeerDevice> device;
    if (std::any_of(options.settings.begin(), options.settings.end(),
                    [](const BuilderSetting& s) { return s.peer.has_value(); }))
        device.emplace(most_threads);
    for (const std::string& spec : options.scenes) {
        Workload work;
        work.spec = spec;
        std::optional<Scene> scene;
        std::vector<Box> boxes;
        PointTable points;
        const bool point_file = is_point_file(spec);
        if (point_file) {
            points = read_csv_points(spec);
            work.elements = points.rows();
            work.dimension = points.dimension;
            work.cost_kind = CostKind::height_sum;
            work.build = [&](const BuilderSetting& s, bool) {
                TimedBuild timed;
                const auto start = std::chrono::steady_clock::now();
                timed.tree = cluster_points(s.builder, Linkage::ward, points, nullptr, s.knobs);
                timed.build_seconds = seconds_since(start);
                return timed;
            };
            work.cost = height_sum;
        } else {
            scene = load_scene(spec);
            boxes = triangle_boxes(scene->triangles);
            work.elements = boxes.size();
            work.build = [&](const BuilderSetting& s, bool first) {
                return build_scene(s, options.recipe, boxes, first, device ? &*device : nullptr);
            };
            work.cost = [&](const ClusterTree& tree) { return sah_cost(tree, boxes); };
            work.ray_cost = [&](const ClusterTree& tree, ThreadArena& arena) {
                return ray_cost_of(tree, *scene, arena);
            };
        }
        std::vector<BuilderSetting> settings;
        for (const BuilderSetting& setting : options.settings)
            if (applies(point_file, setting)) {
                check_element_count(setting.builder, work.elements, recipe_option);
                settings.push_back(setting);
            }
        if (settings.empty())
            throw InputError(spec + ": none of the builders asked for " +
                             (work.cost_kind == CostKind::sah ? "builds BVHs over a scene (flann clusters points)"
                                                              : "clusters points (use naive, heap, local, parallel "
                                                                "or flann)"));
        ClusterTree greedy;
        {
            ThreadArena arena(most_threads);
            greedy = arena.run([&] { return work.build({BuilderKind::parallel, {}}, false).tree; });
        }
        const double greedy_cost = work.cost(greedy);
        for (const BuilderSetting& setting : settings) {
            std::optional<double> one_thread;
            for (const int threads : options.threads) {
                TimingRow row =
                    time_setting(work, greedy, greedy_cost, setting, threads, options, results.machine.cores);
                if (threads == 1) one_thread = row.median_seconds;
                if (one_thread && row.median_seconds > 0) row.speedup = *one_thread / row.median_seconds;
                results.rows.push_back(std::move(row));
                if (options.progress)
                    options.progress(results.rows.size(), total,
                                     spec + " " + setting_name(setting) + " " + std::to_string(threads) + "T");
            }
        }
    }
    return results;
}

} // namespace agglo::app
