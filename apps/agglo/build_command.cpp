// `agglo build`: greedy BVH over a generated scene, with a human or a JSON report.

#include "arena.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "scene_bvh.hpp"
#include "stopwatch.hpp"

#include <agglo/core/cluster_tree.hpp>
#include <agglo/optimize/hybrid_top.hpp>
#include <agglo/optimize/reinsertion.hpp>
#include <agglo/optimize/treelet.hpp>
#include <agglo/render/leaf_collapse.hpp>
#include <agglo/render/sah_cost.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene/spec.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace agglo::app {

namespace {

std::string build_usage() {
    return "Usage: agglo build SCENE [--builder " + bvh_builder_choices() +
           "]\n"
           "                   [--radius R] [--delta D] [--epsilon E] [--metric area|volume] [--threads N]\n"
           "                   [--hybrid S] [--hybrid-weight unit|cost|elements] [--hybrid-binned]\n"
           "                   [--optimize R] [--treelets R] [--treelet-leaves K] [--leaves N] [--json]\n"
           "\n"
           "Builds a BVH over the bounding boxes of a scene's triangles: the exact greedy cluster tree\n"
           "(Walter et al. 2008), an approximation of it, or a divisive baseline; optionally rebuilds its top\n"
           "and runs optimizing passes over it; checks the tree and reports its SAH cost, depth, hash and\n"
           "the work done. Every exact builder gives the same tree (the same hash) for any thread count.\n"
           "\n"
           "Input:\n"
           "  SCENE            default: a furnished room, about 50k triangles\n"
           "                   random:N[:SEED]: N small random triangles in the unit cube (SEED default 1)\n"
           "                   grid:N: N unit right triangles on an integer grid (many exact ties)\n"
           "                   FILE: a mesh file, .obj .ply .off .stl .gltf .glb\n"
           "                   FILE.bsp or FILE.pk3:maps/NAME.bsp: a Quake III level (patches tessellated)\n"
           "                   subdivide:K:SCENE: SCENE with every triangle split into 4, K times\n"
           "                   ('agglo scenes fetch' downloads real meshes and levels, 'list' names them)\n"
           "\n"
           "Builder and knobs:\n"
           "  --builder B      exact greedy: naive (O(N^3), at most 5000 triangles), heap, local (default)\n"
           "                   or parallel; approximate: ploc (Meister and Bittner 2018) or aac (Gu et al.\n"
           "                   2013); divisive baselines: binned-sah (Wald 2007, 16 bins) or median\n"
           "  --radius R       ploc only: clusters searched on either side in Morton order (default 16;\n"
           "                   larger is slower and closer to the greedy tree, which N - 1 gives)\n"
           "  --delta D        aac only: subsets below D triangles are merged directly, down to D / 2\n"
           "                   clusters (default 20; the paper's fast setting is 4)\n"
           "  --epsilon E      aac only: a subset of n keeps c n^(0.5 - E) clusters, 0 to 0.5 (default\n"
           "                   0.1; the paper's fast setting is 0.2; smaller is slower and closer)\n"
           "  --metric M       agglomerative builders only: area (surface area of the union box, default)\n"
           "                   or volume\n"
           "\n"
           "After the build, in this order (each reports its time and the SAH cost before and after):\n"
           "  --hybrid S       keep the tree's maximal subtrees of at most S triangles and rebuild the\n"
           "                   levels above them top-down by a full SAH sweep ('greedy + hybrid top')\n"
           "  --hybrid-weight W  --hybrid only: a kept cluster's weight in the top's SAH: unit (1, default),\n"
           "                   cost (its subtree's SAH cost) or elements (its triangle count)\n"
           "  --hybrid-binned  --hybrid only: Wald's binned SAH (16 bins) instead of the full sweep\n"
           "  --optimize R     R rounds of reinsertion (Bittner et al. 2013): subtrees moved where the SAH\n"
           "                   cost falls, never where it rises ('greedy + pass')\n"
           "  --treelets R     R bottom-up sweeps of treelet restructuring (Karras and Aila 2013): each\n"
           "                   node's treelet rebuilt as its cheapest tree, found exactly ('greedy + pass')\n"
           "  --treelet-leaves K  --treelets only: subtrees per treelet, 3 to 10 (default 7; work grows as 3^K)\n"
           "  --leaves N       report the SAH leaf collapse of the final tree: subtrees of up to N triangles\n"
           "                   made one leaf where the SAH says so (the tree itself is unchanged)\n"
           "\n"
           "Threads:\n"
           "  --threads N      threads of the oneTBB arena the build and the passes run in, 1 to 1024\n"
           "                   (default 1); parallel, ploc, aac, the divisive builders and the passes use them\n"
           "\n"
           "Output:\n"
           "  --json           one JSON object on one line instead of the summary lines\n"
           "  -h, --help       print this help\n"
           "\n"
           "Examples:\n"
           "  agglo build default --builder parallel --threads 4\n"
           "  agglo build random:100000 --builder ploc --radius 32 --json\n"
           "  agglo build scene.obj --hybrid 1 --optimize 8 --treelets 3\n";
}

constexpr std::array<cli::OptionSpec, 14> build_options{{{"--builder", "BUILDER"},
                                                         {"--radius", "R"},
                                                         {"--delta", "D"},
                                                         {"--epsilon", "E"},
                                                         {"--threads", "N"},
                                                         {"--metric", "area|volume"},
                                                         {"--hybrid", "S"},
                                                         {"--hybrid-weight", "unit|cost|elements"},
                                                         {"--hybrid-binned", ""},
                                                         {"--optimize", "R"},
                                                         {"--treelets", "R"},
                                                         {"--treelet-leaves", "K"},
                                                         {"--leaves", "N"},
                                                         {"--json", ""}}};
constexpr std::array<std::string_view, 1> build_positionals{"SCENE"};

/// One stage after the build (hybrid top, reinsertion, treelets): its time and the SAH cost
/// before and after it.
struct StageReport {
    double seconds = 0, cost_before = 0, cost_after = 0;
};

/// Everything the report shows about one build.
struct BuildReport {
    std::string scene;
    std::size_t elements = 0;
    BuilderKind builder{};
    BoxMetric metric{};
    ApproximateKnobs knobs;
    int threads = 1;
    double build_seconds = 0;
    double sah_cost = 0;
    std::uint64_t tree_hash = 0;
    std::size_t max_depth = 0;
    BuildStats stats;
    std::size_t hybrid_size = 0; ///< the hybrid top's cluster_size; 0: no hybrid top
    HybridTopWeight hybrid_weight = HybridTopWeight::unit;
    bool hybrid_binned = false;
    StageReport hybrid_stage;
    HybridTopStats hybrid;
    std::uint32_t optimize_rounds = 0; ///< 0: no reinsertion pass
    StageReport pass_stage;
    ReinsertionStats pass;
    std::uint32_t treelet_rounds = 0; ///< 0: no treelet restructuring
    std::uint32_t treelet_leaves = TreeletConfig{}.treelet_leaves;
    StageReport treelet_stage;
    TreeletStats treelets;
    std::uint32_t max_leaf_size = 0; ///< 0: no leaf collapse reported
    LeafCollapse leaves;
    double collapse_seconds = 0;
};

const char* hybrid_weight_name(HybridTopWeight weight) {
    return weight == HybridTopWeight::unit ? "unit" : weight == HybridTopWeight::elements ? "elements" : "cost";
}

void print_json(const BuildReport& r) {
    nlohmann::ordered_json json;
    json["scene"] = r.scene;
    json["elements"] = r.elements;
    json["builder"] = name_of(r.builder);
    if (r.builder == BuilderKind::ploc) json["radius"] = r.knobs.ploc_radius;
    if (r.builder == BuilderKind::aac) {
        json["delta"] = r.knobs.aac_delta;
        json["epsilon"] = r.knobs.aac_epsilon;
    }
    json["threads"] = r.threads;
    json["metric"] = name_of(r.metric);
    json["build_seconds"] = r.build_seconds;
    json["sah_cost"] = r.sah_cost;
    json["tree_hash"] = hex64(r.tree_hash);
    json["max_depth"] = r.max_depth;
    json["merges"] = r.stats.merges;
    json["best_match_queries"] = r.stats.best_match_queries;
    json["nodes_visited"] = r.stats.nodes_visited;
    json["distance_evaluations"] = r.stats.distance_evaluations;
    json["chain_steps"] = r.stats.chain_steps;
    json["merge_decided"] = r.stats.merge_decided;
    json["heap_pops"] = r.stats.heap_pops;
    json["rebuilds"] = r.stats.rebuilds;
    json["phases"] = r.stats.phases;
    if (r.hybrid_size > 0) {
        json["hybrid_cluster_size"] = r.hybrid_size;
        json["hybrid_weight"] = hybrid_weight_name(r.hybrid_weight);
        json["hybrid_binned"] = r.hybrid_binned;
        json["hybrid_seconds"] = r.hybrid_stage.seconds;
        json["hybrid_clusters"] = r.hybrid.clusters;
        json["sah_cost_before_hybrid"] = r.hybrid_stage.cost_before;
    }
    if (r.optimize_rounds > 0) {
        json["optimize_rounds"] = r.optimize_rounds;
        json["optimize_seconds"] = r.pass_stage.seconds;
        json["sah_cost_before_pass"] = r.pass_stage.cost_before;
        json["pass_rounds_run"] = r.pass.rounds;
        json["pass_moves_applied"] = r.pass.moves_applied;
    }
    if (r.treelet_rounds > 0) {
        json["treelet_rounds"] = r.treelet_rounds;
        json["treelet_leaves"] = r.treelet_leaves;
        json["treelet_seconds"] = r.treelet_stage.seconds;
        json["sah_cost_before_treelets"] = r.treelet_stage.cost_before;
        json["treelet_rounds_run"] = r.treelets.rounds;
        json["treelets_restructured"] = r.treelets.restructured;
    }
    if (r.max_leaf_size > 0) {
        json["max_leaf_size"] = r.max_leaf_size;
        json["leaves"] = r.leaves.leaf_count;
        json["sah_cost_with_leaves"] = r.leaves.cost;
        json["collapse_seconds"] = r.collapse_seconds;
    }
    std::printf("%s\n", json.dump().c_str());
}

void print_summary(const BuildReport& r) {
    std::printf("scene %s: %zu triangles\n", r.scene.c_str(), r.elements);
    const std::string knobs = knobs_text(r.builder, r.knobs);
    const std::string knobs_note = knobs.empty() ? "" : " (" + knobs + ")";
    std::printf("builder %s%s, metric %s: built in %.3f s\n", std::string(name_of(r.builder)).c_str(),
                knobs_note.c_str(), std::string(name_of(r.metric)).c_str(), r.build_seconds);
    if (r.hybrid_size > 0)
        std::printf("hybrid top, S = %zu (%zu clusters, %s weights, %s) in %.3f s: SAH cost %.6g -> %.6g\n",
                    r.hybrid_size, r.hybrid.clusters, hybrid_weight_name(r.hybrid_weight),
                    r.hybrid_binned ? "16 bins" : "full sweep", r.hybrid_stage.seconds, r.hybrid_stage.cost_before,
                    r.hybrid_stage.cost_after);
    if (r.optimize_rounds > 0)
        std::printf("reinsertion, %u rounds (%u run, %llu moves) in %.3f s: SAH cost %.6g -> %.6g\n", r.optimize_rounds,
                    r.pass.rounds, static_cast<unsigned long long>(r.pass.moves_applied), r.pass_stage.seconds,
                    r.pass_stage.cost_before, r.pass_stage.cost_after);
    if (r.treelet_rounds > 0)
        std::printf("treelets of %u leaves, %u rounds (%u run, %llu rebuilt) in %.3f s: SAH cost %.6g -> %.6g\n",
                    r.treelet_leaves, r.treelet_rounds, r.treelets.rounds,
                    static_cast<unsigned long long>(r.treelets.restructured), r.treelet_stage.seconds,
                    r.treelet_stage.cost_before, r.treelet_stage.cost_after);
    std::printf("SAH cost %.6g, max depth %zu, tree hash %s\n", r.sah_cost, r.max_depth, hex64(r.tree_hash).c_str());
    if (r.max_leaf_size > 0)
        std::printf("SAH leaf collapse, up to %u per leaf, in %.3f s: %zu leaves, SAH cost %.6g\n", r.max_leaf_size,
                    r.collapse_seconds, r.leaves.leaf_count, r.leaves.cost);
    std::printf("%llu best-match queries, %llu k-d tree nodes visited\n",
                static_cast<unsigned long long>(r.stats.best_match_queries),
                static_cast<unsigned long long>(r.stats.nodes_visited));
}

} // namespace

