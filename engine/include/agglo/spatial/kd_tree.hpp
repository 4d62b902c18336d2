#pragma once
// Dynamic k-d tree over cluster keys with exact branch-and-bound best-match search.

#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/dissimilarity/concept.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace agglo {

/// The range of the k-d keys of a set of clusters, per axis, in double; exact (min and max), so
/// the order in which clusters are added or ranges joined does not matter.
template <Dissimilarity D>
struct KeyRange {
    static constexpr std::size_t dims = D::key_dimension;
    std::array<double, dims> lower = filled(std::numeric_limits<double>::infinity());
    std::array<double, dims> upper = filled(-std::numeric_limits<double>::infinity());

    void add(const typename D::Summary& summary) {
        for (std::size_t k = 0; k < dims; ++k) {
            const double v = double(D::key(summary, k));
            lower[k] = std::min(lower[k], v);
            upper[k] = std::max(upper[k], v);
        }
    }
    void join(const KeyRange& other) {
        for (std::size_t k = 0; k < dims; ++k) {
            lower[k] = std::min(lower[k], other.lower[k]);
            upper[k] = std::max(upper[k], other.upper[k]);
        }
    }
    /// The axis of the widest range, the lowest on ties: where a median cut splits.
    [[nodiscard]] std::size_t widest_axis() const {
        std::array<double, dims> spread;
        for (std::size_t k = 0; k < dims; ++k) spread[k] = upper[k] - lower[k];
        return largest_axis(spread, dims);
    }

private:
    static std::array<double, dims> filled(double v) {
        std::array<double, dims> a;
        a.fill(v);
        return a;
    }
};

/// Tuning of the k-d tree; every builder that searches one forwards these.
struct KdTreeConfig {
    std::uint32_t leaf_size = 16;  ///< entries per leaf at (re)build time
    double rebuild_fraction = 0.5; ///< rebuild once live entries drop below this share of the last build
};

/// A dynamic k-d tree over the keys of active clusters, after Walter et al. (RT 2008, Sec. 3.1):
/// median splits on the widest key axis, leaves holding the cluster summaries, and per node the
/// policy's NodeBound and the smallest element below it. best_match(q) is the minimum over the
/// other clusters in the strict pair order (core/pair_order.hpp) by branch and bound (search());
/// the bounds are exact in floating point, so the answer equals a brute-force scan, ties
/// included. Deletion is eager (cluster -> leaf map, leaf compacted, bounds refitted), and the
/// tree rebuilds once it has shrunk below rebuild_fraction of its size (CONTRIBUTING.md, "The
/// k-d tree"). Build O(n log n); insert and remove O(depth + leaf); a query typically visits
/// O(log n) nodes. Const queries may run concurrently; mutation may not, but build() given a
/// parallel::Schedule parallelises internally in the caller's arena, with the same result.
template <Dissimilarity D>
class KdTree {
public:
    using Summary = typename D::Summary;
    using Scalar = typename D::Scalar;
    using NodeBound = typename D::NodeBound;
    using Key = std::remove_cvref_t<decltype(D::key(std::declval<const Summary&>(), 0))>; ///< exact type of a key
    using Metric = D;
    /// best_match is exact (a nearest-neighbour chain needs no other check).
    static constexpr bool exact_best_match = true;

    struct Entry {
        Summary summary;
        std::uint32_t id;          ///< cluster id (node index of the output tree)
        std::uint32_t min_element; ///< smallest element index in the cluster: the tie key
    };

    /// `capacity`: one more than the largest cluster id that will ever be inserted.
    explicit KdTree(std::size_t capacity, KdTreeConfig config = {}) : config_(config), leaf_of_(capacity, no_leaf) {
        if (config_.leaf_size == 0) throw InputError("KdTreeConfig::leaf_size must be at least 1");
    }

    /// Replaces the content with `entries`, partitioned in place; in parallel when `schedule`
    /// is given. Deterministic: the same entries give the same tree, whatever the thread count.
    void build(std::vector<Entry> entries, const parallel::Schedule* schedule = nullptr) {
        if (entries.size() > std::size_t(no_leaf)) throw InputError("k-d tree: too many entries");
        pool_ = std::move(entries);
        built_size_ = pool_.size();
        live_ = pool_.size();
        nodes_.assign(pool_.empty() ? 0 : subtree_nodes(pool_.size()), Node{});
        leaves_.assign((nodes_.size() + 1) / 2, Leaf{});
        if (pool_.empty()) return;
        build_node({0, pool_.size(), 0, 0, no_node_index}, schedule);
    }

