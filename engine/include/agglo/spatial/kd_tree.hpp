#pragma once
// Dynamic k-d tree over cluster keys with exact branch-and-bound best-match search.

#include <agglo/core/build_stats.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/dissimilarity/concept.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace agglo {

/// Tuning of the k-d tree; every builder that searches one forwards these.
struct KdTreeConfig {
    std::uint32_t leaf_size = 16;  ///< entries per leaf at (re)build time; 16 beat 8 by 5-10%
    double rebuild_fraction = 0.5; ///< rebuild once live entries drop below this share of the last build
};

/// A k-d tree over the keys of active clusters, after Walter et al. (RT 2008, Sec. 3.1): median
/// splits on the widest key axis, leaves holding copies of the cluster summaries (locality),
/// and per node the policy's NodeBound plus the smallest element index below it.
///
/// best_match(q) returns the minimum over the other live clusters X of (d(q, X), min element of
/// X) -- the strict pair order of pair_order.hpp -- by branch and bound: a node is skipped only
/// when its lower bound exceeds the best d, or equals it and its smallest element index is not
/// smaller than the best's (no member can then win the tie). The bound is exact in floating
/// point (see the policy), so the answer equals a brute-force scan, ties included.
///
/// Deletion is eager (cluster -> leaf map, the leaf compacted, bounds refitted up to the root),
/// since stale bounds of dead entries dominated query cost in measurements (ANCHORS.md).
/// Insertion descends by key and widens the bounds on its path. The tree rebuilds itself once it
/// has shrunk below rebuild_fraction of its size, so total rebuild work is O(N log N).
/// Cost: build O(n log n); insert and remove O(depth + leaf); a query typically visits
/// O(log n) nodes. Thread safety: const queries may run concurrently; mutation may not, but
/// build() and update() given a parallel::Schedule parallelise internally (oneTBB patterns,
/// caller's task arena). The answers of best_match never depend on the tree's shape, so
/// parallel and sequential construction give the same results.
template <Dissimilarity D>
class KdTree {
public:
    using Summary = typename D::Summary;
    using Scalar = typename D::Scalar;
    using NodeBound = typename D::NodeBound;

    struct Entry {
        Summary summary;
        std::uint32_t id;          ///< cluster id (node index of the output tree)
        std::uint32_t min_element; ///< smallest element index in the cluster: the tie key
    };

    /// `capacity`: one more than the largest cluster id that will ever be inserted.
    explicit KdTree(std::size_t capacity, KdTreeConfig config = {})
        : config_(config), leaf_of_(capacity, no_leaf) {
        if (config_.leaf_size == 0) throw InputError("KdTreeConfig::leaf_size must be at least 1");
    }

    /// Replaces the content with `entries`; in parallel when `schedule` is given. Deterministic:
    /// the same entries give the same tree, whatever the thread count.
    void build(std::vector<Entry> entries, const parallel::Schedule* schedule = nullptr) {
        built_size_ = entries.size();
        live_ = entries.size();
        nodes_.assign(entries.empty() ? 0 : subtree_nodes(entries.size()), Node{});
        leaves_.assign((nodes_.size() + 1) / 2, Leaf{});
        if (entries.empty()) return;
        build_node(entries, {0, entries.size(), 0, 0, no_node_index}, schedule);
    }

    [[nodiscard]] std::size_t size() const { return live_; }

