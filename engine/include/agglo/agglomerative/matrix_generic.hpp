#pragma once

#include <agglo/agglomerative/detail/linkage_core.hpp>
#include <agglo/agglomerative/detail/matrix_scan.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/dissimilarity/lance_williams.hpp>

#include <vector>

namespace agglo {

/// The generic agglomerative algorithm over a condensed dissimilarity matrix (Muellner 2011,
/// Fig. 3, as SciPy's and fastcluster's centroid and median linkage): each cluster keeps a
/// candidate nearest neighbour among the higher indices with a lower bound of its distance in
/// a heap, re-scanned only when the bound proves stale. Any Lance-Williams update, reducible or
/// not; exact (the greedy tree, in SciPy's merge order and with SciPy's ties, so its rows equal
/// scipy.cluster.hierarchy.linkage bit for bit (DESIGN.md, "SciPy's linkage, tie for tie"), inversions included).
/// O(n^2) to O(n^3) time, typically near O(n^2); the matrix copied into the full square (detail::SymmetricRows), twice
/// the condensed matrix's memory. Each scan and update runs in parallel in the caller's task arena, the same answer for
/// every thread count; reentrant.
struct MatrixGenericBuilder {
    using Config = MatrixBuilderConfig;

    /// From a condensed matrix of at least 1 observation (validate_condensed first).
    template <lance_williams::Update U>
    [[nodiscard]] static ClusterTree build(CondensedView matrix, U = {}, const Config& config = {}) {
        check_element_count(matrix.observations);
        if (matrix.observations == 1) return ClusterTree{{ClusterNode{}}};
        return run<U>(detail::SymmetricRows(matrix, config.schedule), matrix.observations, config);
    }

    /// From the rows of `points` (at least 1, finite) under the Euclidean distance, each
    /// computed once as pdist does, straight into the square.
    template <lance_williams::Update U>
    [[nodiscard]] static ClusterTree build_euclidean(const PointTable& points, U = {}, const Config& config = {}) {
        check_element_count(points.rows());
        if (points.rows() == 1) return ClusterTree{{ClusterNode{}}};
        return run<U>(detail::SymmetricRows::euclidean(points, config.schedule), points.rows(), config);
    }

private:
    template <lance_williams::Update U>
    static ClusterTree run(detail::SymmetricRows d, std::size_t n, const Config& config) {
        detail::LanceWilliamsRows<U> store(std::move(d), n, config.schedule);
        return detail::generic_tree(store, n, config);
    }
};

} // namespace agglo
