#pragma once

#include <agglo/agglomerative/detail/linkage_core.hpp>
#include <agglo/agglomerative/detail/matrix_store.hpp>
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
/// O(n^2) to O(n^3) time, typically near O(n^2); the matrix copied once into a square or a
/// triangle (MatrixBuilderConfig::layout: up to twice the condensed matrix's memory, or the
/// same). Each scan and update runs in parallel in the caller's task arena, the same answer for
/// every thread count and layout; reentrant.
struct MatrixGenericBuilder {
    using Config = MatrixBuilderConfig;

    /// From a condensed matrix of at least 1 observation (validate_condensed first).
    template <lance_williams::Update U>
    [[nodiscard]] static ClusterTree build(CondensedView matrix, U = {}, const Config& config = {}) {
        return detail::lance_williams_tree<U>(matrix, config, Run{config});
    }

    /// From the rows of `points` (a PointTable or PointRows; at least 1, finite) under the
    /// Euclidean distance, each computed once as pdist does, straight into the matrix.
    template <lance_williams::Update U, RowsOfPoints Points>
    [[nodiscard]] static ClusterTree build_euclidean(const Points& points, U = {}, const Config& config = {}) {
        return detail::lance_williams_tree<U>(points, config, Run{config});
    }

private:
    /// The algorithm over a store of the matrix.
    struct Run {
        const Config& config;
        template <class Store>
        ClusterTree operator()(Store& store, std::size_t n) const {
            return detail::generic_tree(store, n, config);
        }
    };
};

} // namespace agglo