    /// Leaf holding cluster `id` (leaves are numbered in the build's spatial pre-order, so
    /// sorting clusters by leaf groups neighbours), or a value above every leaf if absent.
    [[nodiscard]] std::uint32_t leaf_of(std::uint32_t id) const { return leaf_of_[id]; }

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
            if (node.leaf != no_leaf) break;
            n = double(D::key(entry.summary, node.axis)) < node.split ? node.left : node.right;
        }
        leaf_of_[entry.id] = nodes_[n].leaf;
        leaves_[nodes_[n].leaf].entries.push_back(entry);
        ++live_;
    }

    /// Removes a cluster that is in the tree; rebuilds when the tree has shrunk enough.
    void remove(std::uint32_t id, BuildStats* stats = nullptr) {
        const std::uint32_t leaf_index = leaf_of_[id];
        if (leaf_index == no_leaf) throw InternalError("k-d tree: removing a cluster it does not hold");
        Leaf& leaf = leaves_[leaf_index];
        auto it = std::find_if(leaf.entries.begin(), leaf.entries.end(),
                               [id](const Entry& e) { return e.id == id; });
        *it = std::move(leaf.entries.back());
        leaf.entries.pop_back();
        leaf_of_[id] = no_leaf;
        --live_;
        refit_leaf(leaf.node);
        for (std::uint32_t n = nodes_[leaf.node].parent; n != no_node_index; n = nodes_[n].parent)
            refit_internal(n);
        if (live_ > 0 && double(live_) < config_.rebuild_fraction * double(built_size_)) {
            if (stats) ++stats->rebuilds;
            build(take_entries());
        }
    }

    /// Removes the clusters `removed` and adds `inserted` in one batch, parallel over the leaves
    /// they touch; rebuilds (in parallel) instead once the tree has shrunk below
    /// rebuild_fraction of its last build. Same content as the single-entry calls.
    void update(std::span<const std::uint32_t> removed, std::span<const Entry> inserted,
                const parallel::Schedule& schedule, BuildStats* stats = nullptr) {
        const std::size_t after = live_ - removed.size() + inserted.size();
        for (std::uint32_t id : removed)
            if (leaf_of_[id] == no_leaf) throw InternalError("k-d tree: removing a cluster it does not hold");
        if (nodes_.empty() || after == 0 || double(after) < config_.rebuild_fraction * double(built_size_)) {
            for (std::uint32_t id : removed) leaf_of_[id] = no_leaf;
            std::vector<Entry> entries;
            entries.reserve(after);
            for (Leaf& leaf : leaves_)
                for (Entry& e : leaf.entries)
                    if (leaf_of_[e.id] != no_leaf) entries.push_back(std::move(e));
            entries.insert(entries.end(), inserted.begin(), inserted.end());
            if (stats && !nodes_.empty()) ++stats->rebuilds;
            build(std::move(entries), &schedule);
            return;
        }
        // Every change as (leaf, index into `removed` or `inserted`), grouped by leaf, so one
        // task owns each touched leaf.
        struct Change {
            std::uint32_t leaf;
            std::uint32_t index;
            bool insert;
        };
        std::vector<Change> changes(removed.size() + inserted.size());
        parallel::for_chunks(0, removed.size(), schedule, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i)
                changes[i] = {leaf_of_[removed[i]], static_cast<std::uint32_t>(i), false};
        });
        parallel::for_chunks(0, inserted.size(), schedule, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i)
                changes[removed.size() + i] = {descend(inserted[i].summary), static_cast<std::uint32_t>(i), true};
        });
        parallel::sort(changes.begin(), changes.end(), [](const Change& a, const Change& b) {
            return a.leaf != b.leaf ? a.leaf < b.leaf : (a.insert != b.insert ? !a.insert : a.index < b.index);
        });
        std::vector<std::size_t> group_starts;
        for (std::size_t i = 0; i < changes.size(); ++i)
            if (i == 0 || changes[i].leaf != changes[i - 1].leaf) group_starts.push_back(i);
        group_starts.push_back(changes.size());
        parallel::Schedule per_leaf = schedule;
        per_leaf.grain = std::max<std::size_t>(1, schedule.grain / 16);
        parallel::for_chunks(0, group_starts.size() - 1, per_leaf, [&](std::size_t b, std::size_t e) {
            for (std::size_t g = b; g < e; ++g) {
                Leaf& leaf = leaves_[changes[group_starts[g]].leaf];
                for (std::size_t c = group_starts[g]; c < group_starts[g + 1]; ++c) {
                    const Change& change = changes[c];
                    if (change.insert) {
                        leaf_of_[inserted[change.index].id] = change.leaf;
                        leaf.entries.push_back(inserted[change.index]);
                        continue;
                    }
                    const std::uint32_t id = removed[change.index];
                    auto it = std::find_if(leaf.entries.begin(), leaf.entries.end(),
                                           [id](const Entry& x) { return x.id == id; });
                    *it = std::move(leaf.entries.back());
                    leaf.entries.pop_back();
                    leaf_of_[id] = no_leaf;
                }
                refit_leaf(leaf.node);
            }
        });
        live_ = after;
        // Ancestors of touched leaves, refitted bottom-up: nodes are laid out in pre-order, so
        // a parent always has a smaller index than its children.
        std::vector<std::uint32_t> dirty;
        for (std::size_t g = 0; g + 1 < group_starts.size(); ++g)
            for (std::uint32_t n = nodes_[leaves_[changes[group_starts[g]].leaf].node].parent;
                 n != no_node_index && !nodes_[n].dirty; n = nodes_[n].parent) {
                nodes_[n].dirty = true;
                dirty.push_back(n);
            }
        std::sort(dirty.begin(), dirty.end(), std::greater<>());
        for (std::uint32_t n : dirty) {
            refit_internal(n);
            nodes_[n].dirty = false;
        }
    }

    /// Best partner of the cluster `query_id` with summary `query` among the other clusters in
    /// the tree, in the strict pair order; not found() when the tree holds no other cluster.
    [[nodiscard]] Candidate<Scalar> best_match(std::uint32_t query_id, const Summary& query,
                                               BuildStats* stats = nullptr) const {
        Candidate<Scalar> best;
        if (nodes_.empty() || nodes_[0].live == 0) return best;
        struct Pending {
            std::uint32_t node;
            Scalar bound;
        };
        // Depth is bounded by the median build (log2 n levels) and inserts never deepen it.
        std::array<Pending, 2 * max_depth + 2> stack;
        std::size_t top = 0;
        stack[top++] = {0, D::lower_bound(query, nodes_[0].bound)};
        std::uint64_t visited = 0, evaluations = 0;
        while (top > 0) {
            const Pending p = stack[--top];
            const Node& node = nodes_[p.node];
            const Candidate<Scalar> could_hold{p.bound, node.min_element};
            if (!could_hold.better_than(best)) continue;
            ++visited;
            if (node.leaf != no_leaf) {
                for (const Entry& e : leaves_[node.leaf].entries) {
                    if (e.id == query_id) continue;
                    ++evaluations;
                    const Candidate<Scalar> c{D::distance(query, e.summary), e.min_element, e.id};
                    if (c.better_than(best)) best = c;
                }
                continue;
            }
            Pending near{node.left, Scalar{}}, far{node.right, Scalar{}};
            const bool left_live = nodes_[node.left].live > 0, right_live = nodes_[node.right].live > 0;
            if (left_live) near.bound = D::lower_bound(query, nodes_[node.left].bound);
            if (right_live) far.bound = D::lower_bound(query, nodes_[node.right].bound);
            if (!left_live) near = far;
            else if (right_live && far.bound < near.bound) std::swap(near, far);
            if (left_live && right_live) stack[top++] = far;
            if (left_live || right_live) stack[top++] = near;
        }
        if (stats) {
            ++stats->best_match_queries;
            stats->nodes_visited += visited;
            stats->distance_evaluations += evaluations;
        }
        return best;
    }

    /// Calls f(entry) for every live entry, in leaf order.
    template <class F>
    void for_each(F&& f) const {
        for (const Leaf& leaf : leaves_)
            for (const Entry& e : leaf.entries) f(e);
    }

