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
/// median splits on the widest key axis, leaves holding the cluster summaries, and per node the
/// policy's NodeBound and the smallest element below it. best_match(q) is the minimum over the
/// other clusters in the strict pair order (core/pair_order.hpp) by branch and bound (search());
/// the bounds are exact in floating point, so the answer equals a brute-force scan, ties
/// included. Deletion is eager (cluster -> leaf map, leaf compacted, bounds refitted), and the
/// tree rebuilds once it has shrunk below rebuild_fraction of its size (DESIGN.md, "The
/// k-d tree"). Build O(n log n); insert, remove and replace_pair O(depth + leaf); a query
/// typically visits O(log n) nodes. Const queries may run concurrently; mutation may not, but
/// build() given a parallel::Schedule parallelises internally in the caller's arena, with the
/// same result.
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
        build_subtree({0, pool_.size(), 0, 0, no_node_index}, schedule);
    }

    /// Renames the clusters 0, 1, ... leaf by leaf in for_each order, by old id within a leaf,
    /// and calls renamed(new id, old id) for each, so that a caller can name its clusters by
    /// position in the leaf order, where neighbours sit together. The tree must hold exactly the
    /// ids 0..size()-1, as after a build over them; its shape and every answer stay. O(n).
    template <class Renamed>
    void number_in_leaf_order(Renamed&& renamed) {
        for_each([&](const Entry& e) {
            if (e.id >= live_)
                throw InternalError("k-d tree: cluster " + std::to_string(e.id) + " of " + std::to_string(live_) +
                                    ": numbering in leaf order needs the ids 0..size()-1");
        });
        // Distinct ids below size() are a permutation of them: every old map slot is overwritten.
        std::uint32_t next = 0;
        auto by_id = [](const Entry& a, const Entry& b) { return a.id < b.id; };
        for (std::uint32_t l = 0; l < leaves_.size(); ++l) {
            auto rename = [&](std::span<Entry> entries) {
                std::sort(entries.begin(), entries.end(), by_id);
                for (Entry& e : entries) {
                    renamed(next, e.id);
                    e.id = next;
                    leaf_of_[next++] = l;
                }
            };
            Leaf& leaf = leaves_[l];
            rename({pool_.data() + leaf.begin, leaf.count});
            rename(leaf.overflow);
        }
    }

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
    void insert(const Entry& entry) {
        if (nodes_.empty()) {
            build({entry});
            return;
        }
        const NodeBound bound = D::bound(entry.summary);
        std::array<double, dims> keys;
        for (std::size_t k = 0; k < dims; ++k) keys[k] = double(D::key(entry.summary, k));
        std::uint32_t n = 0;
        for (;;) {
            Node& node = nodes_[n];
            widen(node, bound, entry.min_element);
            if (node.is_leaf) break;
            n = keys[node.axis] < double(node.split) ? n + 1 : node.leaf_or_right;
        }
        leaf_of_[entry.id] = nodes_[n].leaf_or_right;
        push(leaves_[nodes_[n].leaf_or_right], entry);
        ++live_;
    }

    /// Removes a cluster that is in the tree; rebuilds when the tree has shrunk enough.
    void remove(std::uint32_t id, BuildStats* stats = nullptr) {
        const std::uint32_t leaf_index = checked_leaf(id);
        erase(leaves_[leaf_index], id);
        leaf_of_[id] = no_leaf;
        --live_;
        refit_path(leaves_[leaf_index].node, 1);
        rebuild_if_shrunk(stats);
    }

    /// remove(a) then remove(b), with the same result; two clusters of one leaf (the usual
    /// merge) refit that leaf and its path once.
    void remove_pair(std::uint32_t a, std::uint32_t b, BuildStats* stats = nullptr) {
        const std::uint32_t leaf_index = checked_leaf(a);
        if (leaf_of_[b] != leaf_index || shrunk(live_ - 1)) {
            remove(a, stats);
            remove(b, stats);
            return;
        }
        erase(leaves_[leaf_index], a);
        erase(leaves_[leaf_index], b);
        leaf_of_[a] = leaf_of_[b] = no_leaf;
        live_ -= 2;
        refit_path(leaves_[leaf_index].node, 2);
        rebuild_if_shrunk(stats);
    }

    /// A merge: remove_pair(a, b) then insert(joined), with the same answers to every query
    /// after. `joined` takes a's place in a's leaf instead of going down from the root to the
    /// leaf its key names: a search needs only that each node bounds the entries below it
    /// (DESIGN.md, "The k-d tree"), so one refit from the leaves up does the whole update.
    void replace_pair(std::uint32_t a, std::uint32_t b, const Entry& joined, BuildStats* stats = nullptr) {
        const std::uint32_t leaf_a = checked_leaf(a), leaf_b = checked_leaf(b);
        Leaf& leaf = leaves_[leaf_a];
        entry_slot(leaf, a) = joined;
        leaf_of_[a] = no_leaf;
        leaf_of_[joined.id] = leaf_a;
        erase(leaves_[leaf_b], b);
        leaf_of_[b] = no_leaf;
        --live_;
        refit_path(leaves_[leaf_b].node, 1);
        if (leaf_b != leaf_a) refit_path(leaf.node, 0);
        rebuild_if_shrunk(stats);
    }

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
        const std::uint64_t visited = contains(query_id) ? search_up(leaves_[leaf_of_[query_id]].node, query, results)
                                                         : search(nodes_, query, results);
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
    /// could (DESIGN.md, "Why every merge is a greedy merge") -- while the tree itself goes
    /// on changing: the parallel builder guards its parts' borders with it. O(nodes) to take;
    /// const queries may run concurrently.
    class Bounds;

    [[nodiscard]] Bounds bounds() const;

    /// Checks what the incremental updates keep: every node's live count, smallest element and
    /// (where NodeBound has ==) bound equal a refit from scratch, and the leaf map; throws
    /// InternalError naming the first node that differs. O(n); for tests.
    void validate() const {
        auto fail = [](std::size_t n, const char* what) {
            throw InternalError("k-d tree: node " + std::to_string(n) + ": " + what + " differs from a refit");
        };
        for (std::size_t n = nodes_.size(); n-- > 0;) {
            Node fresh = nodes_[n];
            if (fresh.is_leaf) {
                fold_leaf(fresh);
                const Leaf& leaf = leaves_[fresh.leaf_or_right];
                for (const Entry& e : pooled(leaf))
                    if (leaf_of_[e.id] != fresh.leaf_or_right) fail(n, "the leaf map");
                for (const Entry& e : leaf.overflow)
                    if (leaf_of_[e.id] != fresh.leaf_or_right) fail(n, "the leaf map");
            } else {
                fold_children(fresh, n);
            }
            const Node& node = nodes_[n];
            if (node.live != fresh.live) fail(n, "the live count");
            if (node.live == 0) continue;
            if (node.min_element != fresh.min_element) fail(n, "the smallest element");
            if constexpr (std::equality_comparable<NodeBound>)
                if (!(node.bound == fresh.bound)) fail(n, "the bound");
        }
        if (!nodes_.empty() && nodes_[0].live != live_) fail(0, "the size");
    }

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

    /// The slot of cluster `id` in `leaf`, owned or overflow.
    [[nodiscard]] const Entry& entry_slot(const Leaf& leaf, std::uint32_t id) const {
        for (const Entry& e : pooled(leaf))
            if (e.id == id) return e;
        for (const Entry& e : leaf.overflow)
            if (e.id == id) return e;
        throw InternalError("k-d tree: leaf map out of date for cluster " + std::to_string(id));
    }
    Entry& entry_slot(Leaf& leaf, std::uint32_t id) {
        return const_cast<Entry&>(std::as_const(*this).entry_slot(leaf, id));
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

    static void widen(Node& node, const NodeBound& bound, std::uint32_t min_element) {
        node.bound = node.live > 0 ? D::join(node.bound, bound) : bound;
        node.min_element = node.live > 0 ? std::min(node.min_element, min_element) : min_element;
        ++node.live;
    }

    [[nodiscard]] std::uint32_t checked_leaf(std::uint32_t id) const {
        if (id >= leaf_of_.size() || leaf_of_[id] == no_leaf)
            throw InternalError("k-d tree: removing a cluster it does not hold");
        return leaf_of_[id];
    }

    /// Refits leaf node `leaf_node` and its ancestors after `removed` entries left it (0: an
    /// entry changed in place). Above the first node whose bound and smallest element stay as
    /// they were, and which stays live, only the counts change.
    void refit_path(std::uint32_t leaf_node, std::uint32_t removed) {
        bool changing = refit(leaf_node);
        for (std::uint32_t n = nodes_[leaf_node].parent; n != no_node_index && (changing || removed > 0);
             n = nodes_[n].parent) {
            if (changing) changing = refit(n);
            else nodes_[n].live -= removed;
        }
    }

    [[nodiscard]] bool shrunk(std::size_t live) const {
        return live > 0 && double(live) < config_.rebuild_fraction * double(built_size_);
    }

    void rebuild_if_shrunk(BuildStats* stats) {
        if (!shrunk(live_)) return;
        if (stats) ++stats->rebuilds;
        rebuild();
    }

    /// Whether a refit may have changed what the node's parent reads: its bound, its smallest
    /// element, or whether it is live. Without an equality on NodeBound, always.
    [[nodiscard]] static bool refit_changed(const Node& node, const NodeBound& old_bound, std::uint32_t old_min,
                                            bool was_live) {
        if constexpr (std::equality_comparable<NodeBound>)
            return was_live != (node.live > 0) || node.min_element != old_min || !(node.bound == old_bound);
        else return true;
    }

    /// A leaf node's live count, bound and smallest element from its entries, through the
    /// policy's D::Fold where it has one; a dead node keeps its last bound.
    void fold_leaf(Node& node) const {
        node.live = 0;
        const Leaf& leaf = leaves_[node.leaf_or_right];
        if constexpr (requires { typename D::Fold; }) {
            typename D::Fold fold;
            std::uint32_t min_element = std::numeric_limits<std::uint32_t>::max();
            auto add = [&](const Entry& e) {
                fold.add(e.summary);
                min_element = std::min(min_element, e.min_element);
                ++node.live;
            };
            for (const Entry& e : pooled(leaf)) add(e);
            for (const Entry& e : leaf.overflow) add(e);
            if (node.live == 0) return;
            node.bound = fold.bound();
            node.min_element = min_element;
        } else {
            for (const Entry& e : pooled(leaf)) widen(node, D::bound(e.summary), e.min_element);
            for (const Entry& e : leaf.overflow) widen(node, D::bound(e.summary), e.min_element);
        }
    }

    /// Internal node n's live count, bound and smallest element from its children's, into
    /// `node` (n's own or a copy); a dead node keeps its last bound, which nothing reads.
    void fold_children(Node& node, std::size_t n) const {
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

    /// Refits node n from its entries or children; whether that changed it (refit_changed).
    bool refit(std::uint32_t n) {
        Node& node = nodes_[n];
        const NodeBound old_bound = node.bound;
        const std::uint32_t old_min = node.min_element;
        const bool was_live = node.live > 0;
        if (node.is_leaf) fold_leaf(node);
        else fold_children(node, n);
        return refit_changed(node, old_bound, old_min, was_live);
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

    /// Builds the subtree at `at` over pool_[at.begin, at.end).
    void build_subtree(const Placement& at, const parallel::Schedule* schedule) {
        const std::size_t count = at.end - at.begin;
        if (count <= keyed_subtree_limit) {
            build_keyed_subtree(at);
            return;
        }
        auto widest_axis = [this](std::size_t begin, std::size_t end) {
            KeyRange<D> range;
            for (std::size_t i = begin; i < end; ++i) range.add(pool_[i].summary);
            return range.widest_axis();
        };
        auto key_less = [](std::size_t axis) {
            return [axis](const Entry& a, const Entry& b) {
                return key_then_id_less(ordered_bits(D::key(a.summary, axis)), a.id,
                                        ordered_bits(D::key(b.summary, axis)), b.id);
            };
        };
        // Not a structured binding: clang before 16 cannot capture one in the lambdas below.
        const std::pair<Placement, Placement> children =
            cut_node(at, std::span<Entry>(pool_), widest_axis, key_less,
                     [](const Entry& e, std::size_t axis) { return D::key(e.summary, axis); });
        const Placement &left = children.first, &right = children.second;
        if (schedule && count > parallel_build_cutoff)
            parallel::invoke([&] { build_subtree(left, schedule); }, [&] { build_subtree(right, schedule); });
        else {
            build_subtree(left, schedule);
            build_subtree(right, schedule);
        }
        (void)refit(at.node);
    }

    /// The whole subtree at `at` in one task: cut on the keys alone (node fields and leaf
    /// ranges), then the entries moved once, then refitted bottom-up (pre-order: children after
    /// their parent).
    void build_keyed_subtree(const Placement& at) {
        const std::size_t base = at.begin, count = at.end - at.begin;
        std::vector<KeyedSlot> keyed(count);
        for (std::size_t i = 0; i < count; ++i) {
            const Entry& e = pool_[base + i];
            for (std::size_t k = 0; k < dims; ++k) keyed[i].key[k] = ordered_bits(D::key(e.summary, k));
            keyed[i].id = e.id;
            keyed[i].slot = static_cast<std::uint32_t>(base + i);
        }
        cut_keyed(at, keyed, base);
        reorder_pool(keyed, base);
        for (std::size_t n = at.node + subtree_nodes(count); n-- > at.node;) {
            if (nodes_[n].is_leaf)
                for (const Entry& e : pooled(leaves_[nodes_[n].leaf_or_right]))
                    leaf_of_[e.id] = nodes_[n].leaf_or_right;
            (void)refit(static_cast<std::uint32_t>(n));
        }
    }

    /// keyed[i] is pool position base + i's record.
    void cut_keyed(const Placement& at, std::span<KeyedSlot> keyed, std::size_t base) {
        if (at.end - at.begin <= config_.leaf_size) {
            make_leaf(at);
            return;
        }
        // The range in ordered bits, whose min and max are the keys' (exact either way).
        auto widest_axis = [keyed](std::size_t begin, std::size_t end) {
            std::array<OrderedKey, dims> lowest, highest;
            lowest.fill(std::numeric_limits<OrderedKey>::max());
            highest.fill(0);
            for (std::size_t i = begin; i < end; ++i)
                for (std::size_t k = 0; k < dims; ++k) {
                    lowest[k] = std::min(lowest[k], keyed[i].key[k]);
                    highest[k] = std::max(highest[k], keyed[i].key[k]);
                }
            std::array<Key, dims> lower, upper;
            for (std::size_t k = 0; k < dims; ++k) {
                lower[k] = from_ordered_bits<Key>(lowest[k]);
                upper[k] = from_ordered_bits<Key>(highest[k]);
            }
            KeyRange<D> range;
            range.add(lower);
            range.add(upper);
            return range.widest_axis();
        };
        auto key_less = [](std::size_t axis) {
            return [axis](const KeyedSlot& a, const KeyedSlot& b) {
                return key_then_id_less(a.key[axis], a.id, b.key[axis], b.id);
            };
        };
        const Placement shifted{at.begin - base, at.end - base, at.node, at.leaf, at.parent};
        auto [left, right] = cut_node(shifted, keyed, widest_axis, key_less, [](const KeyedSlot& k, std::size_t axis) {
            return from_ordered_bits<Key>(k.key[axis]);
        });
        for (Placement* child : {&left, &right}) {
            child->begin += base;
            child->end += base;
        }
        cut_keyed(left, keyed, base);
        cut_keyed(right, keyed, base);
    }

    void make_leaf(const Placement& at) {
        Node& node = nodes_[at.node];
        node.parent = at.parent;
        node.is_leaf = true;
        node.leaf_or_right = at.leaf;
        Leaf& leaf = leaves_[at.leaf];
        leaf.node = at.node;
        leaf.begin = static_cast<std::uint32_t>(at.begin);
        leaf.count = leaf.capacity = static_cast<std::uint32_t>(at.end - at.begin);
    }

    /// The median cut of one internal node over records[at.begin, at.end) on the widest key
    /// axis (widest_axis(begin, end), by KeyRange), ties by cluster id (key_less(axis)), so the
    /// cut is the same for every input order; returns the children's placements.
    template <class Record, class WidestAxis, class KeyLess, class KeyOf>
    std::pair<Placement, Placement> cut_node(const Placement& at, std::span<Record> records, WidestAxis widest_axis,
                                             KeyLess key_less, KeyOf key_of) {
        Node& node = nodes_[at.node];
        node.parent = at.parent;
        const std::size_t axis = widest_axis(at.begin, at.end);
        const std::size_t mid = at.begin + (at.end - at.begin) / 2;
        select_nth(records.data() + at.begin, records.data() + mid, records.data() + at.end, key_less(axis));
        node.axis = static_cast<std::uint8_t>(axis);
        node.split = key_of(records[mid], axis);
        const std::size_t left_nodes = subtree_nodes(mid - at.begin);
        node.leaf_or_right = static_cast<std::uint32_t>(at.node + 1 + left_nodes);
        return {Placement{at.begin, mid, at.node + 1, at.leaf, at.node},
                Placement{mid, at.end, node.leaf_or_right, static_cast<std::uint32_t>(at.leaf + (left_nodes + 1) / 2),
                          at.node}};
    }

    /// Puts pool_[base, base + keyed.size()) in the order keyed names, following the
    /// permutation's cycles in place (no second pool).
    void reorder_pool(std::span<KeyedSlot> keyed, std::size_t base) {
        for (std::size_t i = 0; i < keyed.size(); ++i) {
            if (keyed[i].slot == base + i) continue;
            Entry first = pool_[base + i];
            std::size_t j = i;
            for (;;) {
                const std::size_t from = keyed[j].slot - base;
                keyed[j].slot = static_cast<std::uint32_t>(base + j);
                if (from == i) {
                    pool_[base + j] = first;
                    break;
                }
                pool_[base + j] = pool_[base + from];
                j = from;
            }
        }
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
    std::vector<SearchNode> nodes_;
    std::vector<std::uint32_t> first_; ///< per leaf, the for_each position of its first entry; one more at the end
};

template <Dissimilarity D>
template <class R, class Nodes>
[[gnu::always_inline]] inline std::uint64_t KdTree<D>::search(const std::vector<Nodes>& nodes, const Summary& query,
                                                              R& r) {
    if (nodes.empty() || nodes[0].live == 0) return 0;
    const Pending root{0, D::lower_bound(query, nodes[0].bound)};
    return beats(nodes, root, r) ? descend(nodes, query, r, root) : 0;
}

template <Dissimilarity D>
template <class R>
[[gnu::always_inline]] inline std::uint64_t KdTree<D>::search_up(std::uint32_t leaf_node, const Summary& query,
                                                                 R& r) const {
    std::uint64_t visited = 1;
    r.leaf(nodes_[leaf_node].leaf_or_right);
    for (std::uint32_t child = leaf_node, n = nodes_[leaf_node].parent; n != no_node_index && !r.done();
         child = n, n = nodes_[n].parent) {
        ++visited;
        const std::uint32_t sibling = child == n + 1 ? nodes_[n].leaf_or_right : n + 1;
        if (nodes_[sibling].live == 0) continue;
        const Pending p{sibling, D::lower_bound(query, nodes_[sibling].bound)};
        if (beats(nodes_, p, r)) visited += descend(nodes_, query, r, p);
    }
    return visited;
}

template <Dissimilarity D>
template <class R, class Nodes>
[[gnu::always_inline]] inline std::uint64_t KdTree<D>::descend(const std::vector<Nodes>& nodes, const Summary& query,
                                                               R& r, Pending current) {
    // Depth is bounded by the median build (log2 n levels) and inserts never deepen it.
    std::array<Pending, max_depth + 1> stack;
    std::size_t top = 0;
    // A node that does not beat r.to_beat() now never will (it only gets harder to beat): the
    // nearer child is tested at once and searched without a push, the farther one when popped.
    std::uint64_t visited = 0;
    for (;;) {
        ++visited;
        const Nodes& node = nodes[current.node];
        bool go_down = false;
        if (node.is_leaf) {
            r.leaf(node.leaf_or_right);
            if (r.done()) break;
        } else {
            const std::uint32_t left = current.node + 1, right = node.leaf_or_right;
            const bool left_live = nodes[left].live > 0, right_live = nodes[right].live > 0;
            Pending near{left, Scalar{}}, far{right, Scalar{}};
            if (left_live) near.bound = D::lower_bound(query, nodes[left].bound);
            if (right_live) far.bound = D::lower_bound(query, nodes[right].bound);
            if (!left_live) near = far;
            else if (right_live && Candidate<Scalar>{far.bound, nodes[right].min_element}.better_than(
                                       near.bound, nodes[left].min_element))
                std::swap(near, far);
            // A live node has a live child; far is no better than near, so it beats only if near does.
            if (beats(nodes, near, r)) {
                if (left_live && right_live) stack[top++] = far;
                current = near;
                go_down = true;
            }
        }
        if (go_down) continue;
        while (top > 0 && !beats(nodes, stack[top - 1], r)) --top;
        if (top == 0) break;
        current = stack[--top];
    }
    return visited;
}

template <Dissimilarity D>
typename KdTree<D>::Bounds KdTree<D>::bounds() const {
    Bounds frozen;
    frozen.nodes_.reserve(nodes_.size());
    for (const Node& n : nodes_) frozen.nodes_.push_back({n.bound, n.min_element, n.live, n.leaf_or_right, n.is_leaf});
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
