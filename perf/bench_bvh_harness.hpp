#pragma once
// agglo_bench_bvh's harness: the columns of its tables, and one scene measured (run_scene).

#include "bench_bvh_common.hpp"

#include <agglo/runtime/bvh_recipe.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace agglo_bench {

/// Rounds of reinsertion, then treelet sweeps (TreeletConfig's 7 leaves), of the "+ pass" columns.
inline constexpr std::uint32_t pass_rounds = 8, treelet_rounds = 3;

/// The kept cluster size of the "hybrid" columns (optimize/hybrid_top.hpp, its other defaults).
inline constexpr std::size_t hybrid_cluster_size = 8;

/// The builds of the table, in column order.
enum Column : int {
    binned_1t,
    binned_2t,
    heap,
    local,
    parallel_1t,
    parallel_2t,
    ploc_1t,
    ploc_2t,
    aac_hq_1t,
    aac_hq_2t,
    aac_fast_1t,
    aac_fast_2t,
    aac_d8_1t,
    aac_d8_2t,
    aac_d18_1t,
    aac_d18_2t,
    aac_d20_1t,
    aac_d20_2t,
    pass_1t, ///< the pass alone, over the locally-ordered tree
    pass_2t,
    hybrid_1t, ///< the hybrid top alone (S = 8), over the locally-ordered tree
    hybrid_2t,
    hybrid_pass_1t, ///< the pass alone, over the hybrid tree
    hybrid_pass_2t,
    fast_1t, ///< the presets (agglo::preset_recipe) but exact, which is the local column
    fast_2t,
    quality_1t,
    quality_2t,
    low_1t,
    low_2t,
    medium_1t,
    medium_2t,
    high_1t,
    high_2t,
    column_count
};
inline constexpr std::array<const char*, column_count> column_names{"binned-sah 1T",
                                                                    "binned-sah 2T",
                                                                    "heap",
                                                                    "local",
                                                                    "parallel 1T",
                                                                    "parallel 2T",
                                                                    "ploc r=16 1T",
                                                                    "ploc r=16 2T",
                                                                    "aac hq 1T",
                                                                    "aac hq 2T",
                                                                    "aac fast 1T",
                                                                    "aac fast 2T",
                                                                    "aac d=8 e=0.2 1T",
                                                                    "aac d=8 e=0.2 2T",
                                                                    "aac d=18 e=0.2 1T",
                                                                    "aac d=18 e=0.2 2T",
                                                                    "aac d=20 e=0.2 1T",
                                                                    "aac d=20 e=0.2 2T",
                                                                    "pass 8+t3 on local 1T",
                                                                    "pass 8+t3 on local 2T",
                                                                    "hybrid 8 on local 1T",
                                                                    "hybrid 8 on local 2T",
                                                                    "pass 8+t3 on hybrid 1T",
                                                                    "pass 8+t3 on hybrid 2T",
                                                                    "preset fast 1T",
                                                                    "preset fast 2T",
                                                                    "preset quality 1T",
                                                                    "preset quality 2T",
                                                                    "embree low 1T",
                                                                    "embree low 2T",
                                                                    "embree medium 1T",
                                                                    "embree medium 2T",
                                                                    "embree high 1T",
                                                                    "embree high 2T"};
inline constexpr std::array<const char*, column_count> column_keys{"binned_1t",
                                                                   "binned_2t",
                                                                   "heap",
                                                                   "local",
                                                                   "parallel_1t",
                                                                   "parallel_2t",
                                                                   "ploc_1t",
                                                                   "ploc_2t",
                                                                   "aac_hq_1t",
                                                                   "aac_hq_2t",
                                                                   "aac_fast_1t",
                                                                   "aac_fast_2t",
                                                                   "aac_d8_e0.2_1t",
                                                                   "aac_d8_e0.2_2t",
                                                                   "aac_d18_e0.2_1t",
                                                                   "aac_d18_e0.2_2t",
                                                                   "aac_d20_e0.2_1t",
                                                                   "aac_d20_e0.2_2t",
                                                                   "pass8t3_local_1t",
                                                                   "pass8t3_local_2t",
                                                                   "hybrid8_local_1t",
                                                                   "hybrid8_local_2t",
                                                                   "pass8t3_hybrid_1t",
                                                                   "pass8t3_hybrid_2t",
                                                                   "preset_fast_1t",
                                                                   "preset_fast_2t",
                                                                   "preset_quality_1t",
                                                                   "preset_quality_2t",
                                                                   "embree_low_1t",
                                                                   "embree_low_2t",
                                                                   "embree_medium_1t",
                                                                   "embree_medium_2t",
                                                                   "embree_high_1t",
                                                                   "embree_high_2t"};