private:
    static constexpr std::uint32_t no_leaf = 0xffffffffu;
    static constexpr std::uint32_t no_node_index = 0xffffffffu;
    static constexpr std::size_t max_depth = 64;
    static constexpr std::size_t parallel_build_cutoff = 4096; ///< smaller subtrees build in one task

    struct Node {
        NodeBound bound{};
        std::uint32_t min_element = 0;
        std::uint32_t live = 0;
        std::uint32_t parent = no_node_index;
        std::uint32_t left = 0, right = 0; ///< children, for internal nodes
        std::uint32_t leaf = no_leaf;      ///< index into leaves_, for leaves
        std::uint32_t axis = 0;
        double split = 0;                  ///< keys below go left
        bool dirty = false;                ///< scratch flag of update()
    };
    struct Leaf {
        std::vector<Entry> entries;
        std::uint32_t node = 0;
    };

    /// Leaf that insert() would put a cluster with this summary in.
    [[nodiscard]] std::uint32_t descend(const Summary& summary) const {
        std::uint32_t n = 0;
        while (nodes_[n].leaf == no_leaf)
            n = double(D::key(summary, nodes_[n].axis)) < nodes_[n].split ? nodes_[n].left : nodes_[n].right;
        return nodes_[n].leaf;
    }

    static void widen(Node& node, const Entry& e) {
        node.bound = node.live > 0 ? D::join(node.bound, D::bound(e.summary)) : D::bound(e.summary);
        node.min_element = node.live > 0 ? std::min(node.min_element, e.min_element) : e.min_element;
        ++node.live;
    }

    void refit_leaf(std::uint32_t n) {
        Node& node = nodes_[n];
        node.live = 0;
        for (const Entry& e : leaves_[node.leaf].entries) widen(node, e);
    }

    void refit_internal(std::uint32_t n) {
        Node& node = nodes_[n];
        const Node& l = nodes_[node.left];
        const Node& r = nodes_[node.right];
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

    std::vector<Entry> take_entries() {
        std::vector<Entry> entries;
        entries.reserve(live_);
        for (Leaf& leaf : leaves_)
            for (Entry& e : leaf.entries) entries.push_back(std::move(e));
        return entries;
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
                for (std::size_t child : {size / 2, size - size / 2}) (child == half ? next_small : next_large) += count;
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

    void build_node(std::vector<Entry>& entries, const Placement& at, const parallel::Schedule* schedule) {
        Node& node = nodes_[at.node];
        node.parent = at.parent;
        const std::size_t count = at.end - at.begin;
        if (count <= config_.leaf_size) {
            node.leaf = at.leaf;
            Leaf& leaf = leaves_[at.leaf];
            leaf.node = at.node;
            leaf.entries.assign(std::make_move_iterator(entries.begin() + std::ptrdiff_t(at.begin)),
                                std::make_move_iterator(entries.begin() + std::ptrdiff_t(at.end)));
            for (const Entry& e : leaf.entries) leaf_of_[e.id] = at.leaf;
            refit_leaf(at.node);
            return;
        }
        std::size_t axis = 0;
        double widest = -1;
        for (std::size_t k = 0; k < D::key_dimension; ++k) {
            double lo = double(D::key(entries[at.begin].summary, k)), hi = lo;
            for (std::size_t i = at.begin + 1; i < at.end; ++i) {
                const double v = double(D::key(entries[i].summary, k));
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
            if (hi - lo > widest) {
                widest = hi - lo;
                axis = k;
            }
        }
        const std::size_t mid = at.begin + count / 2;
        auto key_less = [axis](const Entry& a, const Entry& b) {
            const double ka = double(D::key(a.summary, axis)), kb = double(D::key(b.summary, axis));
            return ka < kb || (ka == kb && a.id < b.id);
        };
        std::nth_element(entries.begin() + std::ptrdiff_t(at.begin), entries.begin() + std::ptrdiff_t(mid),
                         entries.begin() + std::ptrdiff_t(at.end), key_less);
        node.axis = static_cast<std::uint32_t>(axis);
        node.split = double(D::key(entries[mid].summary, axis));
        const std::size_t left_nodes = subtree_nodes(mid - at.begin);
        node.left = at.node + 1;
        node.right = static_cast<std::uint32_t>(at.node + 1 + left_nodes);
        const Placement left{at.begin, mid, node.left, at.leaf, at.node};
        const Placement right{mid, at.end, node.right, static_cast<std::uint32_t>(at.leaf + (left_nodes + 1) / 2), at.node};
        if (schedule && count > parallel_build_cutoff)
            parallel::invoke([&] { build_node(entries, left, schedule); },
                             [&] { build_node(entries, right, schedule); });
        else {
            build_node(entries, left, schedule);
            build_node(entries, right, schedule);
        }
        refit_internal(at.node);
    }

    KdTreeConfig config_;
    std::vector<Node> nodes_;
    std::vector<Leaf> leaves_;
    std::vector<std::uint32_t> leaf_of_;
    std::size_t built_size_ = 0;
    std::size_t live_ = 0;
};

} // namespace agglo
