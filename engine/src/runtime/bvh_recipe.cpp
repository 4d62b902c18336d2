#include <agglo/runtime/bvh_recipe.hpp>

#include <agglo/core/error.hpp>
#include <agglo/render/sah_cost.hpp>

#include <array>
#include <chrono>
#include <string>
#include <utility>

namespace agglo {

namespace {

std::string text(std::string_view view) { return std::string(view); }

/// A number out of [low, high], named by its field.
template <class T>
void check_range(RecipeField field, const std::optional<T>& value, T low, T high, FieldNames names) {
    if (value && !(*value >= low && *value <= high))
        throw InputError(text(names(field)) + ": " + std::to_string(*value) + " is not from " + std::to_string(low) +
                         " to " + std::to_string(high));
}

/// `field`, set, applies to `stage`, which is not asked for.
void check_needs(bool set, RecipeField field, bool stage_run, RecipeField stage, FieldNames names) {
    if (set && !stage_run)
        throw InputError(text(names(field)) + " applies to " + text(names(stage)) + ", which is not given");
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// Runs one stage over `tree` (replacing it), timed alone, with the SAH cost around it.
template <class Stage>
void run_stage(ClusterTree& tree, std::span<const Box> boxes, double& cost, const BvhRunOptions& options,
               StageReport& report, Stage&& stage) {
    report.cost_before = cost;
    const auto start = std::chrono::steady_clock::now();
    tree = stage(tree);
    report.seconds = seconds_since(start);
    if (options.costs) cost = report.cost_after = sah_cost(tree, boxes);
}

HybridTopConfig hybrid_config(const BvhRecipe& recipe, HybridTopStats* stats) {
    HybridTopConfig config;
    config.cluster_size = recipe.hybrid_size;
    config.weight = recipe.hybrid_weight.value_or(HybridTopWeight::unit);
    config.bins = recipe.hybrid_binned ? 16 : 0;
    config.stats = stats;
    return config;
}

ReinsertionConfig reinsertion_config(const BvhRecipe& recipe, ReinsertionStats* stats) {
    ReinsertionConfig config;
    config.rounds = recipe.reinsertion_rounds;
    config.candidate_share = recipe.reinsertion_share.value_or(1.0);
    config.stats = stats;
    return config;
}

TreeletConfig treelet_config(const BvhRecipe& recipe, TreeletStats* stats) {
    TreeletConfig config;
    config.rounds = recipe.treelet_rounds;
    if (recipe.treelet_leaves) config.treelet_leaves = *recipe.treelet_leaves;
    config.stats = stats;
    return config;
}

/// The stages after the builder over result.tree, in the recipe's order.
void run_stages(const BvhRecipe& recipe, std::span<const Box> boxes, const BvhRunOptions& options, BvhResult& result) {
    double cost = result.sah_cost;
    const auto stage = [&](bool asked, StageReport& report, auto&& apply) {
        if (asked) run_stage(result.tree, boxes, cost, options, report, apply);
    };
    const HybridTopConfig hybrid = hybrid_config(recipe, &result.hybrid_stats);
    stage(recipe.hybrid_size > 0, result.hybrid,
          [&](const ClusterTree& t) { return HybridTopBuilder::build(t, boxes, hybrid); });
    const ReinsertionConfig reinsertion = reinsertion_config(recipe, &result.reinsertion_stats);
    stage(recipe.reinsertion_rounds > 0, result.reinsertion,
          [&](const ClusterTree& t) { return ReinsertionOptimizer::optimize(t, boxes, reinsertion); });
    const TreeletConfig treelets = treelet_config(recipe, &result.treelet_stats);
    stage(recipe.treelet_rounds > 0, result.treelets,
          [&](const ClusterTree& t) { return TreeletOptimizer::optimize(t, boxes, treelets); });
    result.sah_cost = cost;
    if (recipe.leaf_size > 0) {
        LeafCollapseConfig config;
        config.max_leaf_size = recipe.leaf_size;
        result.collapse.cost_before = cost;
        const auto start = std::chrono::steady_clock::now();
        result.leaves = collapse_leaves(result.tree, boxes, config);
        result.collapse.seconds = seconds_since(start);
        result.collapse.cost_after = result.leaves.cost;
    }
}

} // namespace

ApproximateKnobs BuilderKnobs::values() const {
    ApproximateKnobs knobs;
    if (ploc_radius) knobs.ploc_radius = *ploc_radius;
    if (aac_delta) knobs.aac_delta = *aac_delta;
    if (aac_epsilon) knobs.aac_epsilon = *aac_epsilon;
    if (flann_checks) knobs.flann_checks = *flann_checks;
    return knobs;
}

BvhRecipe preset_recipe(BvhPreset preset) {
    BvhRecipe recipe;
    switch (preset) {
    case BvhPreset::exact: break;
    case BvhPreset::fast:
        // The fastest AAC setting whose trees stayed within 2% of the greedy ones on the BVH
        // table's scenes; a larger delta or a smaller epsilon is slower, not always closer.
        recipe.builder = BuilderKind::aac;
        recipe.knobs.aac_delta = 10;
        recipe.knobs.aac_epsilon = 0.1;
        break;
    case BvhPreset::quality:
        // Binned SAH's top-down tree, then reinsertion of the subtrees under the largest fifth
        // of the boxes and two treelet sweeps: the most SAH removed per unit of time measured.
        recipe.builder = BuilderKind::binned_sah;
        recipe.reinsertion_rounds = 2;
        recipe.reinsertion_share = 0.2;
        recipe.treelet_rounds = 2;
        break;
    }
    return recipe;
}

std::string_view field_name(RecipeField field) {
    static constexpr std::array<std::string_view, 14> names{
        "builder",           "metric",         "ploc_radius",    "aac_delta",     "aac_epsilon",
        "flann_checks",      "hybrid_size",    "hybrid_weight",  "hybrid_binned", "reinsertion_rounds",
        "reinsertion_share", "treelet_rounds", "treelet_leaves", "leaf_size"};
    return names[static_cast<std::size_t>(field)];
}

void validate_knobs(BuilderKind builder, const BuilderKnobs& knobs, FieldNames names) {
    const auto only_for = [&](bool set, RecipeField field, BuilderKind owner, std::string_view what) {
        if (set && builder != owner)
            throw InputError(text(names(field)) + " is the " + text(what) + " of " + text(names(RecipeField::builder)) +
                             " " + text(name_of(owner)) + "; the " + text(name_of(builder)) + " builder has none");
    };
    only_for(knobs.ploc_radius.has_value(), RecipeField::ploc_radius, BuilderKind::ploc, "search radius");
    only_for(knobs.aac_delta.has_value(), RecipeField::aac_delta, BuilderKind::aac, "subset size");
    only_for(knobs.aac_epsilon.has_value(), RecipeField::aac_epsilon, BuilderKind::aac, "reduction exponent");
    only_for(knobs.flann_checks.has_value(), RecipeField::flann_checks, BuilderKind::flann, "search budget");
    check_range(RecipeField::ploc_radius, knobs.ploc_radius, 1u, max_ploc_radius, names);
    check_range(RecipeField::aac_delta, knobs.aac_delta, min_aac_delta, max_aac_delta, names);
    check_range(RecipeField::aac_epsilon, knobs.aac_epsilon, 0.0, max_aac_epsilon, names);
    check_range(RecipeField::flann_checks, knobs.flann_checks, 0u, max_flann_checks, names);
}

void check_element_count(BuilderKind builder, std::size_t elements, FieldNames names) {
    if (builder == BuilderKind::naive && elements > naive_element_limit)
        throw InputError("the naive builder is O(N^3) and refuses more than " + std::to_string(naive_element_limit) +
                         " elements, got " + std::to_string(elements) + ": use " + text(names(RecipeField::builder)) +
                         " heap or local");
}

void validate(const BvhRecipe& recipe, std::size_t elements, FieldNames names) {
    if (!builds_boxes(recipe.builder))
        throw InputError(text(names(RecipeField::builder)) + " " + text(name_of(recipe.builder)) + ": the " +
                         text(name_of(recipe.builder)) + " builder clusters points only");
    if (is_divisive(recipe.builder) && recipe.metric)
        throw InputError(text(names(RecipeField::metric)) + " applies to the agglomerative builders; the " +
                         text(name_of(recipe.builder)) + " builder splits by box centroids");
    validate_knobs(recipe.builder, recipe.knobs, names);
    const auto count = [](auto value) -> std::optional<decltype(value)> {
        if (value == 0) return std::nullopt;
        return value;
    };
    check_range(RecipeField::hybrid_size, count(recipe.hybrid_size), std::size_t(1), max_hybrid_size, names);
    check_range(RecipeField::reinsertion_rounds, count(recipe.reinsertion_rounds), 1u, max_pass_rounds, names);
    if (recipe.reinsertion_share && !(*recipe.reinsertion_share > 0.0 && *recipe.reinsertion_share <= 1.0))
        throw InputError(text(names(RecipeField::reinsertion_share)) + ": " +
                         std::to_string(*recipe.reinsertion_share) + " is not above 0 and at most 1");
    check_range(RecipeField::treelet_rounds, count(recipe.treelet_rounds), 1u, max_pass_rounds, names);
    check_range(RecipeField::treelet_leaves, recipe.treelet_leaves, min_treelet_leaves, max_treelet_leaves, names);
    check_range(RecipeField::leaf_size, count(recipe.leaf_size), 1u, max_collapse_leaf_size, names);
    check_needs(recipe.treelet_leaves.has_value(), RecipeField::treelet_leaves, recipe.treelet_rounds > 0,
                RecipeField::treelet_rounds, names);
    check_needs(recipe.reinsertion_share.has_value(), RecipeField::reinsertion_share, recipe.reinsertion_rounds > 0,
                RecipeField::reinsertion_rounds, names);
    check_needs(recipe.hybrid_weight.has_value(), RecipeField::hybrid_weight, recipe.hybrid_size > 0,
                RecipeField::hybrid_size, names);
    check_needs(recipe.hybrid_binned, RecipeField::hybrid_binned, recipe.hybrid_size > 0, RecipeField::hybrid_size,
                names);
    if (elements > 0) check_element_count(recipe.builder, elements, names);
}

BvhResult build_bvh(const BvhRecipe& recipe, std::span<const Box> boxes, const BvhRunOptions& options,
                    FieldNames names) {
    validate(recipe, boxes.size(), names);
    BvhResult result;
    const auto start = std::chrono::steady_clock::now();
    result.tree = build_boxes(recipe.builder, recipe.box_metric(), boxes, options.count_work ? &result.stats : nullptr,
                              recipe.knobs.values());
    result.build.seconds = seconds_since(start);
    // Approximate builders may invert heights; the exact and divisive ones give monotone ones.
    if (options.check)
        if (const Validation check = validate(result.tree, boxes.size(), !is_approximate(recipe.builder)); !check)
            throw InternalError("the " + text(name_of(recipe.builder)) +
                                " builder produced an invalid tree: " + check.problem);
    if (options.costs) result.sah_cost = result.build.cost_after = sah_cost(result.tree, boxes);
    if (options.keep_built) result.built = result.tree;
    run_stages(recipe, boxes, options, result);
    return result;
}

BvhResult optimize_bvh(const BvhRecipe& recipe, const ClusterTree& tree, std::span<const Box> boxes,
                       const BvhRunOptions& options) {
    BvhResult result;
    result.tree = tree;
    if (options.costs) result.sah_cost = sah_cost(tree, boxes);
    if (options.keep_built) result.built = tree;
    run_stages(recipe, boxes, options, result);
    return result;
}

} // namespace agglo
