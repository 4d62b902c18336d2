#include "recipe_options.hpp"

#include <agglo/core/error.hpp>

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

namespace agglo::app {

namespace {

constexpr std::string_view builder_group = "Builder and knobs";
constexpr std::string_view stage_group =
    "After the build, in this order (each reports its time and the SAH cost before "
    "and after)";

/// The recipe group; --builder's choices are filled in by recipe_options.
const std::array<cli::OptionSpec, 14> recipe_specs{{
    {"--preset", "P",
     "a named recipe: exact (the greedy tree; the default), fast (the fastest setting within 2% of the greedy "
     "tree's SAH cost) or quality (the cheapest trees at most 5x Embree's build time), each measured on the real "
     "scenes of perf/RESULTS.md; the options below replace its fields (another --builder drops its knobs)",
     builder_group, "", "exact|fast|quality"},
    {"--builder", "B",
     "exact greedy: naive (O(N^3), at most 5000 triangles), heap, local (default) or parallel; approximate: ploc "
     "(Meister and Bittner 2018) or aac (Gu et al. 2013); divisive baselines: binned-sah (Wald 2007, 16 bins) or "
     "median",
     builder_group},
    {"--radius", "R",
     "ploc only: clusters searched on either side in Morton order (default 16; larger is slower and closer to the "
     "greedy tree, which N - 1 gives)",
     builder_group},
    {"--delta", "D",
     "aac only: subsets below D triangles are merged directly, down to D / 2 clusters (default 20; the paper's fast "
     "setting is 4)",
     builder_group},
    {"--epsilon", "E",
     "aac only: a subset of n keeps c n^(0.5 - E) clusters, 0 to 0.5 (default 0.1; the paper's fast setting is 0.2; "
     "smaller is slower and closer)",
     builder_group},
    {"--metric", "M", "agglomerative builders only: area (surface area of the union box, default) or volume",
     builder_group, "", "area|volume"},
    {"--hybrid", "S",
     "keep the tree's maximal subtrees of at most S triangles and rebuild the levels above them top-down by a full "
     "SAH sweep ('greedy + hybrid top')",
     stage_group},
    {"--hybrid-weight", "W",
     "--hybrid only: a kept cluster's weight in the top's SAH: unit (1, default), cost (its subtree's SAH cost) or "
     "elements (its triangle count)",
     stage_group, "", "unit|cost|elements"},
    {"--hybrid-binned", "", "--hybrid only: Wald's binned SAH (16 bins) instead of the full sweep", stage_group},
    {"--optimize", "R",
     "R rounds of reinsertion (Bittner et al. 2013): subtrees moved where the SAH cost falls, never where it rises "
     "('greedy + pass')",
     stage_group},
    {"--optimize-share", "F",
     "--optimize only: each round searches a new place for the subtrees of the share F (above 0, at most 1; default 1) "
     "of the nodes with the largest boxes, as madmann91/bvh v2 does",
     stage_group},
    {"--treelets", "R",
     "R bottom-up sweeps of treelet restructuring (Karras and Aila 2013): each node's treelet rebuilt as its cheapest "
     "tree, found exactly ('greedy + pass')",
     stage_group},
    {"--treelet-leaves", "K", "--treelets only: subtrees per treelet, 3 to 10 (default 7; work grows as 3^K)",
     stage_group},
    {"--leaves", "N",
     "the SAH leaf collapse of the final tree: subtrees of up to N triangles made one leaf where the SAH says so; "
     "build and time report it (the tree itself is unchanged), render traces it (default 1: one triangle per leaf; the "
     "image "
     "is the same)",
     stage_group},
}};

std::uint32_t count_option(const cli::Arguments& arguments, std::string_view option, std::uint32_t max) {
    const auto text = arguments.value(option);
    return text ? static_cast<std::uint32_t>(cli::positive_int(option, *text, static_cast<int>(max))) : 0;
}

} // namespace

std::span<const cli::OptionSpec> recipe_options() {
    static const std::string builders = bvh_builder_choices();
    static const std::array<cli::OptionSpec, 14> specs = [] {
        std::array<cli::OptionSpec, 14> table = recipe_specs;
        table[1].choices = builders;
        return table;
    }();
    return specs;
}

std::string_view recipe_option(RecipeField field) {
    switch (field) {
    case RecipeField::builder: return "--builder";
    case RecipeField::metric: return "--metric";
    case RecipeField::ploc_radius: return "--radius";
    case RecipeField::aac_delta: return "--delta";
    case RecipeField::aac_epsilon: return "--epsilon";
    case RecipeField::flann_checks: return "--checks";
    case RecipeField::hybrid_size: return "--hybrid S";
    case RecipeField::hybrid_weight: return "--hybrid-weight";
    case RecipeField::hybrid_binned: return "--hybrid-binned";
    case RecipeField::reinsertion_rounds: return "--optimize R";
    case RecipeField::reinsertion_share: return "--optimize-share";
    case RecipeField::treelet_rounds: return "--treelets R";
    case RecipeField::treelet_leaves: return "--treelet-leaves";
    case RecipeField::leaf_size: return "--leaves";
    }
    return "?";
}

BuilderKnobs parse_knobs(const cli::Arguments& arguments) {
    BuilderKnobs knobs;
    if (const auto radius = arguments.value("--radius"))
        knobs.ploc_radius = count_option(arguments, "--radius", max_ploc_radius);
    if (const auto delta = arguments.value("--delta")) {
        knobs.aac_delta = count_option(arguments, "--delta", max_aac_delta);
        if (*knobs.aac_delta < min_aac_delta)
            throw InputError("option --delta: '" + *delta + "' is too small: AAC needs at least " +
                             std::to_string(min_aac_delta));
    }
    if (const auto epsilon = arguments.value("--epsilon"))
        knobs.aac_epsilon = cli::number_in("--epsilon", *epsilon, 0.0, max_aac_epsilon);
    if (const auto checks = arguments.value("--checks"))
        knobs.flann_checks = *checks == "0" ? 0u : count_option(arguments, "--checks", max_flann_checks);
    return knobs;
}

BvhRecipe parse_recipe(const cli::Arguments& arguments) {
    BvhRecipe recipe;
    if (const auto preset = arguments.value("--preset"))
        recipe = preset_recipe(cli::naming_option("--preset", [&] { return parse_bvh_preset(*preset); }));
    if (const auto builder = arguments.value("--builder")) {
        const BuilderKind kind = parse_bvh_builder(*builder);
        if (kind != recipe.builder) recipe.knobs = {};
        recipe.builder = kind;
    }
    if (const auto metric = arguments.value("--metric")) recipe.metric = parse_box_metric(*metric);
    const BuilderKnobs knobs = parse_knobs(arguments);
    if (knobs.ploc_radius) recipe.knobs.ploc_radius = knobs.ploc_radius;
    if (knobs.aac_delta) recipe.knobs.aac_delta = knobs.aac_delta;
    if (knobs.aac_epsilon) recipe.knobs.aac_epsilon = knobs.aac_epsilon;
    if (knobs.flann_checks) recipe.knobs.flann_checks = knobs.flann_checks;
    if (arguments.value("--optimize"))
        recipe.reinsertion_rounds = count_option(arguments, "--optimize", max_pass_rounds);
    if (const auto share = arguments.value("--optimize-share"))
        recipe.reinsertion_share = cli::number_in("--optimize-share", *share, 0.0, 1.0);
    if (arguments.value("--treelets")) recipe.treelet_rounds = count_option(arguments, "--treelets", max_pass_rounds);
    if (const auto leaves = arguments.value("--treelet-leaves")) {
        recipe.treelet_leaves = count_option(arguments, "--treelet-leaves", max_treelet_leaves);
        if (*recipe.treelet_leaves < min_treelet_leaves)
            throw InputError("option --treelet-leaves: " + *leaves + " is below " + std::to_string(min_treelet_leaves));
    }
    if (arguments.value("--hybrid")) recipe.hybrid_size = count_option(arguments, "--hybrid", max_hybrid_size);
    if (const auto weight = arguments.value("--hybrid-weight")) {
        if (*weight == "elements") recipe.hybrid_weight = HybridTopWeight::elements;
        else if (*weight == "cost") recipe.hybrid_weight = HybridTopWeight::subtree_cost;
        else if (*weight == "unit") recipe.hybrid_weight = HybridTopWeight::unit;
        else throw InputError("option --hybrid-weight: '" + *weight + "' is not unit, cost or elements");
    }
    recipe.hybrid_binned = recipe.hybrid_binned || arguments.flag("--hybrid-binned");
    recipe.leaf_size = count_option(arguments, "--leaves", max_collapse_leaf_size);
    validate(recipe, 0, recipe_option);
    return recipe;
}

const char* hybrid_weight_name(HybridTopWeight weight) {
    return weight == HybridTopWeight::unit ? "unit" : weight == HybridTopWeight::elements ? "elements" : "cost";
}

std::string knobs_text(BuilderKind builder, const ApproximateKnobs& knobs) {
    if (builder == BuilderKind::ploc) return "r=" + std::to_string(knobs.ploc_radius);
    if (builder == BuilderKind::flann) return "c=" + std::to_string(knobs.flann_checks);
    if (builder != BuilderKind::aac) return "";
    char text[64];
    std::snprintf(text, sizeof text, "d=%u e=%g", static_cast<unsigned>(knobs.aac_delta), knobs.aac_epsilon);
    return text;
}

} // namespace agglo::app