    [[nodiscard]] std::size_t size() const { return live_; }

    /// Leaf holding cluster `id` (leaves are numbered in the build's spatial pre-order, so
    /// sorting clusters by leaf groups neighbours), or a value above every leaf if absent.
    [[nodiscard]] std::uint32_t leaf_of(std::uint32_t id) const { return leaf_of_[id]; }

    [[nodiscard]] bool contains(std::uint32_t id) const { return id < leaf_of_.size() && leaf_of_[id] != no_leaf; }

    /// The entry of cluster `id`, which must be in the tree: O(leaf size).
    [[nodiscard]] const Entry& entry(std::uint32_t id) const {
        if (!contains(id)) throw InternalError("k-d tree: no entry for cluster " + std::to_string(id));
        const Leaf& leaf = leaves_[leaf_of_[id]];
        for (const Entry& e : pooled(leaf))
            if (e.id == id) return e;
        for (const Entry& e : leaf.overflow)
            if (e.id == id) return e;
        throw InternalError("k-d tree: leaf map out of date for cluster " + std::to_string(id));
    }

    /// Adds a cluster. Its id must not be in the tree.
    void insert(const Entry& entry) {
        if (nodes_.empty()) {
            build({entry});
            return;
        }
        std::uint32_t n = 0;
        for (;;) {
            Node& node = nodes_[n];
            widen(node, entry);
            if (node.is_leaf) break;
            n = child_for(node, n, entry.summary);
        }
        leaf_of_[entry.id] = nodes_[n].leaf_or_right;
        push(leaves_[nodes_[n].leaf_or_right], entry);
        ++live_;
    }

    /// Removes a cluster that is in the tree; rebuilds when the tree has shrunk enough.
    void remove(std::uint32_t id, BuildStats* stats = nullptr) {
        const std::uint32_t leaf_index = leaf_of_[id];
        if (leaf_index == no_leaf) throw InternalError("k-d tree: removing a cluster it does not hold");
        Leaf& leaf = leaves_[leaf_index];
        erase(leaf, id);
        leaf_of_[id] = no_leaf;
        --live_;
        refit_leaf(leaf.node);
        for (std::uint32_t n = nodes_[leaf.node].parent; n != no_node_index; n = nodes_[n].parent) refit_internal(n);
        if (live_ > 0 && double(live_) < config_.rebuild_fraction * double(built_size_)) {
            if (stats) ++stats->rebuilds;
            rebuild();
        }
    }

    /// Best partner of the cluster `query_id` with summary `query` among the other clusters in
    /// the tree, in the strict pair order; not found() when the tree holds no other cluster.
    /// `first_guess`, another cluster in the tree (or null), is the first candidate: a close one
    /// prunes from the root on, and any gives the same answer (CONTRIBUTING.md, "The k-d tree").
    /// Flattened (everything it calls inlined, the policy's distance and lower_bound included):
    /// in a translation unit that also holds the parallel builders, GCC's inline-unit-growth
    /// limit would otherwise leave them out of line.
    [[nodiscard]] [[gnu::flatten]] Candidate<Scalar> best_match(std::uint32_t query_id, const Summary& query,
                                                                BuildStats* stats = nullptr,
                                                                const Entry* first_guess = nullptr) const {
        // The result set of the search: the best candidate so far, improved leaf by leaf.
        struct BestMatch {
            const KdTree& tree;
            const Summary& query;
            std::uint32_t query_id;
            std::uint32_t guess_id; ///< evaluated before the search: not again
            Candidate<Scalar> best{};
            std::uint64_t evaluations = 0;

            [[nodiscard]] const Candidate<Scalar>& to_beat() const { return best; }
            [[nodiscard]] bool done() const { return false; }
            void leaf(std::uint32_t index) {
                const Leaf& leaf = tree.leaves_[index];
                scan(tree.pooled(leaf));
                scan(leaf.overflow);
            }
            void scan(std::span<const Entry> entries) {
                for (const Entry& e : entries) {
                    if (e.id == query_id || e.id == guess_id) continue;
                    ++evaluations;
                    const Candidate<Scalar> c{D::distance(query, e.summary), e.min_element, e.id};
                    if (c.better_than(best)) best = c;
                }
            }
        } results{*this, query, query_id, first_guess ? first_guess->id : query_id};
        if (nodes_.empty() || nodes_[0].live == 0) return results.best;
        if (first_guess && first_guess->id != query_id) {
            ++results.evaluations;
            results.best = {D::distance(query, first_guess->summary), first_guess->min_element, first_guess->id};
        }
        const std::uint64_t visited = search(nodes_, query, results);
        if (stats) {
            ++stats->best_match_queries;
            stats->nodes_visited += visited;
            stats->distance_evaluations += results.evaluations;
        }
        return results.best;
    }

