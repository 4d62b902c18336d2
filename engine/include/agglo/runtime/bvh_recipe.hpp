#pragma once
// One BVH recipe: the builder, its knobs and the stages after it (hybrid top, reinsertion,
// treelets, leaf collapse), checked in one place (validate) and run by one call (build_bvh).
// The `agglo` commands and agglo_bench_bvh compose their BVHs only through it.

#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/optimize/hybrid_top.hpp>
#include <agglo/optimize/reinsertion.hpp>
#include <agglo/optimize/treelet.hpp>
#include <agglo/render/leaf_collapse.hpp>
#include <agglo/runtime/build.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

namespace agglo {

/// Largest input the naive O(N^3) builder is run on: 5000 elements already take minutes.
inline constexpr std::size_t naive_element_limit = 5000;
/// The ranges of the recipe's numbers: far beyond any useful setting, and within 32 bits.
inline constexpr std::uint32_t max_ploc_radius = 1u << 30;
inline constexpr std::uint32_t min_aac_delta = 2;
inline constexpr std::uint32_t max_aac_delta = 1u << 30;
inline constexpr double max_aac_epsilon = 0.5;
inline constexpr std::uint32_t max_flann_checks = 1u << 30;
inline constexpr std::size_t max_hybrid_size = std::size_t(1) << 30;
inline constexpr std::uint32_t max_pass_rounds = 1u << 20;
inline constexpr std::uint32_t min_treelet_leaves = 3;
inline constexpr std::uint32_t max_treelet_leaves = 10;
inline constexpr std::uint32_t max_collapse_leaf_size = 1u << 20;

/// The approximate builders' knobs as a user sets them: each belongs to one builder (PLOC's
/// radius, AAC's delta and epsilon, FLANN's checks); an unset one takes ApproximateKnobs's default.
struct BuilderKnobs {
    std::optional<std::uint32_t> ploc_radius;  ///< ploc only: clusters searched on either side, >= 1
    std::optional<std::uint32_t> aac_delta;    ///< aac only: subsets below it merged directly, >= 2
    std::optional<double> aac_epsilon;         ///< aac only: exponent of the clusters kept, 0 to 0.5
    std::optional<std::uint32_t> flann_checks; ///< flann only: points examined per query; 0: exact

    /// The knobs with the defaults filled in.
    [[nodiscard]] ApproximateKnobs values() const;
};

/// A BVH recipe: what build_bvh runs, in this order. Every field has a default; the default
/// recipe is the exact greedy tree of the locally-ordered builder under surface area.
struct BvhRecipe {
    BuilderKind builder = BuilderKind::local;     ///< the builder: one that builds boxes (builds_boxes)
    std::optional<BoxMetric> metric;              ///< agglomerative builders only; unset: area
    BuilderKnobs knobs;                           ///< the approximate builder's knobs; unset: defaults
    std::size_t hybrid_size = 0;                  ///< then a hybrid top over clusters of at most this; 0: none
    std::optional<HybridTopWeight> hybrid_weight; ///< hybrid top only: a kept cluster's weight; unset: unit
    bool hybrid_binned = false;                   ///< hybrid top only: 16 bins instead of the full sweep
    std::uint32_t reinsertion_rounds = 0;         ///< then rounds of reinsertion; 0: none
    std::optional<double> reinsertion_share;      ///< reinsertion only: share of nodes searched, (0, 1]; unset: 1
    std::uint32_t treelet_rounds = 0;             ///< then sweeps of treelet restructuring; 0: none
    std::optional<std::uint32_t> treelet_leaves;  ///< treelets only: leaves per treelet, 3 to 10; unset: 7
    std::uint32_t leaf_size = 0;                  ///< then the SAH leaf collapse up to this many; 0: none