/// The approximate columns (1T, then 2T) with their knobs: PLOC at its default radius, AAC at
/// the paper's HQ (delta 20, epsilon 0.1) and fast (4, 0.2) settings and at three between them
/// that the sweeps of perf/RESULTS.md single out (delta 8, 18 and 20 at epsilon 0.2).
struct ApproximateColumn {
    Column one_thread;
    BuilderKind builder;
    agglo::BuilderKnobs knobs;
};
inline const std::array<ApproximateColumn, 6> approximate_columns{{{ploc_1t, BuilderKind::ploc, {16, {}, {}, {}}},
                                                                   {aac_hq_1t, BuilderKind::aac, {{}, 20, 0.1, {}}},
                                                                   {aac_fast_1t, BuilderKind::aac, {{}, 4, 0.2, {}}},
                                                                   {aac_d8_1t, BuilderKind::aac, {{}, 8, 0.2, {}}},
                                                                   {aac_d18_1t, BuilderKind::aac, {{}, 18, 0.2, {}}},
                                                                   {aac_d20_1t, BuilderKind::aac, {{}, 20, 0.2, {}}}}};

/// The trees that are ray cast, in column order.
enum Traced : int {
    traced_agglo,
    traced_binned,
    traced_pass,
    traced_medium,
    traced_high,
    traced_hybrid,
    traced_hybrid_pass,
    traced_agglo_leaves,
    traced_medium_leaves,
    traced_fast,
    traced_quality,
    traced_spatial,
    traced_count
};
inline constexpr std::array<const char*, traced_count> traced_keys{"agglomerative",
                                                                   "binned_sah",
                                                                   "greedy_pass8t3",
                                                                   "embree_medium",
                                                                   "embree_high",
                                                                   "greedy_hybrid8",
                                                                   "greedy_hybrid8_pass8t3",
                                                                   "greedy_sah_leaves",
                                                                   "embree_medium_sah_leaves",
                                                                   "preset_fast",
                                                                   "preset_quality",
                                                                   "embree_high_spatial"};
/// The two trees whose leaves are also collapsed (render/leaf_collapse.hpp, default settings).
enum Collapsed : int { collapsed_greedy, collapsed_medium, collapsed_count };

struct SceneResult {
    std::string scene;
    std::size_t triangles = 0;
    double load_seconds = 0;
    std::array<double, column_count> build_ms{};    ///< medians; < 0: not run
    std::array<double, column_count> sah{};         ///< SAH cost of each column's first tree
    std::array<bool, column_count> deterministic{}; ///< same tree (hash) in every repetition
    std::array<int, column_count> threads_seen{};   ///< Embree: workers that made leaves
    std::size_t low_relabelled = 0;                 ///< Embree LOW leaves re-identified by box
    bool embree_1t_2t_same = true;                  ///< Embree trees equal at 1 and 2 threads
    bool high_equals_medium = true;
    std::array<double, traced_count> render_ms{};
    std::array<double, traced_count> nodes_per_ray{};
    std::array<double, traced_count> tests_per_ray{};
    std::array<double, collapsed_count> collapsed_sah{};   ///< collapse_leaves's cost
    std::array<std::size_t, collapsed_count> leaf_count{}; ///< leaves after the collapse
    std::array<double, collapsed_count> collapse_ms{};     ///< collapse_leaves alone, median of R
    std::array<double, 2> spatial_ms{};                    ///< Embree HIGH with spatial splits, 1T and 2T, median
    double spatial_sah = 0;                                ///< sah_cost over its references
    std::size_t spatial_references = 0;
    bool spatial_1t_2t_same = true; ///< same references and tree at 1 and 2 threads
    std::uint64_t rays = 0;
    std::uint64_t image_hash = 0;
};

/// Every measurement of one scene: builds interleaved over the repetitions, the checks (a
/// failure throws), the leaf collapse and the ray casts.
SceneResult run_scene(const std::string& spec, const Options& options);

} // namespace agglo_bench