    /// A frozen copy of the node bounds, without the entries: with the entries the tree held when
    /// it was taken, which the caller keeps (named by their position in for_each order then), it
    /// answers whether one of them could beat a candidate -- and so whether any union of them
    /// could (CONTRIBUTING.md, "Why every merge is a greedy merge") -- while the tree itself goes
    /// on changing: the parallel builder guards its parts' borders with it. O(nodes) to take;
    /// const queries may run concurrently.
    class Bounds;

    [[nodiscard]] Bounds bounds() const;

    /// Calls f(entry) for every live entry, in leaf order.
    template <class F>
    void for_each(F&& f) const {
        for (const Leaf& leaf : leaves_) {
            for (const Entry& e : pooled(leaf)) f(e);
            for (const Entry& e : leaf.overflow) f(e);
        }
    }

private:
    struct Node;

    /// The one branch-and-bound descent, over a live tree's nodes or a frozen copy of them, for
    /// a result set R: r.to_beat() is the candidate a cluster must beat in the strict pair order,
    /// r.leaf(index) is called for each leaf that could hold one, r.done() ends the search. A
    /// node is skipped when its (lower bound, smallest element) does not beat r.to_beat(); of
    /// two children the one with the better pair is searched first, so under ties (equal
    /// bounds) the smaller element is, which then prunes the other. Returns the nodes visited.
    /// Always inlined into its caller, so that the result set's candidate stays in registers.
    template <class R>
    [[gnu::always_inline]] static std::uint64_t search(const std::vector<Node>& nodes, const Summary& query, R& r);

    static constexpr std::uint32_t no_leaf = 0xffffffffu;
    static constexpr std::uint32_t no_node_index = 0xffffffffu;
    static constexpr std::size_t max_depth = 64;
    static constexpr std::size_t parallel_build_cutoff = 4096; ///< smaller subtrees build in one task

    /// Nodes are stored in pre-order: an internal node's left child is the next node.
    struct Node {
        NodeBound bound{};
        Key split{}; ///< keys below go left
        std::uint32_t min_element = 0;
        std::uint32_t live = 0;
        std::uint32_t parent = no_node_index;
        std::uint32_t leaf_or_right = no_leaf; ///< index into leaves_ for a leaf, else the right child
        std::uint8_t axis = 0;
        bool is_leaf = false;
    };
    struct Leaf {
        std::uint32_t begin = 0;    ///< first pool slot owned
        std::uint32_t count = 0;    ///< live entries in pool_[begin, begin + count)
        std::uint32_t capacity = 0; ///< pool slots owned
        std::uint32_t node = 0;
        std::vector<Entry> overflow; ///< inserted entries beyond the owned slots
    };

    [[nodiscard]] std::span<const Entry> pooled(const Leaf& leaf) const {
        return {pool_.data() + leaf.begin, leaf.count};
    }

    void push(Leaf& leaf, const Entry& entry) {
        if (leaf.count < leaf.capacity) pool_[leaf.begin + leaf.count++] = entry;
        else leaf.overflow.push_back(entry);
    }

    /// Removes cluster `id` from `leaf`, keeping the owned slots filled first.
    void erase(Leaf& leaf, std::uint32_t id) {
        Entry* const slots = pool_.data() + leaf.begin;
        for (std::uint32_t i = 0; i < leaf.count; ++i) {
            if (slots[i].id != id) continue;
            slots[i] = slots[leaf.count - 1];
            if (leaf.overflow.empty()) {
                --leaf.count;
            } else {
                slots[leaf.count - 1] = leaf.overflow.back();
                leaf.overflow.pop_back();
            }
            return;
        }
        auto it = std::find_if(leaf.overflow.begin(), leaf.overflow.end(), [id](const Entry& e) { return e.id == id; });
        if (it == leaf.overflow.end())
            throw InternalError("k-d tree: leaf map out of date for cluster " + std::to_string(id));
        *it = leaf.overflow.back();
        leaf.overflow.pop_back();
    }

    [[nodiscard]] std::uint32_t child_for(const Node& node, std::uint32_t n, const Summary& summary) const {
        return double(D::key(summary, node.axis)) < double(node.split) ? n + 1 : node.leaf_or_right;
    }

    static void widen(Node& node, const Entry& e) {
        node.bound = node.live > 0 ? D::join(node.bound, D::bound(e.summary)) : D::bound(e.summary);
        node.min_element = node.live > 0 ? std::min(node.min_element, e.min_element) : e.min_element;
        ++node.live;
    }

