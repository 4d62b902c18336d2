#pragma once

#include <agglo/core/build_stats.hpp>
#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/point.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/linkage/detail/matrix_scan.hpp>

#include <cmath>
#include <vector>

namespace agglo {

/// Single linkage through Prim's minimum spanning tree from observation 0, the dendrogram its
/// edges stably sorted by length (Muellner 2011, Fig. 6, as SciPy and fastcluster). Exact, with
/// SciPy's ties: rows equal SciPy's bit for bit (DESIGN.md, "SciPy's linkage, tie for tie").
/// O(n^2) distance reads, O(n) extra memory (from points, each distance as pdist computes it).
/// Each step's scan in parallel in the caller's arena, the same answer for every thread count;
/// reentrant.
struct MatrixMstBuilder {
    using Config = MatrixBuilderConfig;

    /// From the condensed matrix of at least 2 observations (validate_condensed first).
    [[nodiscard]] static ClusterTree build(CondensedView matrix, const Config& config = {}) {
        return tree(matrix.observations, walk(matrix, config));
    }

    /// From the rows of `points` (a PointTable or PointRows; at least 2, finite) under the
    /// Euclidean distance.
    template <RowsOfPoints Points>
    [[nodiscard]] static ClusterTree build_euclidean(const Points& points, const Config& config = {}) {
        return tree(points.rows(), walk_euclidean(points, config));
    }

    /// The same from squared distances, with one square root per edge instead of per pair
    /// (fastcluster's way; about 1.3x faster at 8 coordinates). The tree is build_euclidean's
    /// wherever no two different squared distances round to one distance; where they do, the
    /// heights are still equal and the partitions at every height the same, but the rows may
    /// take another of the tied edges than SciPy's.
    template <RowsOfPoints Points>
    [[nodiscard]] static ClusterTree build_squared_euclidean(const Points& points, const Config& config = {}) {
        const auto squared = [&](std::uint32_t x, std::uint32_t i) {
            return squared_distance(points.row(x), points.row(i), points.dimension);
        };
        ClusterTree result = tree(points.rows(), prim(points.rows(), config, squared));
        for (ClusterNode& node : result.nodes)
            if (!node.is_leaf()) node.height = std::sqrt(node.height);
        return result;
    }

    /// Prim's walk itself: edge k joins the observation added at step k (x) and the one added
    /// next (y) at y's distance to the tree so far, as scikit-learn's single linkage records
    /// it. build() is these edges stably sorted by length.
    [[nodiscard]] static std::vector<detail::MatrixMerge> walk(CondensedView matrix, const Config& config = {}) {
        return prim(matrix.observations, config, [&](std::uint32_t x, std::uint32_t i) { return matrix(x, i); });
    }
    /// walk() under the Euclidean distance between the rows of `points`.
    template <RowsOfPoints Points>
    [[nodiscard]] static std::vector<detail::MatrixMerge> walk_euclidean(const Points& points,
                                                                         const Config& config = {}) {
        return prim(points.rows(), config, [&](std::uint32_t x, std::uint32_t i) {
            return pdist_euclidean(points.row(x), points.row(i), points.dimension);
        });
    }

private:
    static ClusterTree tree(std::size_t n, std::vector<detail::MatrixMerge> edges) {
        if (n == 1) return ClusterTree{{ClusterNode{}}};
        return detail::tree_of_sorted_merges(n, std::move(edges));
    }

    template <class Distance>
    static std::vector<detail::MatrixMerge> prim(std::size_t n, const Config& config, Distance&& distance) {
        check_element_count(n);
        if (n == 1) return {};
        std::vector<double> reach(n, std::numeric_limits<double>::infinity()); // to the tree so far
        detail::ActiveList outside(n);
        std::vector<detail::MatrixMerge> edges;
        edges.reserve(n - 1);
        std::uint32_t x = 0;
        for (std::size_t k = 0; k + 1 < n; ++k) {
            outside.remove(x);
            const detail::ScanBest next = detail::scan_minimum(outside, config.schedule, {}, [&](std::uint32_t i) {
                const double d = distance(x, i);
                if (reach[i] > d) reach[i] = d;
                return reach[i];
            });
            detail::check_candidate(next, "single");
            edges.push_back({x, next.id, next.value});
            x = next.id;
        }
        if (config.stats) {
            config.stats->distance_evaluations += condensed_size(n);
            config.stats->merges += n - 1;
        }
        return edges;
    }
};

} // namespace agglo
