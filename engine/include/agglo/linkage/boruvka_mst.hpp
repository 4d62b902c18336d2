#pragma once

#include <agglo/core/build_stats.hpp>
#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/linkage/detail/matrix_scan.hpp>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <numeric>
#include <vector>

namespace agglo {

/// Settings of BoruvkaMstBuilder.
struct BoruvkaMstBuilderConfig {
    std::uint32_t leaf_size = 8;      ///< points per k-d tree leaf
    parallel::Schedule schedule{256}; ///< points per task in each round's searches
    BuildStats* stats = nullptr;      ///< where to add work counters; null to skip
};

/// Single linkage of points under the Euclidean distance via Boruvka's minimum spanning tree
/// (Boruvka 1926; each component's shortest edge by branch and bound over a static k-d tree,
/// Bentley 1975; the dendrogram as Gower and Ross 1969). Exact: a strict edge order and pdist's
/// lengths, so tie-free rows equal SciPy's single linkage bit for bit. O(log n) rounds of n
/// searches, O(n) memory, fastest in few dimensions. Each round in parallel in the caller's arena,
/// the same tree for every schedule (DESIGN.md, "Boruvka's tree under a shared bound"); reentrant.
struct BoruvkaMstBuilder {
    using Config = BoruvkaMstBuilderConfig;

    /// From the rows of `points` (a PointTable or PointRows; at least 1, finite coordinates).
    template <RowsOfPoints Points>
    [[nodiscard]] static ClusterTree build(const Points& points, const Config& config = {});
};

namespace detail {

/// A static k-d tree over the rows of points (read in place), split at the median of the widest
/// axis; nodes hold their points' bounding box. Built once, O(n log n); read-only afterwards.
template <RowsOfPoints Points>
class StaticKdTree {
public:
    struct Node {
        std::uint32_t begin = 0, end = 0;  // range of order()
        std::uint32_t left = 0, right = 0; // children; 0 for a leaf (the root is node 0)
    };
    StaticKdTree(const Points& points, std::uint32_t leaf_size)
            : points_(points), dim_(points.dimension), order_(points.rows()) {
        std::iota(order_.begin(), order_.end(), 0u);
        nodes_.reserve(2 * (order_.size() / std::max<std::uint32_t>(1, leaf_size)) + 2);
        split(0, static_cast<std::uint32_t>(order_.size()), std::max<std::uint32_t>(1, leaf_size));
    }
    [[nodiscard]] const std::vector<Node>& nodes() const { return nodes_; }
    [[nodiscard]] const std::vector<std::uint32_t>& order() const { return order_; }
    [[nodiscard]] const double* lower(std::size_t node) const { return &bounds_[node * 2 * dim_]; }
    [[nodiscard]] const double* upper(std::size_t node) const { return &bounds_[node * 2 * dim_ + dim_]; }
    [[nodiscard]] auto point(std::uint32_t i) const { return points_.row(i); }
    [[nodiscard]] std::size_t dimension() const { return dim_; }

private:
    std::uint32_t split(std::uint32_t begin, std::uint32_t end, std::uint32_t leaf_size) {
        const auto id = static_cast<std::uint32_t>(nodes_.size());
        nodes_.push_back({begin, end, 0, 0});
        bounds_.resize(bounds_.size() + 2 * dim_);
        double* lo = &bounds_[std::size_t(id) * 2 * dim_];
        double* hi = lo + dim_;
        std::copy_n(point(order_[begin]), dim_, lo);
        std::copy_n(point(order_[begin]), dim_, hi);
        for (std::uint32_t k = begin + 1; k < end; ++k)
            for (std::size_t a = 0; a < dim_; ++a) {
                lo[a] = std::min(lo[a], double(point(order_[k])[a]));
                hi[a] = std::max(hi[a], double(point(order_[k])[a]));
            }
        if (end - begin <= leaf_size) return id;
        std::size_t axis = 0;
        for (std::size_t a = 1; a < dim_; ++a)
            if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
        if (!(hi[axis] > lo[axis])) return id; // copies of one point: a leaf
        const std::uint32_t middle = begin + (end - begin) / 2;
        std::nth_element(order_.begin() + begin, order_.begin() + middle, order_.begin() + end,
                         [&](std::uint32_t a, std::uint32_t b) {
                             const double pa = point(a)[axis], pb = point(b)[axis];
                             return pa < pb || (pa == pb && a < b);
                         });
        const std::uint32_t left = split(begin, middle, leaf_size);
        const std::uint32_t right = split(middle, end, leaf_size);
        nodes_[id].left = left;
        nodes_[id].right = right;
        return id;
    }

