#pragma once

#include <agglo/core/build_stats.hpp>
#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/point.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/linkage/detail/matrix_scan.hpp>

#include <algorithm>
#include <cmath>
#include <type_traits>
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
        ClusterTree result = tree(points.rows(), prim(points.rows(), for_points(config, points.dimension),
                                                      [&](std::uint32_t x, double* reach) {
                                                          return PointReach<Points, false>{points, reach, x};
                                                      }));
        for (ClusterNode& node : result.nodes)
            if (!node.is_leaf()) node.height = std::sqrt(node.height);
        return result;
    }

    /// Prim's walk itself: edge k joins the observation added at step k (x) and the one added
    /// next (y) at y's distance to the tree so far, as scikit-learn's single linkage records
    /// it. build() is these edges stably sorted by length.
    [[nodiscard]] static std::vector<detail::MatrixMerge> walk(CondensedView matrix, const Config& config = {}) {
        return prim(matrix.observations, config, [&](std::uint32_t x, double* reach) {
            return [&matrix, reach, x](std::uint32_t i) { return lowered(reach, i, matrix(x, i)); };
        });
    }
    /// walk() under the Euclidean distance between the rows of `points`.
    template <RowsOfPoints Points>
    [[nodiscard]] static std::vector<detail::MatrixMerge> walk_euclidean(const Points& points,
                                                                         const Config& config = {}) {
        return prim(points.rows(), for_points(config, points.dimension), [&](std::uint32_t x, double* reach) {
            return PointReach<Points, true>{points, reach, x};
        });
    }

private:
    /// A point costs `dimension` coordinates where a matrix entry costs one: fewer per task, so
    /// that both threads share the short scans of the last steps (0.135 s against 0.182 s at
    /// 10^4 points in 16 coordinates, 2 threads), but at least `serial_coordinates` per task,
    /// below which waking the other thread costs more than it saves: at 10^3 points a step's scan
    /// runs in one thread (1.8 ms against 2.6 ms in 8 coordinates, 2.6 against 3.6 in 16), and
    /// 10^4 points take the same time as with 256 rows per task.
    static Config for_points(Config config, std::size_t dimension) {
        constexpr std::size_t serial_coordinates = 16384;
        const std::size_t d = std::max<std::size_t>(1, dimension);
        config.schedule.grain = std::max({std::size_t(256), config.schedule.grain / d, serial_coordinates / d});
        return config;
    }

    /// A step's value of observation i, its distance to the tree so far after x joined it: reach[i]
    /// lowered to d(x, i), the Euclidean distance where Root, else its square. Eight observations
    /// at a time as independent sums (detail::BatchValue), each in squared_distance's order.
    template <RowsOfPoints Points, bool Root>
    struct PointReach {
        static constexpr std::size_t batch = 8;
        const Points& points;
        double* reach;
        std::uint32_t x;

        double operator()(std::uint32_t i) const {
            const double squared = squared_distance(points.row(x), points.row(i), points.dimension);
            return lowered(reach, i, Root ? std::sqrt(squared) : squared);
        }
        // Every reach is lowered, so the bound cannot cut a sum short.
        void operator()(const std::uint32_t* ids, double* out, double) const {
            const std::remove_cvref_t<decltype(*points.row(0))>* rows[batch];
            for (std::size_t j = 0; j < batch; ++j) rows[j] = points.row(ids[j]);
            double sum[batch] = {};
            add_squared_distances(points.row(x), rows, 0, points.dimension, sum);
            for (std::size_t j = 0; j < batch; ++j) out[j] = lowered(reach, ids[j], Root ? std::sqrt(sum[j]) : sum[j]);
        }
    };

    /// Observation i's distance to the tree so far, once x at distance d joined it.
    static double lowered(double* reach, std::uint32_t i, double d) {
        if (reach[i] > d) reach[i] = d;
        return reach[i];
    }

    static ClusterTree tree(std::size_t n, std::vector<detail::MatrixMerge> edges) {
        if (n == 1) return ClusterTree{{ClusterNode{}}};
        return detail::tree_of_sorted_merges(n, std::move(edges));
    }

    /// value_of(x, reach) is the step's value function (PointReach's contract) after x joined.
    template <class ValueOf>
    static std::vector<detail::MatrixMerge> prim(std::size_t n, const Config& config, ValueOf&& value_of) {
        check_element_count(n);
        if (n == 1) return {};
        std::vector<double> reach(n, std::numeric_limits<double>::infinity()); // to the tree so far
        detail::ActiveList outside(n);
        std::vector<detail::MatrixMerge> edges;
        edges.reserve(n - 1);
        std::uint32_t x = 0;
        for (std::size_t k = 0; k + 1 < n; ++k) {
            outside.remove(x);
            const detail::ScanBest next = detail::scan_minimum(outside, config.schedule, {}, value_of(x, reach.data()));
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
