#pragma once

#include <agglo/agglomerative/detail/linkage_core.hpp>
#include <agglo/agglomerative/detail/matrix_store.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/dissimilarity/lance_williams.hpp>

#include <vector>

namespace agglo {

/// Nearest-neighbour chains over a condensed dissimilarity matrix with a Lance-Williams update
/// (Murtagh 1983; Muellner 2011, Fig. 5, as SciPy's and fastcluster's complete, average,
/// weighted and Ward linkage): follow nearest neighbours from the lowest active cluster until
/// two are each other's, merge them into the higher index, update its row. Exact for
/// reducible updates (checked at compile time): the greedy tree, with SciPy's ties (the
/// previous link of the chain first, then the lowest index), so its rows equal
/// scipy.cluster.hierarchy.linkage bit for bit (DESIGN.md, "SciPy's linkage, tie for tie"). O(n^2) time;
/// the matrix copied once into a square or a triangle (MatrixBuilderConfig::layout: up to twice
/// the condensed matrix's memory, or the same). Each scan and update runs in parallel in the
/// caller's task arena, the same answer for every thread count and layout; reentrant.
struct MatrixNnChainBuilder {
    using Config = MatrixBuilderConfig;

    /// From a condensed matrix of at least 1 observation (validate_condensed first).
    template <lance_williams::Update U>
    [[nodiscard]] static ClusterTree build(CondensedView matrix, U = {}, const Config& config = {}) {
        static_assert(U::reducible, "nearest-neighbour chains are exact for reducible linkages only");
        return detail::lance_williams_tree<U>(matrix, config, Run{config});
    }

    /// From the rows of `points` (a PointTable or PointRows; at least 1, finite) under the
    /// Euclidean distance, each computed once as pdist does, straight into the matrix.
    template <lance_williams::Update U, RowsOfPoints Points>
    [[nodiscard]] static ClusterTree build_euclidean(const Points& points, U = {}, const Config& config = {}) {
        static_assert(U::reducible, "nearest-neighbour chains are exact for reducible linkages only");
        return detail::lance_williams_tree<U>(points, config, Run{config});
    }

private:
    /// The algorithm over a store of the matrix.
    struct Run {
        const Config& config;
        template <class Store>
        ClusterTree operator()(Store& store, std::size_t n) const {
            return detail::tree_of_sorted_merges(n, detail::nn_chain_merges(store, n, config));
        }
    };
};

} // namespace agglo
