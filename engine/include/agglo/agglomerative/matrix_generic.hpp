#pragma once

#include <agglo/agglomerative/detail/matrix_scan.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/dissimilarity/lance_williams.hpp>

#include <vector>

namespace agglo {

namespace detail {

/// Binary min-heap of the values of keys 0..n-1 with change_value, sifting exactly as
/// SciPy's cluster Heap does (children 2i+1, 2i+2; strict comparisons; bottom-up build), so
/// equal values come out in SciPy's order. O(log n) per operation; not thread-safe.
class KeyedMinHeap {
public:
    explicit KeyedMinHeap(std::vector<double> values)
            : values_(std::move(values)), key_at_(values_.size()), index_of_(values_.size()), size_(values_.size()) {
        std::iota(key_at_.begin(), key_at_.end(), 0u);
        std::iota(index_of_.begin(), index_of_.end(), 0u);
        for (std::size_t i = size_ / 2; i-- > 0;) sift_down(i);
    }
    [[nodiscard]] std::uint32_t min_key() const { return key_at_[0]; }
    [[nodiscard]] double min_value() const { return values_[0]; }
    void remove_min() {
        swap(0, size_ - 1);
        --size_;
        sift_down(0);
    }
    void change_value(std::uint32_t key, double value) {
        const std::size_t index = index_of_[key];
        const double old = values_[index];
        values_[index] = value;
        if (value < old) sift_up(index);
        else sift_down(index);
    }

private:
    void sift_up(std::size_t index) {
        while (index > 0) {
            const std::size_t parent = (index - 1) / 2;
            if (!(values_[parent] > values_[index])) return;
            swap(index, parent);
            index = parent;
        }
    }
    void sift_down(std::size_t index) {
        for (std::size_t child = 2 * index + 1; child < size_; child = 2 * index + 1) {
            if (child + 1 < size_ && values_[child + 1] < values_[child]) ++child;
            if (!(values_[index] > values_[child])) return;
            swap(index, child);
            index = child;
        }
    }
    void swap(std::size_t i, std::size_t j) {
        std::swap(values_[i], values_[j]);
        std::swap(key_at_[i], key_at_[j]);
        index_of_[key_at_[i]] = static_cast<std::uint32_t>(i);
        index_of_[key_at_[j]] = static_cast<std::uint32_t>(j);
    }
    std::vector<double> values_;
    std::vector<std::uint32_t> key_at_;
    std::vector<std::uint32_t> index_of_;
    std::size_t size_;
};

} // namespace detail

/// The generic agglomerative algorithm over a condensed dissimilarity matrix (Muellner 2011,
/// Fig. 3, as SciPy's and fastcluster's centroid and median linkage): each cluster keeps a
/// candidate nearest neighbour among the higher indices with a lower bound of its distance in
/// a heap, re-scanned only when the bound proves stale. Any Lance-Williams update, reducible or
/// not; exact (the greedy tree, in SciPy's merge order and with SciPy's ties, so its rows equal
/// scipy.cluster.hierarchy.linkage bit for bit (CONTRIBUTING.md, "SciPy's linkage, tie for tie"), inversions included).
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
        std::vector<std::int64_t> size(n, 1);
        std::vector<NodeIndex> cluster_node(n);
        std::iota(cluster_node.begin(), cluster_node.end(), NodeIndex{0});
        detail::ActiveList active(n);
        // Nearest neighbour candidate of x among the active clusters above x, by scan.
        auto nearest_above = [&](std::uint32_t x) { // x is active: its row's active part follows its slot
            const double* row = d.row(x);
            return detail::scan_minimum(
                active, config.schedule, {}, [&](std::uint32_t i) { return row[i]; }, active.slot_of(x) + 1);
        };
        std::vector<std::uint32_t> neighbor(n - 1);
        std::vector<double> min_dist(n - 1);
        for (std::uint32_t x = 0; x + 1 < n; ++x) {
            const detail::ScanBest best = nearest_above(x);
            neighbor[x] = best.id;
            min_dist[x] = best.value;
        }
        detail::KeyedMinHeap heap(min_dist);
        ClusterTree tree;
        tree.nodes.resize(2 * n - 1);
        std::uint64_t rescans = 0;
        for (std::size_t k = 0; k + 1 < n; ++k) {
            std::uint32_t x = 0, y = 0;
            double dist = 0;
            for (std::size_t attempt = 0; attempt < n - k; ++attempt) {
                x = heap.min_key();
                dist = heap.min_value();
                y = neighbor[x];
                if (y != detail::no_cluster && active.alive(y) && dist == d(x, y)) break;
                const detail::ScanBest best = nearest_above(x);
                ++rescans;
                y = best.id;
                dist = best.value;
                neighbor[x] = y;
                min_dist[x] = dist;
                heap.change_value(x, dist);
            }
            if (y == detail::no_cluster || !active.alive(y) || !active.alive(x)) detail::check_candidate({}, U::name);
            heap.remove_min();
            const std::int64_t nx = size[x], ny = size[y];
            const NodeIndex a = cluster_node[x], b = cluster_node[y];
            const auto node = static_cast<NodeIndex>(n + k);
            tree.nodes[node] = {std::min(a, b), std::max(a, b), dist};
            size[x] = 0;
            size[y] = nx + ny;
            cluster_node[y] = node;
            active.remove(x);
            const double *row_x = d.row(x), *row_y = d.row(y);
            detail::for_active(active, config.schedule, [&](std::uint32_t z) {
                if (z != y) d.set(y, z, U::update(row_x[z], row_y[z], dist, nx, ny, size[z]));
            });
            // The candidates of lower clusters: x's now point at y (a guess, checked when popped),
            // and y's new distances lower the bounds they undercut.
            for (std::size_t p = 0; p < active.slots(); ++p) {
                const std::uint32_t z = active.at(p);
                if (z == detail::no_cluster) continue;
                if (z >= y) break;
                if (z < x && neighbor[z] == x) neighbor[z] = y;
                const double d_zy = row_y[z];
                if (d_zy < min_dist[z]) {
                    neighbor[z] = y;
                    min_dist[z] = d_zy;
                    heap.change_value(z, d_zy);
                }
            }
            if (y + 1 < n) {
                const detail::ScanBest best = nearest_above(y);
                ++rescans;
                if (best.id != detail::no_cluster) {
                    neighbor[y] = best.id;
                    min_dist[y] = best.value;
                    heap.change_value(y, best.value);
                }
            }
        }
        if (config.stats) {
            config.stats->best_match_queries += rescans;
            config.stats->merges += n - 1;
        }
        return tree;
    }
};

} // namespace agglo
