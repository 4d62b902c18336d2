#pragma once
// The one place that maps run-time choices (builder, metric, linkage, dimension) onto the
// compile-time builder and policy templates; used by the apps and the benchmarks.

#include <agglo/config.hpp>
#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/point_table.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace agglo {

/// Names as a message lists them: "a, b or c".
[[nodiscard]] std::string choice_list(std::span<const std::string_view> names);

/// The enumerator named `name` among `names` (indexed by enumerator value); InputError naming the
/// kind of choice (`what`), the bad name and the valid ones for anything else.
template <class Enum>
[[nodiscard]] Enum parse_choice(std::string_view what, std::string_view name, std::span<const std::string_view> names) {
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == name) return static_cast<Enum>(i);
    throw InputError("unknown " + std::string(what) + " '" + std::string(name) + "' (expected " + choice_list(names) +
                     ")");
}

/// Which builder runs. Agglomerative and exact (the greedy tree, the same from each):
/// NaiveBuilder (O(N^3) oracle), HeapBuilder (Walter et al. Sec. 3.2), LocallyOrderedBuilder
/// (Sec. 3.3, reducible dissimilarities only) and ParallelLocallyOrderedBuilder (the same, in
/// the caller's oneTBB task arena). Agglomerative and approximate, in the caller's arena too:
/// PlocBuilder (Meister and Bittner 2018, knob ApproximateKnobs::ploc_radius) and AacBuilder (Gu
/// et al. 2013, knobs ApproximateKnobs::aac_delta and aac_epsilon) over boxes, FlannChainBuilder
/// (FLANN's k-means tree, knob ApproximateKnobs::flann_checks) over points, sequential. Divisive
/// baselines, over boxes only and heuristic: BinnedSahBuilder (Wald 2007) and
/// MedianSplitBuilder (object median), both in the caller's arena too.
enum class BuilderKind { naive, heap, local, parallel, ploc, aac, flann, binned_sah, median };

/// Every builder this copy of agglo holds, agglomerative first: the order the apps list and run
/// them in. FLANN's is there only when the engine was built with FLANN (AGGLO_HAS_FLANN).
inline constexpr auto all_builders = std::to_array<BuilderKind>({
    BuilderKind::naive, BuilderKind::heap, BuilderKind::local, BuilderKind::parallel, BuilderKind::ploc,
        BuilderKind::aac,
#if AGGLO_HAS_FLANN
        BuilderKind::flann,
#endif
        BuilderKind::binned_sah, BuilderKind::median
});

/// True for the divisive (top-down, heuristic) builders, which ignore the box metric and
/// cannot cluster points.
[[nodiscard]] constexpr bool is_divisive(BuilderKind kind) {
    return kind == BuilderKind::binned_sah || kind == BuilderKind::median;
}

/// True for the agglomerative builders that approximate the greedy tree, each under its knobs.
[[nodiscard]] constexpr bool is_approximate(BuilderKind kind) {
    return kind == BuilderKind::ploc || kind == BuilderKind::aac || kind == BuilderKind::flann;
}

/// True for the builders that give the exact greedy tree.
[[nodiscard]] constexpr bool is_exact(BuilderKind kind) { return !is_divisive(kind) && !is_approximate(kind); }

/// True for the builders that cluster points (cluster_points): the exact agglomerative ones and
/// FLANN's; the others build BVHs over boxes only.
[[nodiscard]] constexpr bool clusters_points(BuilderKind kind) { return is_exact(kind) || kind == BuilderKind::flann; }

/// True for the builders that build BVHs over boxes (build_boxes): all but FLANN's.
[[nodiscard]] constexpr bool builds_boxes(BuilderKind kind) { return kind != BuilderKind::flann; }

/// The knobs of the approximate builders; the exact and divisive builders ignore them.
struct ApproximateKnobs {
    std::uint32_t ploc_radius = 16;  ///< PlocBuilderConfig::radius: clusters searched on either side; >= 1
    std::uint32_t aac_delta = 20;    ///< AacBuilderConfig::delta: size below which subsets are merged directly; >= 2
    double aac_epsilon = 0.1;        ///< AacBuilderConfig::epsilon: exponent of the clusters kept, 0 to 0.5
    std::uint32_t flann_checks = 32; ///< FlannChainBuilderConfig::checks: points examined per query; 0: exact
};

/// The BVH dissimilarity over boxes: SurfaceArea<float> or Volume<float> of the union box.
enum class BoxMetric { area, volume };

