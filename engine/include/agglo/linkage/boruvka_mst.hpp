#pragma once

#include <agglo/core/build_stats.hpp>
#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/lanes.hpp>
#include <agglo/core/point.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/linkage/detail/matrix_scan.hpp>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <numeric>
#include <type_traits>
#include <utility>
#include <vector>

namespace agglo {

/// Settings of BoruvkaMstBuilder.
struct BoruvkaMstBuilderConfig {
    std::uint32_t leaf_size = 0;      ///< points per k-d tree leaf; 0: 32 up to 3 coordinates, 64 up to 8, then 128
    parallel::Schedule schedule{256}; ///< points per task in each round's searches
    BuildStats* stats = nullptr;      ///< where to add work counters; null to skip
};

/// Single linkage of points under the Euclidean distance via Boruvka's minimum spanning tree
/// (Boruvka 1926; each component's shortest edge by branch and bound over a static k-d tree,
/// Bentley 1975; the dendrogram as Gower and Ross 1969). Exact: a strict edge order and pdist's
/// lengths, so tie-free rows equal SciPy's single linkage bit for bit. O(log n) rounds, each
/// searching only the points whose edge may be their component's shortest (about 2 searches per
/// point in all), leaves scanned eight points at a time; O(n) memory, fastest in few dimensions.
/// Each round in parallel in the caller's arena, the same tree for every schedule (DESIGN.md,
/// "Boruvka's tree under a shared bound"); reentrant.
struct BoruvkaMstBuilder {
    using Config = BoruvkaMstBuilderConfig;

    /// From the rows of `points` (a PointTable or PointRows; at least 1, finite coordinates).
    template <RowsOfPoints Points>
    [[nodiscard]] static ClusterTree build(const Points& points, const Config& config = {});

    /// The share of the points that a nearest-neighbour search of the build's k-d tree compares
    /// with the query, over a stride sample of `sample` rows: about what a round's search costs
    /// against a scan of all points, as in Prim's steps. High where the data fill their
    /// coordinates, low where they lie near few dimensions. The searches stop once the share
    /// passes `limit` (the value returned is then above it), so that a sample costs at most
    /// about limit x sample x n distances besides the O(n log n) tree. A count, not a time: the
    /// same points give the same share everywhere. One thread.
    template <RowsOfPoints Points>
    [[nodiscard]] static double search_share(const Points& points, std::size_t sample = 128, double limit = 1.0,
                                             const Config& config = {});
};

namespace detail {

/// A static k-d tree over the rows of points, split at the median of the widest axis. Laid out
/// for the searches' two inner loops: an inner node holds its two children's bounding boxes side
/// by side (both gaps in one pass of two-lane arithmetic), and a leaf its points' coordinates
/// axis by axis (eight points' sums in one pass from contiguous values). Built once,
/// O(n log n); read-only afterwards.
template <RowsOfPoints Points>
class StaticKdTree {
public:
    using Coordinate = std::remove_cvref_t<decltype(*std::declval<const Points&>().row(0))>;
    struct Node {
        std::uint32_t begin = 0, end = 0;  // range of positions (of order())
        std::uint32_t left = 0, right = 0; // children; 0 for a leaf (the root is node 0)
    };
    /// Points per block of a leaf scan; the columns end with this many values of padding, so that
    /// a block may read past a leaf's end (and ignore what it reads there).
    static constexpr std::uint32_t block_points = 8;

