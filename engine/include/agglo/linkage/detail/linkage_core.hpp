#pragma once
// Muellner's two linkage algorithms (2011, Figs. 3 and 5) over a dissimilarity store: the
// matrix with a Lance-Williams update (matrix_nn_chain.hpp, matrix_generic.hpp) or, for the
// chains, the clusters' centroids (centroid_linkage.hpp), so that both run the same steps, ties
// and merge slots included. A store provides:
//   double operator()(i, j) const           d of two active clusters
//   auto from(x) const                       a callable i -> d(x, i), for scans (detail::BatchValue: faster)
//   void merge(removed, kept, d, active)     kept becomes the union; called after active.remove(removed)
//   const double* distances_to(kept, active) d(kept, z) at [z] for every active z below kept (generic only)
//   const char* name() const                 the method, for errors

#include <agglo/core/build_stats.hpp>
#include <agglo/linkage/detail/matrix_scan.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

namespace agglo::detail {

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

/// Nearest-neighbour chains: from the lowest active cluster, follow nearest neighbours (the
/// previous link of the chain first on ties, then the lowest index) until two are each other's,
/// merge them into the higher index. The merges in the order found; exact for reducible d.
template <class Store>
[[nodiscard]] std::vector<MatrixMerge> nn_chain_merges(Store& d, std::size_t n, const MatrixBuilderConfig& config) {
    ActiveList active(n);
    std::vector<std::uint32_t> chain;
    std::vector<MatrixMerge> merges;
    merges.reserve(n - 1);
    std::uint64_t steps = 0;
    for (std::size_t k = 0; k + 1 < n; ++k) {
        if (chain.empty()) chain.push_back(active.first());
        std::uint32_t x = 0;
        ScanBest best;
        for (;;) {
            x = chain.back();
            const std::uint32_t previous = chain.size() > 1 ? chain[chain.size() - 2] : no_cluster;
            ScanBest start;
            if (previous != no_cluster) start = {d(x, previous), previous};
            best = scan_minimum(active, config.schedule, start, d.from(x), 0, x);
            check_candidate(best, d.name());
            ++steps;
            if (best.id == previous) break;
            chain.push_back(best.id);
        }
        chain.resize(chain.size() - 2);
        const std::uint32_t lo = std::min(x, best.id), hi = std::max(x, best.id);
        merges.push_back({lo, hi, best.value});
        active.remove(lo);
        d.merge(lo, hi, best.value, active);
    }
    if (config.stats) {
        config.stats->chain_steps += steps;
        config.stats->merges += n - 1;
    }
    return merges;
}

/// The generic algorithm: each cluster keeps a candidate nearest neighbour among the higher
/// indices with a lower bound of its distance in a heap (SciPy's), re-scanned only when the
/// bound proves stale; the popped cluster merges into its neighbour. Exact for any d; node
/// n + k is the k-th merge.
template <class Store>
[[nodiscard]] ClusterTree generic_tree(Store& d, std::size_t n, const MatrixBuilderConfig& config) {
    std::vector<NodeIndex> cluster_node(n);
    std::iota(cluster_node.begin(), cluster_node.end(), NodeIndex{0});
    ActiveList active(n);
    // Nearest neighbour candidate of x among the active clusters above x, by scan.
    auto nearest_above = [&](std::uint32_t x) { // x is active: the clusters above it follow its slot
        return scan_minimum(active, config.schedule, {}, d.from(x), active.slot_of(x) + 1);
    };
    std::vector<std::uint32_t> neighbor(n - 1);
    std::vector<double> min_dist(n - 1);
    for (std::uint32_t x = 0; x + 1 < n; ++x) {
        const ScanBest best = nearest_above(x);
        neighbor[x] = best.id;
        min_dist[x] = best.value;
    }
    KeyedMinHeap heap(min_dist);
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
            if (y != no_cluster && active.alive(y) && dist == d(x, y)) break;
            const ScanBest best = nearest_above(x);
            ++rescans;
            y = best.id;
            dist = best.value;
            neighbor[x] = y;
            min_dist[x] = dist;
            heap.change_value(x, dist);
        }
        if (y == no_cluster || !active.alive(y) || !active.alive(x)) check_candidate({}, d.name());
        heap.remove_min();
        const NodeIndex a = cluster_node[x], b = cluster_node[y];
        const auto node = static_cast<NodeIndex>(n + k);
        tree.nodes[node] = {std::min(a, b), std::max(a, b), dist};
        cluster_node[y] = node;
        active.remove(x);
        d.merge(x, y, dist, active);
        // The candidates of lower clusters: x's now point at y (a guess, checked when popped),
        // and y's new distances lower the bounds they undercut.
        const double* to_y = d.distances_to(y, active);
        for (std::size_t p = 0; p < active.slots(); ++p) {
            const std::uint32_t z = active.at(p);
            if (z == no_cluster) continue;
            if (z >= y) break;
            if (z < x && neighbor[z] == x) neighbor[z] = y;
            const double d_zy = to_y[z];
            if (d_zy < min_dist[z]) {
                neighbor[z] = y;
                min_dist[z] = d_zy;
                heap.change_value(z, d_zy);
            }
        }
        if (y + 1 < n) {
            const ScanBest best = nearest_above(y);
            ++rescans;
            if (best.id != no_cluster) {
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

} // namespace agglo::detail
