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

/// Whether the k-d builders beat the centroid scans on these points (DESIGN.md, "The
/// automatic linkage builder"): always up to 6 coordinates, never above max_point_dimension;
/// in between by the search fraction of a 128-row sample against the one of standard normal
/// data at the measured crossover (7.5 coordinates below 8192 points, 9.5 from there on), or,
/// below 256 rows, up to 7 coordinates.
template <class T>
bool kd_tree_pays(Linkage method, PointRows<T> points) {
    constexpr std::size_t sample = 128;
    if (points.dimension <= 6) return true;
    if (points.dimension > max_point_dimension) return false;
    if (points.rows() < 2 * sample) return points.dimension <= 7;
    const bool large = points.rows() >= 8192;
    const double crossover = method == Linkage::ward ? (large ? 0.567 : 0.505) : (large ? 0.60 : 0.53);
    return kd_search_fraction(method, points, sample) < crossover;
}

/// Whether the centroid builder beats the matrix ones above max_point_dimension. For centroid
/// and median always: one scan per merge. Ward's chains scan 2 to 3 times per merge, n D each,
/// which outgrows the matrix's one n^2 D / 2 fill and n^2 reads from about 48 coordinates on,
/// while the matrix is a square (its default limit, not this machine's memory, so that the
/// choice is the same everywhere). The crossover is measured in perf/RESULTS.md, "Linkage
/// above 16 coordinates".
template <class T>
bool vectors_pay(Linkage method, PointRows<T> points) {
    const std::size_t n = points.rows();
    return method != Linkage::ward || points.dimension <= 48 ||
           n * n * sizeof(double) > MatrixBuilderConfig{}.square_limit_bytes;
}

/// Whether Boruvka's k-d searches beat Prim's n^2 distances: the searches grow quickly with the
/// data's intrinsic dimension, Prim with n. Up to a few coordinates by n alone; beyond, from 4096
/// rows on, where a sample's nearest-neighbour searches compare fewer than 5% of the points
/// (data near few dimensions). Measured in perf/RESULTS.md, "Single linkage: Boruvka against Prim".
template <class T>
bool boruvka_pays(PointRows<T> points) {
    // From `points` rows on, Boruvka is faster up to `dimension` coordinates on standard normal data.
    struct Reach {
        std::size_t points, dimension;
    };
    constexpr Reach reach[] = {{0, 2}, {1000, 4}, {4096, 5}, {8192, 7}, {65536, 12}};
    std::size_t most = 0;
    for (const Reach& r : reach)
        if (points.rows() >= r.points) most = r.dimension;
    if (points.dimension <= most) return true;
    constexpr double share = 0.05;
    return points.rows() >= 4096 && BoruvkaMstBuilder::search_share(points, 128, share) < share;
}

/// automatic_linkage() on checked points.
template <class T>
LinkageOptions choose_point_algorithm(Linkage method, PointRows<T> points) {
    if (kd_tree_pays(method, points))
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
LinkageOptions automatic_of(Linkage method, PointRows<T> points) {
    if (!has_point_policy(method))
        throw InputError(std::string(name_of(method)) + " linkage has no point policy: the automatic choice is " +
                         (method == Linkage::single ? "Boruvka or Prim" : "the matrix"));
    check_table(points);
    return choose_point_algorithm(method, points);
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

LinkageOptions automatic_linkage(Linkage method, const PointTable& points) {
    return automatic_of(method, rows_of(points));
}
LinkageOptions automatic_linkage(Linkage method, PointRows<double> points) { return automatic_of(method, points); }
LinkageOptions automatic_linkage(Linkage method, PointRows<float> points) { return automatic_of(method, points); }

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

std::vector<LinkageRow> linkage(Linkage method, CondensedView distances) {
    validate_condensed(distances.values, distances.observations);
    if (distances.observations < 2)
        throw InputError("at least 2 observations are needed, got " + std::to_string(distances.observations));
    return node_order_linkage(build_matrix(method, distances));
}

} // namespace agglo