    void refit_leaf(std::uint32_t n) {
        Node& node = nodes_[n];
        node.live = 0;
        const Leaf& leaf = leaves_[node.leaf_or_right];
        for (const Entry& e : pooled(leaf)) widen(node, e);
        for (const Entry& e : leaf.overflow) widen(node, e);
    }

    void refit_internal(std::uint32_t n) {
        Node& node = nodes_[n];
        const Node& l = nodes_[n + 1];
        const Node& r = nodes_[node.leaf_or_right];
        node.live = l.live + r.live;
        if (l.live > 0 && r.live > 0) {
            node.bound = D::join(l.bound, r.bound);
            node.min_element = std::min(l.min_element, r.min_element);
        } else if (l.live > 0 || r.live > 0) {
            const Node& only = l.live > 0 ? l : r;
            node.bound = only.bound;
            node.min_element = only.min_element;
        }
    }

    /// Rebuilds over the entries still mapped to a leaf, compacting the pool in place: leaves
    /// own increasing pool ranges, so every live entry moves down or stays.
    void rebuild() {
        std::vector<Entry> spilled;
        std::size_t kept = 0;
        for (Leaf& leaf : leaves_) {
            for (std::uint32_t i = 0; i < leaf.count; ++i) {
                const Entry& e = pool_[leaf.begin + i];
                if (leaf_of_[e.id] != no_leaf) pool_[kept++] = e;
            }
            for (const Entry& e : leaf.overflow)
                if (leaf_of_[e.id] != no_leaf) spilled.push_back(e);
        }
        leaves_.clear();
        pool_.resize(kept);
        pool_.insert(pool_.end(), spilled.begin(), spilled.end());
        build(std::move(pool_));
    }

    /// Node count of the subtree built over m entries: the median split makes the sizes of one
    /// level take at most two adjacent values, so O(log m) per call. Lets the parallel build
    /// place every node and leaf at a precomputed index.
    [[nodiscard]] std::size_t subtree_nodes(std::size_t m) const {
        std::size_t total = 0, small = m, count_small = 1, count_large = 0; // sizes small, small+1
        while (count_small + count_large > 0) {
            total += count_small + count_large;
            const std::size_t half = small / 2;
            std::size_t next_small = 0, next_large = 0;
            auto split = [&](std::size_t size, std::size_t count) {
                if (count == 0 || size <= config_.leaf_size) return;
                for (std::size_t child : {size / 2, size - size / 2})
                    (child == half ? next_small : next_large) += count;
            };
            split(small, count_small);
            split(small + 1, count_large);
            small = half;
            count_small = next_small;
            count_large = next_large;
        }
        return total;
    }

    struct Placement {
        std::size_t begin, end;
        std::uint32_t node, leaf, parent;
    };

    void build_node(const Placement& at, const parallel::Schedule* schedule) {
        std::vector<Entry>& entries = pool_;
        Node& node = nodes_[at.node];
        node.parent = at.parent;
        const std::size_t count = at.end - at.begin;
        if (count <= config_.leaf_size) {
            node.is_leaf = true;
            node.leaf_or_right = at.leaf;
            Leaf& leaf = leaves_[at.leaf];
            leaf.node = at.node;
            leaf.begin = static_cast<std::uint32_t>(at.begin);
            leaf.count = leaf.capacity = static_cast<std::uint32_t>(count);
            for (const Entry& e : pooled(leaf)) leaf_of_[e.id] = at.leaf;
            refit_leaf(at.node);
            return;
        }
        KeyRange<D> range;
        for (std::size_t i = at.begin; i < at.end; ++i) range.add(entries[i].summary);
        const std::size_t axis = range.widest_axis();
        const std::size_t mid = at.begin + count / 2;
        auto key_less = [axis](const Entry& a, const Entry& b) {
            const double ka = double(D::key(a.summary, axis)), kb = double(D::key(b.summary, axis));
            return ka < kb || (ka == kb && a.id < b.id);
        };
        std::nth_element(entries.begin() + std::ptrdiff_t(at.begin), entries.begin() + std::ptrdiff_t(mid),
                         entries.begin() + std::ptrdiff_t(at.end), key_less);
        node.axis = static_cast<std::uint8_t>(axis);
        node.split = D::key(entries[mid].summary, axis);
        const std::size_t left_nodes = subtree_nodes(mid - at.begin);
        node.leaf_or_right = static_cast<std::uint32_t>(at.node + 1 + left_nodes);
        const Placement left{at.begin, mid, at.node + 1, at.leaf, at.node};
        const Placement right{mid, at.end, node.leaf_or_right,
                              static_cast<std::uint32_t>(at.leaf + (left_nodes + 1) / 2), at.node};
        if (schedule && count > parallel_build_cutoff)
            parallel::invoke([&] { build_node(left, schedule); }, [&] { build_node(right, schedule); });
        else {
            build_node(left, schedule);
            build_node(right, schedule);
        }
        refit_internal(at.node);
    }

