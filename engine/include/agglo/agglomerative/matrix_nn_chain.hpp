#pragma once

#include <agglo/agglomerative/detail/matrix_scan.hpp>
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
/// scipy.cluster.hierarchy.linkage bit for bit (CONTRIBUTING.md, "SciPy's linkage, tie for tie"). O(n^2) time; reads
/// the matrix once into a full square (detail::SymmetricRows), twice the condensed matrix's memory. Each scan and
/// update runs in parallel in the caller's task arena, the same answer for every thread count; reentrant.
struct MatrixNnChainBuilder {
    using Config = MatrixBuilderConfig;

    /// From a condensed matrix of at least 1 observation (validate_condensed first).
    template <lance_williams::Update U>
    [[nodiscard]] static ClusterTree build(CondensedView matrix, U = {}, const Config& config = {}) {
        static_assert(U::reducible, "nearest-neighbour chains are exact for reducible linkages only");
        check_element_count(matrix.observations);
        if (matrix.observations == 1) return ClusterTree{{ClusterNode{}}};
        return run<U>(detail::SymmetricRows(matrix, config.schedule), matrix.observations, config);
    }

    /// From the rows of `points` (at least 1, finite) under the Euclidean distance, each
    /// computed once as pdist does, straight into the square.
    template <lance_williams::Update U>
    [[nodiscard]] static ClusterTree build_euclidean(const PointTable& points, U = {}, const Config& config = {}) {
        static_assert(U::reducible, "nearest-neighbour chains are exact for reducible linkages only");
        check_element_count(points.rows());
        if (points.rows() == 1) return ClusterTree{{ClusterNode{}}};
        return run<U>(detail::SymmetricRows::euclidean(points, config.schedule), points.rows(), config);
    }

private:
    template <lance_williams::Update U>
    static ClusterTree run(detail::SymmetricRows d, std::size_t n, const Config& config) {
        std::vector<std::int64_t> size(n, 1);
        detail::ActiveList active(n);
        std::vector<std::uint32_t> chain;
        std::vector<detail::MatrixMerge> merges;
        merges.reserve(n - 1);
        std::uint64_t steps = 0;
        for (std::size_t k = 0; k + 1 < n; ++k) {
            if (chain.empty()) chain.push_back(active.first());
            std::uint32_t x = 0;
            detail::ScanBest best;
            for (;;) {
                x = chain.back();
                const std::uint32_t previous = chain.size() > 1 ? chain[chain.size() - 2] : detail::no_cluster;
                detail::ScanBest start;
                if (previous != detail::no_cluster) start = {d(x, previous), previous};
                const double* row = d.row(x);
                best = detail::scan_minimum(active, config.schedule, start, [&](std::uint32_t i) {
                    return i == x ? std::numeric_limits<double>::infinity() : row[i];
                });
                detail::check_candidate(best, U::name);
                ++steps;
                if (best.id == previous) break;
                chain.push_back(best.id);
            }
            chain.resize(chain.size() - 2);
            const std::uint32_t lo = std::min(x, best.id), hi = std::max(x, best.id);
            merges.push_back({lo, hi, best.value});
            const std::int64_t n_lo = size[lo], n_hi = size[hi];
            size[lo] = 0;
            size[hi] = n_lo + n_hi;
            active.remove(lo);
            const double d_merged = best.value;
            const double *row_lo = d.row(lo), *row_hi = d.row(hi);
            detail::for_active(active, config.schedule, [&](std::uint32_t i) {
                if (i != hi) d.set(hi, i, U::update(row_lo[i], row_hi[i], d_merged, n_lo, n_hi, size[i]));
            });
        }
        if (config.stats) {
            config.stats->chain_steps += steps;
            config.stats->merges += n - 1;
        }
        return detail::tree_of_sorted_merges(n, std::move(merges));
    }
};

} // namespace agglo
