#include <agglo/runtime/linkage.hpp>

#include <agglo/agglomerative/boruvka_mst.hpp>
#include <agglo/agglomerative/matrix_generic.hpp>
#include <agglo/agglomerative/matrix_mst.hpp>
#include <agglo/agglomerative/matrix_nn_chain.hpp>
#include <agglo/core/error.hpp>

#include <cmath>
#include <string>

#ifndef AGGLO_PARALLEL_STD_THREADS
#include <tbb/task_arena.h>
#endif

namespace agglo {

namespace {

/// The matrix builder SciPy runs for `method`: Prim for single, chains for the reducible
/// updates, the generic algorithm for centroid and median.
ClusterTree build_matrix(Linkage method, CondensedView distances) {
    switch (method) {
    case Linkage::single: return MatrixMstBuilder::build(distances);
    case Linkage::complete: return MatrixNnChainBuilder::build(distances, lance_williams::Complete{});
    case Linkage::average: return MatrixNnChainBuilder::build(distances, lance_williams::Average{});
    case Linkage::weighted: return MatrixNnChainBuilder::build(distances, lance_williams::Weighted{});
    case Linkage::ward: return MatrixNnChainBuilder::build(distances, lance_williams::Ward{});
    case Linkage::centroid: return MatrixGenericBuilder::build(distances, lance_williams::Centroid{});
    case Linkage::median: return MatrixGenericBuilder::build(distances, lance_williams::Median{});
    }
    throw InternalError("linkage: unknown method");
}

void check_table(const PointTable& points) {
    if (points.dimension == 0) throw InputError("points have 0 coordinates; at least 1 is needed");
    if (const std::size_t present = points.values.size() % points.dimension; present != 0)
        throw InputError("element " + std::to_string(points.values.size() / points.dimension) + ": coordinate " +
                         std::to_string(present) + " is missing (the point table holds " +
                         std::to_string(points.values.size()) + " values, not a multiple of its dimension " +
                         std::to_string(points.dimension) + ")");
    if (points.rows() < 2) throw InputError("at least 2 observations are needed, got " + std::to_string(points.rows()));
    for (std::size_t k = 0; k < points.values.size(); ++k)
        check_finite(points.values[k], k / points.dimension,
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

} // namespace

LinkageOptions parse_linkage_builder(std::string_view name) {
    if (name == "auto") return {LinkageAlgorithm::automatic};
    if (name == "matrix") return {LinkageAlgorithm::matrix};
    try {
        return {LinkageAlgorithm::points, parse_builder(name)};
    } catch (const InputError&) {
        throw InputError("unknown linkage builder '" + std::string(name) +
                         "' (expected auto, matrix or a point builder: " + builder_names(", ", BuilderNames::points) +
                         ")");
    }
}

std::vector<LinkageRow> linkage(Linkage method, const PointTable& points, const LinkageOptions& options) {
    check_table(points);
    LinkageOptions chosen = options;
    if (chosen.algorithm == LinkageAlgorithm::automatic) {
        if (has_point_policy(method) && points.dimension <= max_point_dimension) {
            chosen.algorithm = LinkageAlgorithm::points;
            chosen.point_builder = method != Linkage::ward ? BuilderKind::heap
                                   : parallel_arena()      ? BuilderKind::parallel
                                                           : BuilderKind::local;
        } else if (method == Linkage::single) {
            const std::vector<LinkageRow> rows =
                node_order_linkage(points.dimension <= max_point_dimension ? BoruvkaMstBuilder::build(points)
                                                                           : MatrixMstBuilder::build_euclidean(points));
            for (const LinkageRow& row : rows)
                if (!std::isfinite(row.height))
                    throw InputError(
                        "single linkage: a distance between observations overflows (coordinates too large)");
            return rows;
        } else {
            chosen.algorithm = LinkageAlgorithm::matrix;
        }
    }
    if (chosen.algorithm == LinkageAlgorithm::points) {
        if (!has_point_policy(method))
            throw InputError(std::string(name_of(method)) + " linkage has no point builder: use the matrix builders");
        return scipy_linkage(method, cluster_points(chosen.point_builder, method, points));
    }
    const CondensedMatrix distances = euclidean_distances(points);
    validate_condensed(distances.values, distances.observations);
    return node_order_linkage(build_matrix(method, distances));
}

std::vector<LinkageRow> linkage(Linkage method, CondensedView distances) {
    validate_condensed(distances.values, distances.observations);
    if (distances.observations < 2)
        throw InputError("at least 2 observations are needed, got " + std::to_string(distances.observations));
    return node_order_linkage(build_matrix(method, distances));
}

} // namespace agglo
