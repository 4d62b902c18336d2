#include <agglo/runtime/linkage.hpp>

#include <agglo/core/error.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/median.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/linkage/boruvka_mst.hpp>
#include <agglo/linkage/centroid_linkage.hpp>
#include <agglo/linkage/matrix_generic.hpp>
#include <agglo/linkage/matrix_mst.hpp>
#include <agglo/linkage/matrix_nn_chain.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <numeric>
#include <string>
#include <type_traits>
#include <utility>

#ifndef AGGLO_PARALLEL_STD_THREADS
#include <tbb/task_arena.h>
#endif

namespace agglo {

namespace {

/// The matrix builder SciPy runs for `method`: Prim for single, chains for the reducible
/// updates, the generic algorithm for centroid and median. `input` is a CondensedView, or rows
/// of points whose Euclidean distances the builders compute themselves (no condensed copy).
template <class Input>
ClusterTree build_matrix(Linkage method, const Input& input) {
    constexpr bool points = RowsOfPoints<Input>;
    const auto chain = [&](auto update) {
        if constexpr (points) return MatrixNnChainBuilder::build_euclidean(input, update);
        else return MatrixNnChainBuilder::build(input, update);
    };
    const auto generic = [&](auto update) {
        if constexpr (points) return MatrixGenericBuilder::build_euclidean(input, update);
        else return MatrixGenericBuilder::build(input, update);
    };
    switch (method) {
    case Linkage::single:
        if constexpr (points) return MatrixMstBuilder::build_euclidean(input);
        else return MatrixMstBuilder::build(input);
    case Linkage::complete: return chain(lance_williams::Complete{});
    case Linkage::average: return chain(lance_williams::Average{});
    case Linkage::weighted: return chain(lance_williams::Weighted{});
    case Linkage::ward: return chain(lance_williams::Ward{});
    case Linkage::centroid: return generic(lance_williams::Centroid{});
    case Linkage::median: return generic(lance_williams::Median{});
    }
    throw InternalError("linkage: unknown method");
}

/// CentroidLinkageBuilder for a method with a point policy.
template <class T>
ClusterTree build_vectors(Linkage method, PointRows<T> points) {
    switch (method) {
    case Linkage::ward: return CentroidLinkageBuilder::build<Ward>(points);
    case Linkage::centroid: return CentroidLinkageBuilder::build<Centroid>(points);
    case Linkage::median: return CentroidLinkageBuilder::build<Median>(points);
    default:
        throw InputError(std::string(name_of(method)) +
                         " linkage has no vector builder (it needs the distance matrix): use the matrix builders");
    }
}

/// Throws unless every height is finite (a distance overflowed on the way).
void check_heights(const std::vector<LinkageRow>& rows, Linkage method) {
    for (const LinkageRow& row : rows)
        if (!std::isfinite(row.height))
            throw InputError(std::string(name_of(method)) +
                             " linkage: a distance between observations overflows (coordinates too large)");
}

template <class T>
void check_table(PointRows<T> points) {
    check_shape(points);
    if (points.rows() < 2) throw InputError("at least 2 observations are needed, got " + std::to_string(points.rows()));
    for (std::size_t k = 0; k < points.values.size(); ++k)
        check_finite(double(points.values[k]), k / points.dimension,
                     [&] { return "coordinate " + std::to_string(k % points.dimension); });
}

/// More than one thread in the arena this runs in: the parallel builder pays for its phases.
bool parallel_arena() {
#ifdef AGGLO_PARALLEL_STD_THREADS
    return true;
#else
    return tbb::this_task_arena::max_concurrency() > 1;
#endif
}

/// Distance evaluations per best-match query of the heap builder on a stride sample of
/// `sample` rows, as a fraction of the sample: near 0 where the k-d tree prunes well, near 1
/// where each query scans every cluster. Counts, not times: the same points give the same
/// fraction on every machine and thread count.
template <class T>
double kd_search_fraction(Linkage method, PointRows<T> points, std::size_t sample) {
    const std::size_t n = points.rows(), dim = points.dimension;
    PointTable rows{dim, {}};
    rows.values.reserve(sample * dim);
    for (std::size_t k = 0; k < sample; ++k) {
        const T* row = points.row(k * n / sample);
        rows.values.insert(rows.values.end(), row, row + dim);
    }
    BuildStats stats;
    try {
        (void)cluster_points(BuilderKind::heap, method, rows, &stats);
    } catch (const InputError&) {
        return 0; // a coordinate the policy refuses: the k-d build then names it by its own row
    }
    return double(stats.distance_evaluations) / double(std::max<std::uint64_t>(1, stats.best_match_queries)) /
           double(sample);
}

/// Rows of the sample the automatic choice runs the k-d heap builder on.
constexpr std::size_t kd_sample_rows = 128;

/// A threshold measured at a few sizes: `value` at `rows` rows.
struct ByRows {
    double rows, value;
};
/// The threshold at n rows: linear in n between the sizes measured, the nearest one's outside
/// them. Plain arithmetic, so the same on every machine.
template <std::size_t Sizes>
double at_rows(const ByRows (&measured)[Sizes], std::size_t rows) {
    const double n = double(rows);
    if (n <= measured[0].rows) return measured[0].value;
    for (std::size_t i = 1; i < Sizes; ++i)
        if (n <= measured[i].rows) {
            const ByRows &low = measured[i - 1], &high = measured[i];
            return low.value + (n - low.rows) / (high.rows - low.rows) * (high.value - low.value);
        }
    return measured[Sizes - 1].value;
}

/// The sample's search fraction at which the k-d builders and the centroid scans took the same
/// time on standard normal data at 2 threads, by rows (DESIGN.md, "The automatic linkage
/// builder"): the mean of two runs' crossovers up to 20,000 rows (Ward
/// from 2000 rows on: the parallel builder's chain rounds), one run beyond.
double kd_crossover(Linkage method, std::size_t rows) {
    constexpr ByRows ward[] = {{256, 0.17},   {500, 0.235},  {1000, 0.345},  {2000, 0.475},  {4000, 0.525},
                               {8192, 0.555}, {20000, 0.57}, {50000, 0.578}, {100000, 0.578}};
    constexpr ByRows centroid[] = {{256, 0.14},  {500, 0.165},  {1000, 0.21},   {2000, 0.30},  {4000, 0.41},
                                   {8192, 0.44}, {20000, 0.48}, {50000, 0.565}, {100000, 0.58}};
    return method == Linkage::ward ? at_rows(ward, rows) : at_rows(centroid, rows);
}

/// Whether the k-d builders beat the centroid scans on these points (DESIGN.md, "The
/// automatic linkage builder"): always up to 2 coordinates, never above max_point_dimension,
/// nor in more than 2 below 256 rows (where the sample would be most of the build); in between
/// by the search fraction of a 128-row sample against kd_crossover.
template <class T>
bool kd_tree_pays(Linkage method, PointRows<T> points, KdSample* sample) {
    if (points.dimension <= 2) return true;
    if (points.dimension > max_point_dimension || points.rows() < 2 * kd_sample_rows) return false;
    const KdSample taken{kd_search_fraction(method, points, kd_sample_rows), kd_crossover(method, points.rows())};
    if (sample) *sample = taken;
    return taken.fraction < taken.crossover;
}

/// Whether the centroid scans beat the matrix builders (DESIGN.md, "The automatic linkage
/// builder"). The scans cost about n^2 D (Ward's chains 2 to 3 times that), the
/// matrix n^2 D / 2 to fill and then n^2 reads, fast while the square stays in cache: so the
/// matrix wins from a number of coordinates that rises with n, and never from a few thousand
/// rows on (centroid and median from 1500 and 2000, Ward from 10,000). The thresholds are where
/// the matrix was 10% faster on standard normal data, so that it is not taken, at n^2 memory,
/// for less.
template <class T>
bool vectors_pay(Linkage method, PointRows<T> points) {
    constexpr ByRows ward[] = {{500, 14},  {1000, 11}, {1500, 11}, {2000, 16},  {2500, 24},
                               {3000, 40}, {4000, 60}, {5000, 80}, {7000, 100}, {10000, 128}};
    constexpr ByRows centroid[] = {{500, 24}, {1000, 20}, {1500, 28}};
    constexpr ByRows median[] = {{500, 22}, {1000, 14}, {1500, 20}, {2000, 28}};
    const auto scans_win = [&](const auto& measured) {
        return double(points.rows()) > measured[std::size(measured) - 1].rows ||
               double(points.dimension) < at_rows(measured, points.rows());
    };
    switch (method) {
    case Linkage::ward: return scans_win(ward);
    case Linkage::median: return scans_win(median);
    default: return scans_win(centroid);
    }
}

/// Whether Boruvka's k-d searches beat Prim's n^2 distances: the searches grow quickly with the
/// data's intrinsic dimension, Prim with n. Up to a few coordinates by n alone; beyond, from 4096
/// rows on, where a sample's nearest-neighbour searches compare fewer than 10% of the points
/// (data near few dimensions). Measured in DESIGN.md, "The automatic linkage builder".
template <class T>
bool boruvka_pays(PointRows<T> points) {
    // From `points` rows on, Boruvka is faster up to `dimension` coordinates on standard normal data.
    struct Reach {
        std::size_t points, dimension;
    };
    constexpr Reach reach[] = {{0, 2}, {1000, 4}, {2048, 6}, {4096, 8}, {8192, 9}, {65536, 12}};
    std::size_t most = 0;
    for (const Reach& r : reach)
        if (points.rows() >= r.points) most = r.dimension;
    if (points.dimension <= most) return true;
    constexpr double share = 0.10;
    return points.rows() >= 4096 && BoruvkaMstBuilder::search_share(points, 128, share) < share;
}

/// automatic_linkage() on checked points.
template <class T>
LinkageOptions choose_point_algorithm(Linkage method, PointRows<T> points, KdSample* sample = nullptr) {
    if (kd_tree_pays(method, points, sample))
        return {LinkageAlgorithm::points, method != Linkage::ward ? BuilderKind::heap
                                          : parallel_arena()      ? BuilderKind::parallel
                                                                  : BuilderKind::local};
    return {vectors_pay(method, points) ? LinkageAlgorithm::vectors : LinkageAlgorithm::matrix};
}

/// Rows of Prim's walk edges in scikit-learn's labelling: stably sorted by length, each edge
/// joining the clusters of its two ends, the earlier end's first.
std::vector<LinkageRow> walk_rows(std::size_t n, std::vector<detail::MatrixMerge> edges) {
    std::stable_sort(edges.begin(), edges.end(),
                     [](const detail::MatrixMerge& a, const detail::MatrixMerge& b) { return a.height < b.height; });
    std::vector<std::uint32_t> parent(2 * n - 1), size(2 * n - 1, 1);
    std::iota(parent.begin(), parent.end(), 0u);
    const auto find = [&](std::uint32_t v) {
        std::uint32_t root = v;
        while (parent[root] != root) root = parent[root];
        while (parent[v] != root) v = std::exchange(parent[v], root);
        return root;
    };
    std::vector<LinkageRow> rows;
    rows.reserve(edges.size());
    for (std::size_t k = 0; k < edges.size(); ++k) {
        const std::uint32_t a = find(edges[k].x), b = find(edges[k].y), node = std::uint32_t(n + k);
        size[node] = size[a] + size[b];
        parent[a] = parent[b] = node;
        rows.push_back({a, b, edges[k].height, size[node]});
    }
    check_heights(rows, Linkage::single);
    return rows;
}

template <class T>
std::vector<LinkageRow> walk_of(PointRows<T> points) {
    check_table(points);
    return walk_rows(points.rows(), MatrixMstBuilder::walk_euclidean(points));
}

template <class T>
LinkageOptions automatic_of(Linkage method, PointRows<T> points, KdSample* sample) {
    if (!has_point_policy(method))
        throw InputError(std::string(name_of(method)) + " linkage has no point policy: the automatic choice is " +
                         (method == Linkage::single ? "Boruvka or Prim" : "the matrix"));
    check_table(points);
    return choose_point_algorithm(method, points, sample);
}

template <class T>
std::vector<LinkageRow> linkage_of(Linkage method, PointRows<T> points, const LinkageOptions& options) {
    check_table(points);
    LinkageOptions chosen = options;
    if (chosen.algorithm == LinkageAlgorithm::automatic) {
        if (has_point_policy(method)) {
            chosen = choose_point_algorithm(method, points);
        } else if (method == Linkage::single) {
            const std::vector<LinkageRow> rows =
                node_order_linkage(boruvka_pays(points) ? BoruvkaMstBuilder::build(points)
                                                        : MatrixMstBuilder::build_squared_euclidean(points));
            check_heights(rows, method);
            return rows;
        } else {
            chosen.algorithm = LinkageAlgorithm::matrix;
        }
    }
    if (chosen.algorithm == LinkageAlgorithm::vectors) return scipy_linkage(method, build_vectors(method, points));
    if (chosen.algorithm == LinkageAlgorithm::points) {
        if (!has_point_policy(method))
            throw InputError(std::string(name_of(method)) + " linkage has no point builder: use the matrix builders");
        return scipy_linkage(method, cluster_points(chosen.point_builder, method, points));
    }
    const std::vector<LinkageRow> rows = node_order_linkage(build_matrix(method, points));
    check_heights(rows, method);
    return rows;
}

} // namespace

std::vector<LinkageRow> single_linkage_walk(const PointTable& points) { return walk_of(rows_of(points)); }
std::vector<LinkageRow> single_linkage_walk(PointRows<double> points) { return walk_of(points); }
std::vector<LinkageRow> single_linkage_walk(PointRows<float> points) { return walk_of(points); }

LinkageOptions automatic_linkage(Linkage method, const PointTable& points, KdSample* sample) {
    return automatic_of(method, rows_of(points), sample);
}
LinkageOptions automatic_linkage(Linkage method, PointRows<double> points, KdSample* sample) {
    return automatic_of(method, points, sample);
}
LinkageOptions automatic_linkage(Linkage method, PointRows<float> points, KdSample* sample) {
    return automatic_of(method, points, sample);
}

std::vector<LinkageRow> linkage(Linkage method, const PointTable& points, const LinkageOptions& options) {
    return linkage_of(method, rows_of(points), options);
}
std::vector<LinkageRow> linkage(Linkage method, PointRows<double> points, const LinkageOptions& options) {
    return linkage_of(method, points, options);
}
std::vector<LinkageRow> linkage(Linkage method, PointRows<float> points, const LinkageOptions& options) {
    return linkage_of(method, points, options);
}

std::vector<LinkageRow> single_linkage_walk(CondensedView distances) {
    validate_condensed(distances.values, distances.observations);
    if (distances.observations < 2)
        throw InputError("at least 2 observations are needed, got " + std::to_string(distances.observations));
    return walk_rows(distances.observations, MatrixMstBuilder::walk(distances));
}

LinkageOptions parse_linkage_builder(std::string_view name) {
    if (name == "auto") return {LinkageAlgorithm::automatic};
    if (name == "matrix") return {LinkageAlgorithm::matrix};
    if (name == "vector") return {LinkageAlgorithm::vectors};
    try {
        return {LinkageAlgorithm::points, parse_builder(name)};
    } catch (const InputError&) {
        // A builder's own name keeps parse_builder's message: a box builder names the command
        // that takes it, flann says when the engine was built without FLANN.
        if (name == name_of(BuilderKind::flann)) throw;
        for (const BuilderKind kind : all_builders)
            if (name == name_of(kind)) throw;
        throw InputError(
            "unknown linkage builder '" + std::string(name) +
            "' (expected auto, matrix, vector or a point builder: " + builder_names(", ", BuilderNames::points) + ")");
    }
}

std::string_view name_of(const LinkageOptions& options) {
    switch (options.algorithm) {
    case LinkageAlgorithm::automatic: return "auto";
    case LinkageAlgorithm::matrix: return "matrix";
    case LinkageAlgorithm::vectors: return "vector";
    case LinkageAlgorithm::points: return name_of(options.point_builder);
    }
    return "auto";
}

std::vector<LinkageRow> linkage(Linkage method, CondensedView distances) {
    validate_condensed(distances.values, distances.observations);
    if (distances.observations < 2)
        throw InputError("at least 2 observations are needed, got " + std::to_string(distances.observations));
    return node_order_linkage(build_matrix(method, distances));
}

std::size_t release_kept_memory() { return detail::MatrixBuffer::release_kept(); }

} // namespace agglo