    /// The metric with its default filled in.
    [[nodiscard]] BoxMetric box_metric() const { return metric.value_or(BoxMetric::area); }
    /// Whether any stage follows the build (hybrid top, reinsertion or treelets).
    [[nodiscard]] bool has_stages() const { return hybrid_size > 0 || reinsertion_rounds > 0 || treelet_rounds > 0; }
};

/// The named recipes a renderer picks from; the recipes themselves are chosen by measurement
/// (perf/RESULTS.md, "BVH presets").
enum class BvhPreset {
    exact,   ///< the greedy tree of the locally-ordered builder: the default recipe
    fast,    ///< the fastest setting measured within 2% of the greedy tree's SAH cost
    quality, ///< the cheapest trees measured at no more than 5x Embree MEDIUM's build time
};

inline constexpr std::array<std::string_view, 3> bvh_preset_names{"exact", "fast", "quality"};

[[nodiscard]] inline std::string_view name_of(BvhPreset preset) {
    return bvh_preset_names[static_cast<std::size_t>(preset)];
}

/// InputError listing the names for anything else.
[[nodiscard]] inline BvhPreset parse_bvh_preset(std::string_view name) {
    return parse_choice<BvhPreset>("preset", name, bvh_preset_names);
}

/// The recipe a preset names: builder, knobs and stages; no leaf collapse.
[[nodiscard]] BvhRecipe preset_recipe(BvhPreset preset);

/// The fields of a recipe, as the errors of validate name them.
enum class RecipeField {
    builder,
    metric,
    ploc_radius,
    aac_delta,
    aac_epsilon,
    flann_checks,
    hybrid_size,
    hybrid_weight,
    hybrid_binned,
    reinsertion_rounds,
    reinsertion_share,
    treelet_rounds,
    treelet_leaves,
    leaf_size
};

/// How an error names a field: the default gives the field's own name ("ploc_radius"); a
/// command line gives its option ("--radius").
using FieldNames = std::string_view (*)(RecipeField);
[[nodiscard]] std::string_view field_name(RecipeField field);

/// Throws InputError, naming the field and the builder, for a knob set with a builder it does
/// not belong to ("ploc_radius is the search radius of builder ploc; the local builder has
/// none"), or a knob out of its range.
void validate_knobs(BuilderKind builder, const BuilderKnobs& knobs, FieldNames names = field_name);

/// Throws InputError when `builder` refuses `elements` (the naive builder above
/// naive_element_limit).
void check_element_count(BuilderKind builder, std::size_t elements, FieldNames names = field_name);

/// Throws InputError, naming the bad field, for a recipe that build_bvh would not run: a builder
/// that does not build boxes, a metric with a divisive builder, a knob of another builder
/// (validate_knobs), a number out of range, a setting of a stage that is not asked for, and, when
/// `elements` > 0, an input the builder refuses (check_element_count).
void validate(const BvhRecipe& recipe, std::size_t elements = 0, FieldNames names = field_name);

/// The time and SAH cost around one stage of a recipe; all 0 for a stage that did not run.
struct StageReport {
    double seconds = 0;     ///< the stage alone
    double cost_before = 0; ///< sah_cost before it (BvhRunOptions::costs)
    double cost_after = 0;  ///< and after it
};

/// What build_bvh and optimize_bvh report.
struct BvhResult {
    ClusterTree tree;        ///< the final tree (the leaf collapse does not change it)
    ClusterTree built;       ///< the builder's own tree, when BvhRunOptions::keep_built
    StageReport build;       ///< the builder (cost_before 0); 0 for optimize_bvh
    StageReport hybrid;      ///< the hybrid top
    StageReport reinsertion; ///< the reinsertion rounds
    StageReport treelets;    ///< the treelet sweeps
    StageReport collapse;    ///< the leaf collapse (cost_after: the collapsed cost)
    double sah_cost = 0;     ///< of the final tree, one element per leaf (BvhRunOptions::costs)
    BuildStats stats;        ///< the builder's work counters, when BvhRunOptions::count_work
    HybridTopStats hybrid_stats;
    ReinsertionStats reinsertion_stats;
    TreeletStats treelet_stats;
    LeafCollapse leaves; ///< the leaf collapse, when recipe.leaf_size > 0
};

/// What build_bvh measures besides the times.
struct BvhRunOptions {
    bool costs = true;       ///< the SAH cost around every stage (O(N) each, outside the stage times)
    bool keep_built = false; ///< a copy of the builder's tree before the stages (BvhResult::built)
    bool count_work = false; ///< the builder's work counters (BvhResult::stats)
    bool check = true;       ///< validate the builder's tree: InternalError if it is no cluster tree
};

/// Runs `recipe` over `boxes`: the builder (build_boxes), then the hybrid top, the reinsertion
/// rounds, the treelet sweeps and the leaf collapse, each timed alone. The tree is the one those
/// calls give one after another, bit for bit. Validates the recipe first (validate, names) and the
/// builder's tree after it (BvhRunOptions::check; strict heights unless the builder is approximate). Runs
/// in the caller's oneTBB arena, like the stages; starts no threads; reentrant.
[[nodiscard]] BvhResult build_bvh(const BvhRecipe& recipe, std::span<const Box> boxes,
                                  const BvhRunOptions& options = {}, FieldNames names = field_name);

/// The stages of `recipe` after its builder (hybrid top, reinsertion, treelets, leaf collapse)
/// over an existing `tree` of `boxes`; `result.build` stays 0 and the builder is not checked.
[[nodiscard]] BvhResult optimize_bvh(const BvhRecipe& recipe, const ClusterTree& tree, std::span<const Box> boxes,
                                     const BvhRunOptions& options = {});

} // namespace agglo
