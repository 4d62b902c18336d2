#pragma once
// Dynamic k-d tree over cluster keys with exact branch-and-bound best-match search.

#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/float.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/core/select.hpp>
#include <agglo/dissimilarity/concept.hpp>

#include <algorithm>
#include <array>
#include <concepts>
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
        for (std::size_t k = 0; k < dims; ++k) add(k, double(D::key(summary, k)));
    }
    /// A cluster given by its keys, computed before.
    template <class Key>
    void add(const std::array<Key, dims>& keys) {
        for (std::size_t k = 0; k < dims; ++k) add(k, double(keys[k]));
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
    void add(std::size_t k, double v) {
        lower[k] = std::min(lower[k], v);
        upper[k] = std::max(upper[k], v);
    }
    static std::array<double, dims> filled(double v) {
        std::array<double, dims> a;
        a.fill(v);
        return a;
    }
};

/// Tuning of the k-d tree; every builder that searches one forwards these.
struct KdTreeConfig {
    std::uint32_t leaf_size = 16;  ///< entries per leaf at (re)build time
    double rebuild_fraction = 0.2; ///< rebuild once live entries drop below this share of the last build
};

/// A dynamic k-d tree over the keys of active clusters, after Walter et al. (RT 2008, Sec. 3.1):
/// median splits on the widest key axis, per node the policy's NodeBound and smallest element.
/// best_match(q) is the minimum over the other clusters in the strict pair order by branch and
/// bound, exact in floating point (ties included); deletion is eager and the tree rebuilds once
/// it has shrunk (DESIGN.md, "The k-d tree"). Build O(n log n); updates O(depth + leaf). Const
/// queries may run concurrently; mutation may not (build() may parallelise in the caller's arena).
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
    void build(std::vector<Entry> entries, const parallel::Schedule* schedule = nullptr);

    /// Renames the clusters 0, 1, ... leaf by leaf in for_each order, by old id within a leaf,
    /// and calls renamed(new id, old id) for each, so that a caller can name its clusters by
    /// position in the leaf order, where neighbours sit together. The tree must hold exactly the
    /// ids 0..size()-1, as after a build over them; its shape and every answer stay. O(n).
    template <class Renamed>
    void number_in_leaf_order(Renamed&& renamed);

    [[nodiscard]] std::size_t size() const { return live_; }

    /// Leaf holding cluster `id` (leaves are numbered in the build's spatial pre-order, so
    /// sorting clusters by leaf groups neighbours), or a value above every leaf if absent.
    [[nodiscard]] std::uint32_t leaf_of(std::uint32_t id) const { return leaf_of_[id]; }

    [[nodiscard]] bool contains(std::uint32_t id) const { return id < leaf_of_.size() && leaf_of_[id] != no_leaf; }

    /// The entry of cluster `id`, which must be in the tree: O(leaf size).
    [[nodiscard]] const Entry& entry(std::uint32_t id) const {
        if (!contains(id)) throw InternalError("k-d tree: no entry for cluster " + std::to_string(id));
        return entry_slot(leaves_[leaf_of_[id]], id);
    }

    /// Adds a cluster. Its id must not be in the tree.
    void insert(const Entry& entry);

    /// Removes a cluster that is in the tree; rebuilds when the tree has shrunk enough.
    void remove(std::uint32_t id, BuildStats* stats = nullptr);

    /// remove(a) then remove(b), with the same result; two clusters of one leaf (the usual
    /// merge) refit that leaf and its path once.
    void remove_pair(std::uint32_t a, std::uint32_t b, BuildStats* stats = nullptr);

    /// A merge: remove_pair(a, b) then insert(joined), with the same answers to every query
    /// after. `joined` takes a's place in a's leaf instead of going down from the root to the
    /// leaf its key names: a search needs only that each node bounds the entries below it
    /// (DESIGN.md, "The k-d tree"), so one refit from the leaves up does the whole update.
    void replace_pair(std::uint32_t a, std::uint32_t b, const Entry& joined, BuildStats* stats = nullptr);

    /// Best partner of the cluster `query_id` with summary `query` among the other clusters in
    /// the tree, in the strict pair order; not found() when the tree holds no other cluster.
    /// `first_guess`, another cluster in the tree (or null), is the first candidate: a close one
    /// prunes from the root on, and any gives the same answer (DESIGN.md, "The k-d tree").
    /// A query cluster in the tree is searched from its own leaf up (search_up).
    /// Flattened (everything it calls inlined, the policy's distance and lower_bound included):
    /// in a translation unit that also holds the parallel builders, GCC's inline-unit-growth
    /// limit would otherwise leave them out of line.
    [[nodiscard]] [[gnu::flatten]] Candidate<Scalar> best_match(std::uint32_t query_id, const Summary& query,
                                                                BuildStats* stats = nullptr,
                                                                const Entry* first_guess = nullptr) const;

    /// A frozen copy of the node bounds, without the entries: with the entries the tree held when
    /// it was taken, which the caller keeps (named by their position in for_each order then), it
    /// answers whether one of them could beat a candidate -- and so whether any union of them
    /// could (DESIGN.md, "Why every merge is a greedy merge") -- while the tree itself goes
    /// on changing: the parallel builder guards its parts' borders with it. O(nodes) to take;
    /// const queries may run concurrently.
    class Bounds;

    [[nodiscard]] Bounds bounds() const;

    /// Checks what the incremental updates keep: every node's live count, smallest element and
    /// (where NodeBound has ==) bound equal a refit from scratch, and the leaf map; throws
    /// InternalError naming the first node that differs. O(n); for tests.
    void validate() const;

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
    /// `Nodes`: the live tree's Node or the frozen copy's SearchNode, which hold the same fields.
    template <class R, class Nodes>
    [[gnu::always_inline]] static std::uint64_t search(const std::vector<Nodes>& nodes, const Summary& query, R& r);
    /// The same search from the leaf node `leaf_node` up: that leaf first, then each ancestor's
    /// other child by the same rule, so that the path from the root costs one bound per level
    /// instead of two. Any visiting order gives the same answer (the minimum of a strict order).
    template <class R>
    [[gnu::always_inline]] std::uint64_t search_up(std::uint32_t leaf_node, const Summary& query, R& r) const;

    /// A node to search and its lower bound.
    struct Pending {
        std::uint32_t node;
        Scalar bound;
    };
    template <class Nodes, class R>
    [[gnu::always_inline]] static bool beats(const std::vector<Nodes>& nodes, const Pending& p, const R& r) {
        return Candidate<Scalar>{p.bound, nodes[p.node].min_element}.better_than(r.to_beat());
    }
    /// search() below `current`, a node that beats r.to_beat(); returns the nodes visited.
    template <class R, class Nodes>
    [[gnu::always_inline]] static std::uint64_t descend(const std::vector<Nodes>& nodes, const Summary& query, R& r,
                                                        Pending current);

    static constexpr std::uint32_t no_leaf = 0xffffffffu;
    static constexpr std::uint32_t no_node_index = 0xffffffffu;
    static constexpr std::size_t max_depth = 64;
    static constexpr std::size_t parallel_build_cutoff = 4096; ///< smaller subtrees build in one task

    /// Nodes are stored in pre-order: an internal node's left child is the next node.
    struct alignas(64) Node {
        NodeBound bound{};
        Key split{}; ///< keys below go left
        std::uint32_t min_element = 0;
        std::uint32_t live = 0;
        std::uint32_t parent = no_node_index;
        std::uint32_t leaf_or_right = no_leaf; ///< index into leaves_ for a leaf, else the right child
        std::uint8_t axis = 0;
        bool is_leaf = false;
    };
    /// What search() reads of a node, and all a frozen copy (Bounds) keeps of one: without the
    /// fields only updates read (split, axis, parent) and the cache-line padding, the parallel
    /// builder's frozen copies of its parts' nodes take less memory.
    struct SearchNode {
        NodeBound bound{};
        std::uint32_t min_element = 0;
        std::uint32_t live = 0;
        std::uint32_t leaf_or_right = no_leaf;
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

    // The updates' helpers, in detail/kd_tree_update.hpp.
    [[nodiscard]] const Entry& entry_slot(const Leaf& leaf, std::uint32_t id) const;
    Entry& entry_slot(Leaf& leaf, std::uint32_t id);
    void erase(Leaf& leaf, std::uint32_t id);

    static void widen(Node& node, const NodeBound& bound, std::uint32_t min_element) {
        node.bound = node.live > 0 ? D::join(node.bound, bound) : bound;
        node.min_element = node.live > 0 ? std::min(node.min_element, min_element) : min_element;
        ++node.live;
    }

    [[nodiscard]] std::uint32_t checked_leaf(std::uint32_t id) const;
    void refit_path(std::uint32_t leaf_node, std::uint32_t removed);

    [[nodiscard]] bool shrunk(std::size_t live) const {
        return live > 0 && double(live) < config_.rebuild_fraction * double(built_size_);
    }

    void rebuild_if_shrunk(BuildStats* stats);
    [[nodiscard]] static bool refit_changed(const Node& node, const NodeBound& old_bound, std::uint32_t old_min,
                                            bool was_live);
    void fold_leaf(Node& node) const;
    void fold_children(Node& node, std::size_t n) const;
    bool refit(std::uint32_t n);

    // The build's, in detail/kd_tree_build.hpp.
    void rebuild();
    [[nodiscard]] std::size_t subtree_nodes(std::size_t m) const;

    struct Placement {
        std::size_t begin, end;
        std::uint32_t node, leaf, parent;
    };

    static constexpr std::size_t dims = D::key_dimension;
    using OrderedKey = decltype(ordered_bits(Key{}));
    /// An entry's keys (ordered_bits), its cluster id (the tie key) and its pool slot: what the
    /// median cuts of a small subtree move, compared as integers.
    struct KeyedSlot {
        std::array<OrderedKey, dims> key;
        std::uint32_t id;
        std::uint32_t slot;
    };
    /// (ka, ida) before (kb, idb), lexicographically: the order of the median cuts; one integer
    /// compare for 32-bit keys.
    [[nodiscard]] static bool key_then_id_less(OrderedKey ka, std::uint32_t ida, OrderedKey kb, std::uint32_t idb) {
        if constexpr (sizeof(OrderedKey) == sizeof(std::uint32_t))
            return (std::uint64_t(ka) << 32 | ida) < (std::uint64_t(kb) << 32 | idb);
        else return ka < kb || (ka == kb && ida < idb);
    }
    /// Subtrees up to this many entries cut on keys computed once (a transient copy of at most
    /// this many KeyedSlots per task); larger ones compute keys as they compare, in the pool.
    static constexpr std::size_t keyed_subtree_limit = std::size_t(1) << 15;

    void build_subtree(const Placement& at, const parallel::Schedule* schedule);
    void build_keyed_subtree(const Placement& at);
    void cut_keyed(const Placement& at, std::span<KeyedSlot> keyed, std::size_t base);
    void make_leaf(const Placement& at);
    template <class Record, class WidestAxis, class KeyLess, class KeyOf>
    std::pair<Placement, Placement> cut_node(const Placement& at, std::span<Record> records, WidestAxis widest_axis,
                                             KeyLess key_less, KeyOf key_of);
    void reorder_pool(std::span<KeyedSlot> keyed, std::size_t base);

    KdTreeConfig config_;
    std::vector<Entry> pool_; ///< every entry, each leaf's owned slots contiguous, in leaf order
    std::vector<Node> nodes_;
    std::vector<Leaf> leaves_;
    std::vector<std::uint32_t> leaf_of_;
    std::size_t built_size_ = 0;
    std::size_t live_ = 0;
};

} // namespace agglo

#include <agglo/spatial/detail/kd_tree_build.hpp>
#include <agglo/spatial/detail/kd_tree_search.hpp>
#include <agglo/spatial/detail/kd_tree_update.hpp>