/// The linkage methods of scipy.cluster.hierarchy.linkage. Ward, centroid and median have
/// point policies (Ward<P>, reducible; Centroid<P> and Median<P>, not reducible: naive or heap
/// only) that cluster_points runs; every method runs on the matrix builders through linkage()
/// (runtime/linkage.hpp).
enum class Linkage { ward, centroid, single, complete, average, weighted, median };

/// True for the linkages with a point policy (Ward, centroid, median): cluster_points runs them.
[[nodiscard]] constexpr bool has_point_policy(Linkage linkage) {
    return linkage == Linkage::ward || linkage == Linkage::centroid || linkage == Linkage::median;
}

/// Most point dimensions cluster_points accepts (each dimension is its own instantiation).
inline constexpr std::size_t max_point_dimension = 16;

/// Parse the names the apps accept ("naive", "heap", "local", "parallel"; "area", "volume"; "ward",
/// "centroid", "single", "complete", "average", "weighted", "median"); anything else is an InputError listing the valid
/// names. parse_builder names the builders that cluster points (the exact agglomerative ones and "flann": what `agglo
/// cluster` runs); parse_bvh_builder those that build BVHs, the exact ones, "ploc", "aac" and the divisive "binned-sah"
/// and "median" (what `agglo build` and `render` run); parse_any_builder all of them
/// (`agglo time`, which runs each on the scenes it fits).
[[nodiscard]] BuilderKind parse_builder(std::string_view name);
[[nodiscard]] BuilderKind parse_bvh_builder(std::string_view name);
[[nodiscard]] BuilderKind parse_any_builder(std::string_view name);
[[nodiscard]] BoxMetric parse_box_metric(std::string_view name);
[[nodiscard]] Linkage parse_linkage(std::string_view name);

/// The names of the builders, joined by `separator`, as parse_* read them from one table: for
/// usage texts.
enum class BuilderNames { all, points, boxes };
[[nodiscard]] std::string builder_names(std::string_view separator, BuilderNames which = BuilderNames::all);

/// The names parse_* accept, for messages and JSON output.
[[nodiscard]] std::string_view name_of(BuilderKind kind);
[[nodiscard]] std::string_view name_of(BoxMetric metric);
[[nodiscard]] std::string_view name_of(Linkage linkage);

/// Builds the greedy cluster tree of `boxes` under `metric` with the chosen builder, adding
/// work counters to `stats` when it is not null. Every exact builder (is_exact) gives the same
/// tree; PLOC and AAC approximations under `knobs`; a divisive one (is_divisive) builds its own heuristic tree, ignores
/// `metric`, and sets each internal node's height to the surface area of its box. Throws InputError for empty or
/// invalid boxes (the message names the element), and for FLANN's builder (points only).
[[nodiscard]] ClusterTree build_boxes(BuilderKind builder, BoxMetric metric, std::span<const Box> boxes,
                                      BuildStats* stats = nullptr, const ApproximateKnobs& knobs = {});

/// Clusters the rows of `points` as std::array<double, D> points, D = points.dimension chosen
/// at run time among 1..max_point_dimension. Throws InputError for a dimension outside that
/// range, a table whose size is not rows x dimension, no rows, a divisive builder (they build
/// BVHs over boxes), a linkage without a point policy (linkage() runs those), for centroid and median linkage with the
/// locally-ordered or FLANN builders (centroid linkage is not reducible, so only naive and heap are exact for it), and
/// for PLOC and AAC (boxes only). FLANN's builder approximates under knobs.flann_checks.
[[nodiscard]] ClusterTree cluster_points(BuilderKind builder, Linkage linkage, const PointTable& points,
                                         BuildStats* stats = nullptr, const ApproximateKnobs& knobs = {});
/// The same from rows in a caller's buffer, read in place (float rows as their double values).
[[nodiscard]] ClusterTree cluster_points(BuilderKind builder, Linkage linkage, PointRows<double> points,
                                         BuildStats* stats = nullptr, const ApproximateKnobs& knobs = {});
[[nodiscard]] ClusterTree cluster_points(BuilderKind builder, Linkage linkage, PointRows<float> points,
                                         BuildStats* stats = nullptr, const ApproximateKnobs& knobs = {});

/// The SciPy linkage matrix (scipy.cluster.hierarchy.linkage) of a tree from cluster_points:
/// to_linkage with each height mapped by the linkage's linkage_height, so Ward heights are
/// sqrt(2 * increase of the sum of squares) and centroid heights the distance between centroids.
[[nodiscard]] std::vector<LinkageRow> scipy_linkage(Linkage linkage, const ClusterTree& tree);

} // namespace agglo