    /// Over `points`, which must outlive the tree.
    StaticKdTree(const Points& points, std::uint32_t leaf_size)
            : points_(points), dim_(points.dimension), order_(points.rows()) {
        std::iota(order_.begin(), order_.end(), 0u);
        nodes_.reserve(2 * (order_.size() / std::max<std::uint32_t>(1, leaf_size)) + 2);
        std::vector<double> bounds; // per node: lower corner, then upper corner
        split(points, bounds, 0, static_cast<std::uint32_t>(order_.size()), std::max<std::uint32_t>(1, leaf_size));
        columns_.resize(order_.size() * dim_ + block_points);
        child_bounds_.resize(nodes_.size() * 4 * dim_);
        for (std::size_t v = 0; v < nodes_.size(); ++v) {
            const Node& node = nodes_[v];
            if (node.left != 0) {
                double* out = &child_bounds_[v * 4 * dim_];
                const double* left = &bounds[std::size_t(node.left) * 2 * dim_];
                const double* right = &bounds[std::size_t(node.right) * 2 * dim_];
                for (std::size_t a = 0; a < dim_; ++a) {
                    out[4 * a + 0] = left[a];
                    out[4 * a + 1] = right[a];
                    out[4 * a + 2] = left[dim_ + a];
                    out[4 * a + 3] = right[dim_ + a];
                }
                continue;
            }
            const std::size_t m = node.end - node.begin;
            Coordinate* block = &columns_[std::size_t(node.begin) * dim_];
            for (std::size_t j = 0; j < m; ++j)
                for (std::size_t a = 0; a < dim_; ++a) block[a * m + j] = points.row(order_[node.begin + j])[a];
        }
    }
    [[nodiscard]] const std::vector<Node>& nodes() const { return nodes_; }
    /// The point at each position.
    [[nodiscard]] const std::vector<std::uint32_t>& order() const { return order_; }
    /// An inner node's children's bounds: per axis a, [4a] and [4a + 1] the left and right lower
    /// corners' coordinate a, [4a + 2] and [4a + 3] their upper corners'.
    [[nodiscard]] const double* child_bounds(std::size_t node) const { return &child_bounds_[node * 4 * dim_]; }
    /// A leaf's coordinates axis by axis: coordinate a of the point at position begin + j is at
    /// [a (end - begin) + j].
    [[nodiscard]] const Coordinate* columns(const Node& leaf) const {
        return &columns_[std::size_t(leaf.begin) * dim_];
    }
    /// The coordinates of the point at a position.
    [[nodiscard]] const Coordinate* at(std::uint32_t position) const { return points_.row(order_[position]); }
    [[nodiscard]] std::size_t dimension() const { return dim_; }

private:
    std::uint32_t split(const Points& points, std::vector<double>& bounds, std::uint32_t begin, std::uint32_t end,
                        std::uint32_t leaf_size) {
        const auto id = static_cast<std::uint32_t>(nodes_.size());
        nodes_.push_back({begin, end, 0, 0});
        bounds.resize(bounds.size() + 2 * dim_);
        double* lo = &bounds[std::size_t(id) * 2 * dim_];
        double* hi = lo + dim_;
        std::copy_n(points.row(order_[begin]), dim_, lo);
        std::copy_n(points.row(order_[begin]), dim_, hi);
        for (std::uint32_t k = begin + 1; k < end; ++k)
            for (std::size_t a = 0; a < dim_; ++a) {
                lo[a] = std::min(lo[a], double(points.row(order_[k])[a]));
                hi[a] = std::max(hi[a], double(points.row(order_[k])[a]));
            }
        if (end - begin <= leaf_size) return id;
        std::size_t axis = 0;
        for (std::size_t a = 1; a < dim_; ++a)
            if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
        if (!(hi[axis] > lo[axis])) return id; // copies of one point: a leaf
        const std::uint32_t middle = begin + (end - begin) / 2;
        std::nth_element(order_.begin() + begin, order_.begin() + middle, order_.begin() + end,
                         [&](std::uint32_t a, std::uint32_t b) {
                             const double pa = points.row(a)[axis], pb = points.row(b)[axis];
                             return pa < pb || (pa == pb && a < b);
                         });
        const std::uint32_t left = split(points, bounds, begin, middle, leaf_size);
        const std::uint32_t right = split(points, bounds, middle, end, leaf_size);
        nodes_[id].left = left;
        nodes_[id].right = right;
        return id;
    }