    const Points& points_;
    std::size_t dim_;
    std::vector<std::uint32_t> order_;
    std::vector<Node> nodes_;
    std::vector<double> bounds_; // per node: lower corner, then upper corner
};

/// sqrt of the squared gap from p to the box, summed as pdist_euclidean sums: for every point q in
/// the box each rounded |q_k - p_k| is at least the rounded gap, so this is <= euclidean(p, q).
template <class T>
double box_distance(const T* p, const double* lo, const double* hi, std::size_t dim) {
    double sum = 0;
    for (std::size_t k = 0; k < dim; ++k) {
        const double x = p[k];
        const double gap = x < lo[k] ? lo[k] - x : x > hi[k] ? x - hi[k] : 0.0;
        sum += gap * gap;
    }
    return std::sqrt(sum);
}

/// An MST edge candidate in the strict order (length, lower end, upper end).
struct MstEdge {
    double length = std::numeric_limits<double>::infinity();
    std::uint32_t lo = no_cluster, hi = no_cluster;
    [[nodiscard]] bool operator<(const MstEdge& o) const {
        if (length != o.length) return length < o.length;
        if (lo != o.lo) return lo < o.lo;
        return hi < o.hi;
    }
};

/// Of each subtree of `tree`, its points' one component, or no_cluster where they span several.
/// Children come after their parent, so a reverse pass sees them first.
template <class Tree>
void subtree_components(const Tree& tree, const std::vector<std::uint32_t>& component,
                        std::vector<std::uint32_t>& node_component) {
    const auto& nodes = tree.nodes();
    for (std::size_t v = nodes.size(); v-- > 0;) {
        const auto& node = nodes[v];
        if (node.left == 0) {
            std::uint32_t c = component[tree.order()[node.begin]];
            for (std::uint32_t k = node.begin + 1; k < node.end && c != no_cluster; ++k)
                if (component[tree.order()[k]] != c) c = no_cluster;
            node_component[v] = c;
        } else {
            const std::uint32_t a = node_component[node.left], b = node_component[node.right];
            node_component[v] = a == b ? a : no_cluster;
        }
    }
}

/// Lowers `mine` to p's shortest edge out of its component c = component[p], by a
/// branch-and-bound search of `tree` that skips subtrees wholly in c and boxes farther than
/// mine or c's shared `bound` (bits of a length). Returns the nodes visited.
template <class Tree>
std::uint64_t shortest_edge_out(const Tree& tree, std::uint32_t p, const std::vector<std::uint32_t>& component,
                                const std::vector<std::uint32_t>& node_component,
                                const std::atomic<std::uint64_t>& bound, MstEdge& mine,
                                std::vector<std::uint32_t>& stack) {
    const auto& nodes = tree.nodes();
    const std::size_t dim = tree.dimension();
    const std::uint32_t c = component[p];
    const auto* x = tree.point(p);
    std::uint64_t visits = 0;
    stack.assign(1, 0u);
    while (!stack.empty()) {
        const std::uint32_t v = stack.back();
        stack.pop_back();
        ++visits;
        if (node_component[v] == c) continue;
        const double limit = std::min(mine.length, std::bit_cast<double>(bound.load(std::memory_order_relaxed)));
        if (box_distance(x, tree.lower(v), tree.upper(v), dim) > limit) continue;
        const auto& node = nodes[v];
        if (node.left == 0) {
            for (std::uint32_t j = node.begin; j < node.end; ++j) {
                const std::uint32_t q = tree.order()[j];
                if (component[q] == c) continue;
                const MstEdge e{pdist_euclidean(x, tree.point(q), dim), std::min(p, q), std::max(p, q)};
                if (e < mine) mine = e;
            }
            continue;
        }
        // Nearer child last, so it is searched first.
        const double dl = box_distance(x, tree.lower(node.left), tree.upper(node.left), dim);
        const double dr = box_distance(x, tree.lower(node.right), tree.upper(node.right), dim);
        stack.push_back(dl <= dr ? node.right : node.left);
        stack.push_back(dl <= dr ? node.left : node.right);
    }
    return visits;
}

} // namespace detail

template <RowsOfPoints Points>
ClusterTree BoruvkaMstBuilder::build(const Points& points, const Config& config) {
    const std::size_t n = points.rows();
    check_element_count(n);
    if (n == 1) return ClusterTree{{ClusterNode{}}};
    const detail::StaticKdTree<Points> tree(points, config.leaf_size);
    const auto& nodes = tree.nodes();
    std::vector<std::uint32_t> parent(n); // union-find over points; a component is named by its root
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    std::vector<std::uint32_t> component(n); // root of each point, frozen for a round
    std::vector<std::uint32_t> node_component(nodes.size());
    std::vector<std::atomic<std::uint64_t>> bound(n); // per component: bits of its best length so far
    // found[p]: p's shortest edge out of its component in the last round; where its far end is
    // still outside, it is the first candidate of p's next search.
    std::vector<detail::MstEdge> best(n), found(n), edges;
    edges.reserve(n - 1);
    std::uint64_t searches = 0, visits = 0;
    std::size_t components = n;
    while (components > 1) {
        for (std::uint32_t i = 0; i < n; ++i) component[i] = find(i);
        detail::subtree_components(tree, component, node_component);
        for (std::size_t c = 0; c < n; ++c) {
            bound[c].store(std::bit_cast<std::uint64_t>(std::numeric_limits<double>::infinity()),
                           std::memory_order_relaxed);
            best[c] = {};
        }
        // Each point's shortest edge out of its component, points in k-d order so that a
        // task's points share components and bounds.
        std::atomic<std::uint64_t> round_visits{0};
        parallel::for_chunks(0, n, config.schedule, [&](std::size_t first, std::size_t last) {
            std::vector<std::uint32_t> stack;
            std::uint64_t local_visits = 0;
            for (std::size_t k = first; k < last; ++k) {
                const std::uint32_t p = tree.order()[k];
                const std::uint32_t c = component[p];
                detail::MstEdge mine;
                if (const detail::MstEdge& last = found[p]; last.lo != detail::no_cluster)
                    if (component[last.lo == p ? last.hi : last.lo] != c) mine = last;
                local_visits += detail::shortest_edge_out(tree, p, component, node_component, bound[c], mine, stack);
                found[p] = mine;
                // Lengths are non-negative, so their bit patterns order as they do.
                const std::uint64_t bits = std::bit_cast<std::uint64_t>(mine.length);
                std::uint64_t seen = bound[c].load(std::memory_order_relaxed);
                while (bits < seen && !bound[c].compare_exchange_weak(seen, bits, std::memory_order_relaxed)) {}
            }
            round_visits.fetch_add(local_visits, std::memory_order_relaxed);
        });
        searches += n;
        visits += round_visits.load();
        for (std::uint32_t p = 0; p < n; ++p)
            if (found[p] < best[component[p]]) best[component[p]] = found[p];
        // Every component's shortest edge joins the forest; an edge two components both chose
        // is added once (the second find sees one root).
        std::vector<detail::MstEdge> chosen;
        for (std::uint32_t c = 0; c < n; ++c)
            if (component[c] == c) {
                if (best[c].lo == detail::no_cluster)
                    throw InputError(
                        "single linkage: a distance between observations overflows (coordinates too large)");
                chosen.push_back(best[c]);
            }
        std::sort(chosen.begin(), chosen.end());
        for (const detail::MstEdge& e : chosen) {
            const std::uint32_t a = find(e.lo), b = find(e.hi);
            if (a == b) continue;
            parent[std::max(a, b)] = std::min(a, b);
            edges.push_back(e);
            --components;
        }
    }
    if (config.stats) {
        config.stats->best_match_queries += searches;
        config.stats->nodes_visited += visits;
        config.stats->merges += n - 1;
    }
    std::sort(edges.begin(), edges.end());
    std::vector<detail::MatrixMerge> merges;
    merges.reserve(edges.size());
    for (const detail::MstEdge& e : edges) merges.push_back({e.lo, e.hi, e.length});
    return detail::tree_of_sorted_merges(n, std::move(merges));
}

} // namespace agglo