    KdTreeConfig config_;
    std::vector<Entry> pool_; ///< every entry, each leaf's owned slots contiguous, in leaf order
    std::vector<Node> nodes_;
    std::vector<Leaf> leaves_;
    std::vector<std::uint32_t> leaf_of_;
    std::size_t built_size_ = 0;
    std::size_t live_ = 0;
};

template <Dissimilarity D>
class KdTree<D>::Bounds {
public:
    Bounds() = default;

    /// True when a frozen entry beats `best` in the strict pair order: `beats(k)` says whether
    /// the k-th one (for_each order when the copy was taken) does. Nodes are skipped by the same
    /// rule as in best_match, so only leaves that could hold a winner are asked about; flattened
    /// as best_match is.
    template <class Beats>
    [[nodiscard]] [[gnu::flatten]] bool may_hold_better(const Summary& query, const Candidate<Scalar>& best,
                                                        Beats&& beats) const {
        // The result set of the search: a fixed candidate to beat, done at the first that does.
        struct Beaten {
            const Bounds& frozen;
            const Candidate<Scalar>& best;
            Beats& beats;
            bool found = false;

            [[nodiscard]] const Candidate<Scalar>& to_beat() const { return best; }
            [[nodiscard]] bool done() const { return found; }
            void leaf(std::uint32_t index) {
                for (std::uint32_t k = frozen.first_[index], end = frozen.first_[index + 1]; k < end && !found; ++k)
                    found = beats(k);
            }
        } results{*this, best, beats};
        (void)search(nodes_, query, results);
        return results.found;
    }

private:
    friend class KdTree;
    std::vector<Node> nodes_;
    std::vector<std::uint32_t> first_; ///< per leaf, the for_each position of its first entry; one more at the end
};

template <Dissimilarity D>
template <class R>
[[gnu::always_inline]] inline std::uint64_t KdTree<D>::search(const std::vector<Node>& nodes, const Summary& query,
                                                              R& r) {
    if (nodes.empty() || nodes[0].live == 0) return 0;
    struct Pending {
        std::uint32_t node;
        Scalar bound;
    };
    // Depth is bounded by the median build (log2 n levels) and inserts never deepen it.
    std::array<Pending, 2 * max_depth + 2> stack;
    std::size_t top = 0;
    stack[top++] = {0, D::lower_bound(query, nodes[0].bound)};
    std::uint64_t visited = 0;
    while (top > 0 && !r.done()) {
        const Pending p = stack[--top];
        const Node& node = nodes[p.node];
        if (!Candidate<Scalar>{p.bound, node.min_element}.better_than(r.to_beat())) continue;
        ++visited;
        if (node.is_leaf) {
            r.leaf(node.leaf_or_right);
            continue;
        }
        const std::uint32_t left = p.node + 1, right = node.leaf_or_right;
        Pending near{left, Scalar{}}, far{right, Scalar{}};
        const bool left_live = nodes[left].live > 0, right_live = nodes[right].live > 0;
        if (left_live) near.bound = D::lower_bound(query, nodes[left].bound);
        if (right_live) far.bound = D::lower_bound(query, nodes[right].bound);
        if (!left_live) near = far;
        else if (right_live && Candidate<Scalar>{far.bound, nodes[right].min_element}.better_than(
                                   near.bound, nodes[left].min_element))
            std::swap(near, far);
        if (left_live && right_live) stack[top++] = far;
        if (left_live || right_live) stack[top++] = near;
    }
    return visited;
}

template <Dissimilarity D>
typename KdTree<D>::Bounds KdTree<D>::bounds() const {
    Bounds frozen;
    frozen.nodes_ = nodes_;
    frozen.first_.resize(leaves_.size() + 1);
    std::uint32_t position = 0;
    for (std::size_t i = 0; i < leaves_.size(); ++i) {
        frozen.first_[i] = position;
        position += leaves_[i].count + static_cast<std::uint32_t>(leaves_[i].overflow.size());
    }
    frozen.first_[leaves_.size()] = position;
    return frozen;
}

} // namespace agglo
