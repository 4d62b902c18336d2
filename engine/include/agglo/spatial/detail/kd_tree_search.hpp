#pragma once
// KdTree's search: the one branch-and-bound descent, best_match's result set, and the frozen
// Bounds with theirs.

#include <agglo/spatial/kd_tree.hpp>

namespace agglo {

template <Dissimilarity D>
[[gnu::flatten]] inline Candidate<typename D::Scalar>
KdTree<D>::best_match(std::uint32_t query_id, const Summary& query, BuildStats* stats, const Entry* first_guess) const {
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