    const Points& points_;
    std::size_t dim_;
    std::vector<std::uint32_t> order_;
    std::vector<Node> nodes_;
    std::vector<Coordinate> columns_;  // by leaf, axis after axis
    std::vector<double> child_bounds_; // by inner node
};

/// The squared gaps from p to an inner node's two children (StaticKdTree::child_bounds), each
/// summed as pdist_euclidean sums: for every point q in a box each rounded |q_k - p_k| is at
/// least the rounded gap, so the sum is <= the one whose sqrt is euclidean(p, q).
template <class T>
std::pair<double, double> squared_child_gaps(const T* p, const double* bounds, std::size_t dim) {
    DoublePair sum = {};
    for (std::size_t k = 0; k < dim; ++k) {
        const DoublePair x = both_lanes(double(p[k]));
        // lo - x where x is below, x - hi where above, 0 inside (both differences negative).
        const DoublePair gap =
            max_lanes(max_lanes(load_pair(bounds + 4 * k) - x, x - load_pair(bounds + 4 * k + 2)), DoublePair{});
        sum += gap * gap;
    }
    return {double(sum[0]), double(sum[1])};
}

/// The squared distances from p to `Lanes` consecutive points of a leaf's columns (`columns`
/// at the first, `stride` the leaf's size), each summed over the axes in pdist's order, so
/// their bits: the lanes add side by side, in independent chains.
template <std::size_t Lanes, class T, class C>
void squared_distances_to_columns(const T* p, const C* columns, std::size_t stride, std::size_t dim,
                                  double (&out)[Lanes]) {
    static_assert(Lanes % 2 == 0);
    DoublePair sum[Lanes / 2] = {};
    for (std::size_t k = 0; k < dim; ++k) {
        const DoublePair x = both_lanes(double(p[k]));
        const C* column = columns + k * stride;
        for (std::size_t l = 0; l < Lanes / 2; ++l) {
            const DoublePair diff = x - load_pair(column + 2 * l);
            sum[l] += diff * diff;
        }
    }
    for (std::size_t l = 0; l < Lanes; ++l) out[l] = sum[l / 2][int(l % 2)];
}

/// A sum of squares above which sqrt(sum) > length for certain, so that searches compare sums
/// and take no root (DESIGN.md, "Boruvka's tree under a shared bound"). Infinite for an infinite
/// length; for lengths whose square would not be a normal number, a looser threshold.
inline double beyond_squared(double length) {
    if (length < 0x1p-500) return 0x1p-1000;
    return length * length * (1 + 0x1p-48);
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
    [[nodiscard]] std::uint32_t other(std::uint32_t end) const { return lo == end ? hi : lo; }
};

/// Of each subtree of `tree`, its points' one component, or no_cluster where they span several
/// (`component` by position). Children come after their parent, so a reverse pass sees them first.
template <class Tree>
void subtree_components(const Tree& tree, const std::vector<std::uint32_t>& component,
                        std::vector<std::uint32_t>& node_component) {
    const auto& nodes = tree.nodes();
    for (std::size_t v = nodes.size(); v-- > 0;) {
        const auto& node = nodes[v];
        if (node.left == 0) {
            std::uint32_t c = component[node.begin];
            for (std::uint32_t k = node.begin + 1; k < node.end && c != no_cluster; ++k)
                if (component[k] != c) c = no_cluster;
            node_component[v] = c;
        } else {
            const std::uint32_t a = node_component[node.left], b = node_component[node.right];
            node_component[v] = a == b ? a : no_cluster;
        }
    }
}

/// What a search did: nodes visited, points whose distance it summed.
struct SearchWork {
    std::uint64_t nodes = 0, points = 0;
};

/// Lowers `mine` to the shortest edge out of the component c of the point at `position`
/// (`component` by position), by a branch-and-bound search of `tree` that skips subtrees wholly
/// in c and boxes or points farther than mine or c's shared `bound` (bits of a length). Dim is
/// the tree's dimension where known at compile time, else 0.
template <std::size_t Dim, class Tree>
SearchWork shortest_edge_out(const Tree& tree, std::uint32_t position, const std::vector<std::uint32_t>& component,
                             const std::vector<std::uint32_t>& node_component, const std::atomic<std::uint64_t>& bound,
                             MstEdge& mine, std::vector<std::pair<std::uint32_t, double>>& stack) {
    const auto& nodes = tree.nodes();
    const std::size_t dim = Dim != 0 ? Dim : tree.dimension();
    const std::uint32_t c = component[position];
    const std::uint32_t p = tree.order()[position];
    const auto* x = tree.at(position);
    const auto beyond = [&] {
        return beyond_squared(std::min(mine.length, std::bit_cast<double>(bound.load(std::memory_order_relaxed))));
    };
    SearchWork work;
    stack.assign(1, {0u, 0.0});
    while (!stack.empty()) {
        const auto [v, gap] = stack.back();
        stack.pop_back();
        ++work.nodes;
        if (node_component[v] == c) continue;
        double limit = beyond();
        if (gap > limit) continue;
        const auto& node = nodes[v];
        if (node.left == 0) {
            // Blocks of consecutive points, skipped where all are in c.
            constexpr std::uint32_t lanes = Tree::block_points;
            const auto* columns = tree.columns(node);
            const std::uint32_t m = node.end - node.begin;
            for (std::uint32_t j = node.begin; j < node.end; j += lanes) {
                const std::uint32_t count = std::min(lanes, node.end - j);
                std::uint32_t others = 0;
                for (std::uint32_t l = 0; l < count; ++l) others += component[j + l] != c;
                if (others == 0) continue;
                work.points += others;
                double sum[lanes];
                squared_distances_to_columns(x, columns + (j - node.begin), m, dim, sum);
                // Rarely is any lane near enough: one branch for the block.
                std::uint32_t near = 0;
                for (std::uint32_t l = 0; l < lanes; ++l) near |= std::uint32_t(!(sum[l] > limit)) << l;
                for (near &= (1u << count) - 1; near != 0; near &= near - 1) {
                    const auto l = std::uint32_t(std::countr_zero(near));
                    if (component[j + l] == c) continue;
                    const std::uint32_t q = tree.order()[j + l];
                    const MstEdge e{std::sqrt(sum[l]), std::min(p, q), std::max(p, q)};
                    if (e < mine) {
                        mine = e;
                        limit = beyond();
                    }
                }
            }
            continue;
        }
        // Nearer child last, so it is searched first.
        const auto [gl, gr] = squared_child_gaps(x, tree.child_bounds(v), dim);
        const auto [near, far] = gl <= gr ? std::pair{node.left, node.right} : std::pair{node.right, node.left};
        const auto [near_gap, far_gap] = gl <= gr ? std::pair{gl, gr} : std::pair{gr, gl};
        if (!(far_gap > limit)) stack.emplace_back(far, far_gap);
        if (!(near_gap > limit)) stack.emplace_back(near, near_gap);
    }
    return work;
}

/// shortest_edge_out, compiled for the tree's dimension up to 8 (unrolled loops).
template <class Tree>
SearchWork shortest_edge_out(const Tree& tree, std::uint32_t position, const std::vector<std::uint32_t>& component,
                             const std::vector<std::uint32_t>& node_component, const std::atomic<std::uint64_t>& bound,
                             MstEdge& mine, std::vector<std::pair<std::uint32_t, double>>& stack) {
    const auto in = [&]<std::size_t Dim>(std::integral_constant<std::size_t, Dim>) {
        return shortest_edge_out<Dim>(tree, position, component, node_component, bound, mine, stack);
    };
    switch (tree.dimension()) {
    case 1: return in(std::integral_constant<std::size_t, 1>{});
    case 2: return in(std::integral_constant<std::size_t, 2>{});
    case 3: return in(std::integral_constant<std::size_t, 3>{});
    case 4: return in(std::integral_constant<std::size_t, 4>{});
    case 5: return in(std::integral_constant<std::size_t, 5>{});
    case 6: return in(std::integral_constant<std::size_t, 6>{});
    case 7: return in(std::integral_constant<std::size_t, 7>{});
    case 8: return in(std::integral_constant<std::size_t, 8>{});
    default: return in(std::integral_constant<std::size_t, 0>{});
    }
}

/// Points per leaf: leaves are scanned eight points at a time, cheaply, so they are large, and
/// larger the more the boxes overlap (DESIGN.md, "The automatic linkage builder").
inline std::uint32_t boruvka_leaf_size(std::uint32_t configured, std::size_t dimension) {
    if (configured != 0) return configured;
    return dimension <= 3 ? 32 : dimension <= 8 ? 64 : 128;
}

} // namespace detail

template <RowsOfPoints Points>
ClusterTree BoruvkaMstBuilder::build(const Points& points, const Config& config) {
    const std::size_t n = points.rows();
    check_element_count(n);
    if (n == 1) return ClusterTree{{ClusterNode{}}};
    const detail::StaticKdTree<Points> tree(points, detail::boruvka_leaf_size(config.leaf_size, points.dimension));
    const auto& order = tree.order();
    const auto& nodes = tree.nodes();
    std::vector<std::uint32_t> parent(n); // union-find over points; a component is named by its root
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    std::vector<std::uint32_t> component(n); // root of the point at each position, frozen for a round
    std::vector<std::uint32_t> node_component(nodes.size());
    std::vector<std::atomic<std::uint64_t>> bound(n); // per component: bits of its best length so far
    // By position, what the searches so far know of the point's shortest edge out of its
    // component: found, an edge out of it (while its far end stays outside), the shortest where
    // exact; a length it is never below. Components only grow, so each stays true until the point
    // is searched again (DESIGN.md, "Boruvka's tree under a shared bound").
    std::vector<detail::MstEdge> found(n), best(n), edges;
    std::vector<std::uint8_t> exact(n, 0);
    std::vector<double> at_least(n, 0.0);
    edges.reserve(n - 1);
    std::uint64_t searches = 0, visits = 0, evaluations = 0;
    std::size_t components = n;
    // Lengths are non-negative, so their bit patterns order as they do.
    const auto lower_bound_to = [&](std::uint32_t c, double length) {
        const std::uint64_t bits = std::bit_cast<std::uint64_t>(length);
        std::uint64_t seen = bound[c].load(std::memory_order_relaxed);
        while (bits < seen && !bound[c].compare_exchange_weak(seen, bits, std::memory_order_relaxed)) {}
    };
    std::vector<std::uint32_t> root_of(n); // root of each point, frozen for a round
    const auto still_out = [&](std::uint32_t k) {
        return found[k].lo != detail::no_cluster && root_of[found[k].other(order[k])] != component[k];
    };
    while (components > 1) {
        for (std::uint32_t i = 0; i < n; ++i) root_of[i] = find(i);
        for (std::uint32_t k = 0; k < n; ++k) component[k] = root_of[order[k]];
        detail::subtree_components(tree, component, node_component);
        for (std::size_t c = 0; c < n; ++c) {
            bound[c].store(std::bit_cast<std::uint64_t>(std::numeric_limits<double>::infinity()),
                           std::memory_order_relaxed);
            best[c] = {};
        }
        // The exact edges that still leave their component first: they need no search, and they
        // lower the shared bounds that the searches prune with.
        parallel::for_chunks(0, n, config.schedule, [&](std::size_t first, std::size_t last) {
            for (std::size_t k = first; k < last; ++k)
                if (exact[k] && still_out(std::uint32_t(k))) lower_bound_to(component[k], found[k].length);
        });
        // Then every other point whose edge may be shorter than its component's bound, in k-d
        // order, so that a task's points share components and bounds.
        std::atomic<std::uint64_t> round_searches{0}, round_visits{0}, round_evaluations{0};
        parallel::for_chunks(0, n, config.schedule, [&](std::size_t first, std::size_t last) {
            std::vector<std::pair<std::uint32_t, double>> stack;
            std::uint64_t local_searches = 0, local_visits = 0, local_evaluations = 0;
            for (std::size_t k = first; k < last; ++k) {
                const auto position = std::uint32_t(k);
                const bool out = still_out(position);
                if (exact[k] && out) continue;
                const std::uint32_t c = component[k];
                if (at_least[k] > std::bit_cast<double>(bound[c].load(std::memory_order_relaxed))) continue;
                detail::MstEdge mine = out ? found[k] : detail::MstEdge{};
                const detail::SearchWork work =
                    detail::shortest_edge_out(tree, position, component, node_component, bound[c], mine, stack);
                local_visits += work.nodes;
                local_evaluations += work.points;
                ++local_searches;
                // The search pruned at no less than min(mine, the bound now): below mine, it
                // may have missed a shorter edge, but none shorter than the bound.
                const double now = std::bit_cast<double>(bound[c].load(std::memory_order_relaxed));
                exact[k] = !(now < mine.length);
                at_least[k] = exact[k] ? mine.length : std::max(at_least[k], now);
                found[k] = mine;
                lower_bound_to(c, mine.length);
            }
            round_searches.fetch_add(local_searches, std::memory_order_relaxed);
            round_visits.fetch_add(local_visits, std::memory_order_relaxed);
            round_evaluations.fetch_add(local_evaluations, std::memory_order_relaxed);
        });
        searches += round_searches.load();
        visits += round_visits.load();
        evaluations += round_evaluations.load();
        for (std::uint32_t k = 0; k < n; ++k)
            if (still_out(k) && found[k] < best[component[k]]) best[component[k]] = found[k];
        // Every component's shortest edge joins the forest; an edge two components both chose
        // is added once (the second find sees one root).
        std::vector<detail::MstEdge> chosen;
        for (std::uint32_t c = 0; c < n; ++c)
            if (root_of[c] == c) {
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
        config.stats->distance_evaluations += evaluations;
        config.stats->merges += n - 1;
    }
    std::sort(edges.begin(), edges.end());
    std::vector<detail::MatrixMerge> merges;
    merges.reserve(edges.size());
    for (const detail::MstEdge& e : edges) merges.push_back({e.lo, e.hi, e.length});
    return detail::tree_of_sorted_merges(n, std::move(merges));
}

template <RowsOfPoints Points>
double BoruvkaMstBuilder::search_share(const Points& points, std::size_t sample, double limit, const Config& config) {
    const std::size_t n = points.rows();
    if (n < 2 || sample == 0) return 0.0;
    const detail::StaticKdTree<Points> tree(points, detail::boruvka_leaf_size(config.leaf_size, points.dimension));
    // Boruvka's first round: every point a component of its own (named by its position).
    std::vector<std::uint32_t> component(n), node_component(tree.nodes().size());
    std::iota(component.begin(), component.end(), 0u);
    detail::subtree_components(tree, component, node_component);
    const std::atomic<std::uint64_t> unbounded{std::bit_cast<std::uint64_t>(std::numeric_limits<double>::infinity())};
    std::vector<std::pair<std::uint32_t, double>> stack;
    std::uint64_t compared = 0;
    const std::size_t taken = std::min(sample, n);
    const double all = double(taken) * double(n - 1);
    for (std::size_t i = 0; i < taken && !(double(compared) > limit * all); ++i) {
        detail::MstEdge mine;
        compared += detail::shortest_edge_out(tree, std::uint32_t(i * n / taken), component, node_component, unbounded,
                                              mine, stack)
                        .points;
    }
    return double(compared) / all;
}

} // namespace agglo
