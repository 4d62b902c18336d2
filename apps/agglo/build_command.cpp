// `agglo build`: greedy BVH over a generated scene, with a human or a JSON report.

#include "arena.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "option_groups.hpp"
#include "recipe_options.hpp"
#include "scene_bvh.hpp"

#include <agglo/core/cluster_tree.hpp>
#include <agglo/runtime/bvh_recipe.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace agglo::app {

namespace {

/// Everything the report shows about one build.
struct BuildReport {
    std::string scene;
    std::size_t elements = 0;
    std::optional<std::string> preset; ///< the --preset the recipe starts from
    BvhRecipe recipe;
    int threads = 1;
    BvhResult bvh;
    double init_seconds = 0; ///< the arena's start, before the build
    std::uint64_t tree_hash = 0;
    std::size_t max_depth = 0;
};

void print_json(const BuildReport& r) {
    const BvhRecipe& recipe = r.recipe;
    const ApproximateKnobs knobs = recipe.knobs.values();
    const BuildStats& stats = r.bvh.stats;
    nlohmann::ordered_json json;
    json["scene"] = r.scene;
    json["elements"] = r.elements;
    json["builder"] = name_of(recipe.builder);
    if (recipe.builder == BuilderKind::ploc) json["radius"] = knobs.ploc_radius;
    if (recipe.builder == BuilderKind::aac) {
        json["delta"] = knobs.aac_delta;
        json["epsilon"] = knobs.aac_epsilon;
    }
    json["threads"] = r.threads;
    json["metric"] = name_of(recipe.box_metric());
    json["preset"] = r.preset ? nlohmann::ordered_json(*r.preset) : nlohmann::ordered_json();
    json["init_seconds"] = r.init_seconds;
    json["build_seconds"] = r.bvh.build.seconds;
    json["sah_cost"] = r.bvh.sah_cost;
    json["tree_hash"] = hex64(r.tree_hash);
    json["max_depth"] = r.max_depth;
    json["merges"] = stats.merges;
    json["best_match_queries"] = stats.best_match_queries;
    json["nodes_visited"] = stats.nodes_visited;
    json["distance_evaluations"] = stats.distance_evaluations;
    json["chain_steps"] = stats.chain_steps;
    json["merge_decided"] = stats.merge_decided;
    json["heap_pops"] = stats.heap_pops;
    json["rebuilds"] = stats.rebuilds;
    json["phases"] = stats.phases;
    const BvhResult& bvh = r.bvh;
    const std::uint32_t treelet_leaves = recipe.treelet_leaves.value_or(TreeletConfig{}.treelet_leaves);
    const ReinsertionStats& passes = bvh.reinsertion_stats;
    const LeafCollapse& collapsed = bvh.leaves;
    if (recipe.hybrid_size > 0) {
        json["hybrid_cluster_size"] = recipe.hybrid_size;
        json["hybrid_weight"] = hybrid_weight_name(recipe.hybrid_weight.value_or(HybridTopWeight::unit));
        json["hybrid_binned"] = recipe.hybrid_binned;
        json["hybrid_seconds"] = bvh.hybrid.seconds;
        json["hybrid_clusters"] = bvh.hybrid_stats.clusters;
        json["sah_cost_before_hybrid"] = bvh.hybrid.cost_before;
    }
    if (recipe.reinsertion_rounds > 0) {
        json["optimize_rounds"] = recipe.reinsertion_rounds;
        json["optimize_seconds"] = bvh.reinsertion.seconds;
        json["sah_cost_before_pass"] = bvh.reinsertion.cost_before;
        json["pass_rounds_run"] = passes.rounds;
        json["pass_moves_applied"] = passes.moves_applied;
        json["optimize_share"] = recipe.reinsertion_share.value_or(1.0);
    }
    if (recipe.treelet_rounds > 0) {
        json["treelet_rounds"] = recipe.treelet_rounds;
        json["treelet_leaves"] = treelet_leaves;
        json["treelet_seconds"] = bvh.treelets.seconds;
        json["sah_cost_before_treelets"] = bvh.treelets.cost_before;
        json["treelet_rounds_run"] = bvh.treelet_stats.rounds;
        json["treelets_restructured"] = bvh.treelet_stats.restructured;
    }
    if (recipe.leaf_size > 0) {
        json["max_leaf_size"] = recipe.leaf_size;
        json["leaves"] = collapsed.leaf_count;
        json["sah_cost_with_leaves"] = collapsed.cost;
        json["collapse_seconds"] = bvh.collapse.seconds;
    }
    std::printf("%s\n", json.dump().c_str());
}

void print_summary(const BuildReport& r) {
    const BvhRecipe& recipe = r.recipe;
    const BvhResult& bvh = r.bvh;
    std::printf("scene %s: %zu triangles\n", r.scene.c_str(), r.elements);
    const std::string knobs = knobs_text(recipe.builder, recipe.knobs.values());
    const std::string knobs_note = knobs.empty() ? "" : " (" + knobs + ")";
    const std::string preset_note = r.preset ? "preset " + *r.preset + ", " : "";
    std::printf("%sbuilder %s%s, metric %s: built in %.3f s\n", preset_note.c_str(),
                std::string(name_of(recipe.builder)).c_str(), knobs_note.c_str(),
                std::string(name_of(recipe.box_metric())).c_str(), bvh.build.seconds);
    if (recipe.hybrid_size > 0)
        std::printf("hybrid top, S = %zu (%zu clusters, %s weights, %s) in %.3f s: SAH cost %.6g -> %.6g\n",
                    recipe.hybrid_size, bvh.hybrid_stats.clusters,
                    hybrid_weight_name(recipe.hybrid_weight.value_or(HybridTopWeight::unit)),
                    recipe.hybrid_binned ? "16 bins" : "full sweep", bvh.hybrid.seconds, bvh.hybrid.cost_before,
                    bvh.hybrid.cost_after);
    if (recipe.reinsertion_rounds > 0) {
        char share[48] = "";
        if (recipe.reinsertion_share)
            std::snprintf(share, sizeof share, " over %g of the nodes", *recipe.reinsertion_share);
        std::printf("reinsertion, %u rounds%s (%u run, %llu moves) in %.3f s: SAH cost %.6g -> %.6g\n",
                    recipe.reinsertion_rounds, share, bvh.reinsertion_stats.rounds,
                    static_cast<unsigned long long>(bvh.reinsertion_stats.moves_applied), bvh.reinsertion.seconds,
                    bvh.reinsertion.cost_before, bvh.reinsertion.cost_after);
    }
    if (recipe.treelet_rounds > 0)
        std::printf("treelets of %u leaves, %u rounds (%u run, %llu rebuilt) in %.3f s: SAH cost %.6g -> %.6g\n",
                    recipe.treelet_leaves.value_or(TreeletConfig{}.treelet_leaves), recipe.treelet_rounds,
                    bvh.treelet_stats.rounds, static_cast<unsigned long long>(bvh.treelet_stats.restructured),
                    bvh.treelets.seconds, bvh.treelets.cost_before, bvh.treelets.cost_after);
    std::printf("SAH cost %.6g, max depth %zu, tree hash %s\n", bvh.sah_cost, r.max_depth, hex64(r.tree_hash).c_str());
    if (recipe.leaf_size > 0)
        std::printf("SAH leaf collapse, up to %u per leaf, in %.3f s: %zu leaves, SAH cost %.6g\n", recipe.leaf_size,
                    bvh.collapse.seconds, bvh.leaves.leaf_count, bvh.leaves.cost);
    std::printf("%llu best-match queries, %llu k-d tree nodes visited\n",
                static_cast<unsigned long long>(bvh.stats.best_match_queries),
                static_cast<unsigned long long>(bvh.stats.nodes_visited));
}

int run_build(const cli::Arguments& arguments) {
    BuildReport report;
    report.scene = arguments.positionals[0];
    report.recipe = parse_recipe(arguments);
    report.preset = arguments.value("--preset");
    report.threads = cli::thread_count(arguments);
    ThreadArena arena(report.threads);
    BvhRunOptions options;
    options.count_work = true;
    SceneBvh built = build_scene_bvh(report.scene, report.recipe, arena, options);
    report.elements = built.boxes.size();
    report.bvh = std::move(built.bvh);
    report.init_seconds = built.init_seconds;
    report.tree_hash = tree_hash(report.bvh.tree);
    report.max_depth = max_depth(report.bvh.tree);
    (arguments.flag("--json") ? print_json : print_summary)(report);
    return 0;
}

} // namespace

const cli::Command& build_command() {
    static const cli::Command command{
        "build",
        R"(Builds a BVH over the bounding boxes of a scene's triangles: the exact greedy cluster tree
(Walter et al. 2008), an approximation of it, or a divisive baseline; optionally rebuilds its top
and runs optimizing passes over it; checks the tree and reports its SAH cost, depth, hash and
the work done. Every exact builder gives the same tree (the same hash) for any thread count.
)",
        "build a BVH over a triangle scene (generated or a file) and report its quality",
        cli::options_of({scene_input(), recipe_options(), threads_options(), json_option()}),
        "",
        R"(  agglo build default --builder parallel --threads 4
  agglo build random:100000 --builder ploc --radius 32 --json
  agglo build scene.obj --preset quality
  agglo build scene.obj --hybrid 1 --optimize 8 --treelets 3)",
        run_build};
    return command;
}

} // namespace agglo::app
