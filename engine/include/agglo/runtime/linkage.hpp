#pragma once
// scipy.cluster.hierarchy.linkage for every method, chosen at run time: what the Python module
// and `agglo cluster` call.

#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/runtime/build.hpp>

#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

namespace agglo {

/// Which algorithm linkage() runs. Every choice is exact: where the greedy merge is unique
/// (no tied dissimilarities) all give SciPy's clusters, with heights equal to rounding.
enum class LinkageAlgorithm {
    /// The fastest exact one. For Ward, centroid and median: the k-d tree builders (the
    /// parallel locally-ordered builder for Ward, the heap builder for the others) where
    /// automatic_linkage() finds that they pay, else `vectors`, or `matrix` where few rows
    /// have many coordinates (Ward up to 10,000 rows, centroid and median up to 2000).
    /// For single linkage on points: Boruvka's tree over a k-d tree up to 2 coordinates (4 from
    /// 1000 points on, 6 from 2048, 8 from 4096, 9 from 8192, 12 from 65536, and from 4096 points
    /// on at any dimension where a 128-row sample's searches compare under 10% of the points),
    /// else Prim's on squared distances computed on the fly (both O(n) memory). Otherwise
    /// `matrix`. The k-d builders, `vectors`, Boruvka and Prim on squares break exact ties by
    /// agglo's orders, not SciPy's.
    automatic,
    /// SciPy's own algorithms (Prim, nearest-neighbour chains, the generic algorithm) on the
    /// condensed matrix, with SciPy's arithmetic and ties: its rows bit for bit. O(n^2) memory.
    matrix,
    /// One of the point builders of cluster_points (`LinkageOptions::point_builder`): Ward,
    /// centroid and median only.
    points,
    /// CentroidLinkageBuilder: Ward, centroid and median from the clusters' centroids, any
    /// dimension, O(n D) memory, agglo's ties.
    vectors,
};

/// How linkage() runs; every field has the default the Python module and the CLI use.
struct LinkageOptions {
    LinkageAlgorithm algorithm = LinkageAlgorithm::automatic; ///< which algorithm (above)
    BuilderKind point_builder = BuilderKind::local;           ///< for LinkageAlgorithm::points only
};

/// The sample the automatic choice weighs the k-d tree by: the heap builder's distance
/// evaluations per best-match query on a stride sample of 128 rows, as a fraction of the sample
/// (0 where the policy refuses a coordinate), and the fraction below which the k-d tree is
/// taken at this many rows (the measured crossover).
struct KdSample {
    double fraction = 0;  ///< evaluations per query / 128
    double crossover = 0; ///< the k-d tree where fraction < crossover
};

/// What LinkageAlgorithm::automatic runs for Ward, centroid or median linkage of `points`
/// (never `automatic`): the k-d builders up to 2 coordinates; from 3 to 16, from 256 rows on,
/// where a sample's k-d searches prune well enough for this many rows; otherwise the centroid
/// scans, or the matrix where it beats them (few rows in many coordinates). Where it ran the
/// sample it stores it in `*sample` (when not null), and leaves `*sample` alone otherwise.
/// The cost model and its measurements: DESIGN.md, "The automatic linkage builder".
/// Deterministic: the same points, the same choice. InputError for another method or for
/// points linkage() refuses.
[[nodiscard]] LinkageOptions automatic_linkage(Linkage method, const PointTable& points, KdSample* sample = nullptr);
[[nodiscard]] LinkageOptions automatic_linkage(Linkage method, PointRows<double> points, KdSample* sample = nullptr);
[[nodiscard]] LinkageOptions automatic_linkage(Linkage method, PointRows<float> points, KdSample* sample = nullptr);

/// Parses "auto", "matrix", "vector" or a point builder's name (naive, heap, local, parallel,
/// flann) into options; InputError listing the names otherwise.
[[nodiscard]] LinkageOptions parse_linkage_builder(std::string_view name);
/// The name parse_linkage_builder reads back into `options`: "auto", "matrix", "vector" or the
/// point builder's name.
[[nodiscard]] std::string_view name_of(const LinkageOptions& options);

/// The linkage matrix of the rows of `points` (Euclidean distances), as
/// scipy.cluster.hierarchy.linkage(points, method) returns it: N-1 rows (id1 < id2, height,
/// size), ids below N observations, N+i the cluster of row i. Runs in the caller's task arena.
/// InputError for fewer than 2 rows, a non-finite coordinate, a table that is not rows x
/// dimension, distances that overflow, or an algorithm that does not fit the method.
[[nodiscard]] std::vector<LinkageRow> linkage(Linkage method, const PointTable& points,
                                              const LinkageOptions& options = {});
/// The same from rows in a caller's buffer (a NumPy array), read in place: float rows give the
/// tree of their values widened to double, as SciPy widens them, without a double copy where
/// the algorithm only reads the points (the matrix builders, Prim, Boruvka); the k-d and
/// centroid builders keep double rows of their own, as they do for double input.
[[nodiscard]] std::vector<LinkageRow> linkage(Linkage method, PointRows<double> points,
                                              const LinkageOptions& options = {});
[[nodiscard]] std::vector<LinkageRow> linkage(Linkage method, PointRows<float> points,
                                              const LinkageOptions& options = {});

/// Single linkage as scikit-learn's AgglomerativeClustering builds it without a connectivity
/// graph: Prim's walk from observation 0 (MatrixMstBuilder::walk), its edges stably sorted by
/// length, each row's first id the cluster of the walk's earlier observation (so id1 may be
/// the larger), heights and sizes as linkage()'s. Under Euclidean distances of `points`
/// (checked as linkage() checks them), or from a condensed matrix.
[[nodiscard]] std::vector<LinkageRow> single_linkage_walk(const PointTable& points);
[[nodiscard]] std::vector<LinkageRow> single_linkage_walk(PointRows<double> points);
[[nodiscard]] std::vector<LinkageRow> single_linkage_walk(PointRows<float> points);
[[nodiscard]] std::vector<LinkageRow> single_linkage_walk(CondensedView distances);

/// The same from a condensed dissimilarity matrix (pdist's layout; validate_condensed runs
/// first), always on the matrix builders, which only read it.
[[nodiscard]] std::vector<LinkageRow> linkage(Linkage method, CondensedView distances);

/// Frees the memory that the matrix methods keep between calls (the largest matrix released,
/// up to a quarter of the machine's memory, its pages lazily freed: the kernel takes them back
/// under memory pressure) and returns its size in bytes; 0 where none is kept. Later calls
/// then start from fresh pages again (DESIGN.md, "The matrix in a square or in a triangle").
std::size_t release_kept_memory();

} // namespace agglo