int run_build(const std::vector<std::string>& args) {
    const cli::Arguments arguments = cli::parse("agglo build", args, build_options, build_positionals);
    if (arguments.help) {
        std::fputs(build_usage().c_str(), stdout);
        return 0;
    }
    BuildReport report;
    report.scene = arguments.positionals[0];
    report.builder = parse_bvh_builder(arguments.value("--builder").value_or("local"));
    report.metric = parse_box_metric(arguments.value("--metric").value_or("area"));
    if (is_divisive(report.builder) && arguments.value("--metric"))
        throw InputError("--metric applies to the agglomerative builders; the " + std::string(name_of(report.builder)) +
                         " builder splits by box centroids");
    report.knobs = approximate_knobs(arguments, report.builder);
    report.threads = cli::thread_count(arguments);
    if (const auto rounds = arguments.value("--optimize"))
        report.optimize_rounds = static_cast<std::uint32_t>(cli::positive_int("--optimize", *rounds, 1 << 20));
    if (const auto rounds = arguments.value("--treelets"))
        report.treelet_rounds = static_cast<std::uint32_t>(cli::positive_int("--treelets", *rounds, 1 << 20));
    if (const auto leaves = arguments.value("--treelet-leaves")) {
        if (report.treelet_rounds == 0)
            throw InputError("--treelet-leaves applies to --treelets R, which is not given");
        report.treelet_leaves = static_cast<std::uint32_t>(cli::positive_int("--treelet-leaves", *leaves, 10));
        if (report.treelet_leaves < 3) throw InputError("option --treelet-leaves: " + *leaves + " is below 3");
    }
    if (const auto size = arguments.value("--hybrid"))
        report.hybrid_size = static_cast<std::size_t>(cli::positive_int("--hybrid", *size, 1 << 30));
    if (const auto weight = arguments.value("--hybrid-weight")) {
        if (*weight == "elements") report.hybrid_weight = HybridTopWeight::elements;
        else if (*weight == "cost") report.hybrid_weight = HybridTopWeight::subtree_cost;
        else if (*weight != "unit")
            throw InputError("option --hybrid-weight: '" + *weight + "' is not unit, cost or elements");
    }
    report.hybrid_binned = arguments.flag("--hybrid-binned");
    if (const auto most = arguments.value("--leaves"))
        report.max_leaf_size = static_cast<std::uint32_t>(cli::positive_int("--leaves", *most, 1 << 20));
    if (report.hybrid_size == 0 && (arguments.value("--hybrid-weight") || report.hybrid_binned))
        throw InputError(std::string(arguments.value("--hybrid-weight") ? "--hybrid-weight" : "--hybrid-binned") +
                         " applies to --hybrid S, which is not given");
    ThreadArena arena(report.threads);
    SceneBvh built = build_scene_bvh(report.scene, report.builder, report.metric, arena, &report.stats, report.knobs);
    report.elements = built.boxes.size();
    report.build_seconds = built.build_seconds;
    report.sah_cost = sah_cost(built.tree, built.boxes);
    // Each stage replaces the tree in the arena and reports its time and the SAH cost around it.
    const auto run_stage = [&](StageReport& reported, auto&& stage) {
        reported.cost_before = report.sah_cost;
        const auto start = std::chrono::steady_clock::now();
        arena.run([&] { built.tree = stage(built.tree); });
        reported.seconds = seconds_since(start);
        report.sah_cost = reported.cost_after = sah_cost(built.tree, built.boxes);
    };
    if (report.hybrid_size > 0) {
        HybridTopConfig config;
        config.cluster_size = report.hybrid_size;
        config.weight = report.hybrid_weight;
        config.bins = report.hybrid_binned ? 16 : 0;
        config.stats = &report.hybrid;
        run_stage(report.hybrid_stage,
                  [&](const ClusterTree& tree) { return HybridTopBuilder::build(tree, built.boxes, config); });
    }
    if (report.optimize_rounds > 0) {
        ReinsertionConfig config;
        config.rounds = report.optimize_rounds;
        config.stats = &report.pass;
        run_stage(report.pass_stage,
                  [&](const ClusterTree& tree) { return ReinsertionOptimizer::optimize(tree, built.boxes, config); });
    }
    if (report.treelet_rounds > 0) {
        TreeletConfig config;
        config.rounds = report.treelet_rounds;
        config.treelet_leaves = report.treelet_leaves;
        config.stats = &report.treelets;
        run_stage(report.treelet_stage,
                  [&](const ClusterTree& tree) { return TreeletOptimizer::optimize(tree, built.boxes, config); });
    }
    if (report.max_leaf_size > 0) {
        LeafCollapseConfig config;
        config.max_leaf_size = report.max_leaf_size;
        const auto start = std::chrono::steady_clock::now();
        report.leaves = collapse_leaves(built.tree, built.boxes, config);
        report.collapse_seconds = seconds_since(start);
    }
    report.tree_hash = tree_hash(built.tree);
    report.max_depth = max_depth(built.tree);
    if (arguments.flag("--json")) print_json(report);
    else print_summary(report);
    return 0;
}

} // namespace agglo::app
