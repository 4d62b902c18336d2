#pragma once
// KdTree's updates: insertion, eager removal, the refits that keep every node as a build from
// scratch would leave it, the leaf-order numbering and the check of all that (validate).

#include <agglo/spatial/kd_tree.hpp>

namespace agglo {

template <Dissimilarity D>
template <class Renamed>
inline void KdTree<D>::number_in_leaf_order(Renamed&& renamed) {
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

template <Dissimilarity D>
inline void KdTree<D>::insert(const Entry& entry) {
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

template <Dissimilarity D>
inline void KdTree<D>::remove(std::uint32_t id, BuildStats* stats) {
    const std::uint32_t leaf_index = checked_leaf(id);
    erase(leaves_[leaf_index], id);
    leaf_of_[id] = no_leaf;
    --live_;
    refit_path(leaves_[leaf_index].node, 1);
    rebuild_if_shrunk(stats);
}

template <Dissimilarity D>
inline void KdTree<D>::remove_pair(std::uint32_t a, std::uint32_t b, BuildStats* stats) {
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

template <Dissimilarity D>
inline void KdTree<D>::replace_pair(std::uint32_t a, std::uint32_t b, const Entry& joined, BuildStats* stats) {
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

template <Dissimilarity D>
inline void KdTree<D>::validate() const {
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

/// The slot of cluster `id` in `leaf`, owned or overflow.

template <Dissimilarity D>
inline auto KdTree<D>::entry_slot(const Leaf& leaf, std::uint32_t id) const -> const Entry& {
    for (const Entry& e : pooled(leaf))
        if (e.id == id) return e;
    for (const Entry& e : leaf.overflow)
        if (e.id == id) return e;
    throw InternalError("k-d tree: leaf map out of date for cluster " + std::to_string(id));
}

template <Dissimilarity D>
inline auto KdTree<D>::entry_slot(Leaf& leaf, std::uint32_t id) -> Entry& {
    return const_cast<Entry&>(std::as_const(*this).entry_slot(leaf, id));
}

/// Removes cluster `id` from `leaf`, keeping the owned slots filled first.

template <Dissimilarity D>
inline void KdTree<D>::erase(Leaf& leaf, std::uint32_t id) {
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

template <Dissimilarity D>
inline std::uint32_t KdTree<D>::checked_leaf(std::uint32_t id) const {
    if (id >= leaf_of_.size() || leaf_of_[id] == no_leaf)
        throw InternalError("k-d tree: removing a cluster it does not hold");
    return leaf_of_[id];
}

/// Refits leaf node `leaf_node` and its ancestors after `removed` entries left it (0: an
/// entry changed in place). Above the first node whose bound and smallest element stay as
/// they were, and which stays live, only the counts change.

template <Dissimilarity D>
inline void KdTree<D>::refit_path(std::uint32_t leaf_node, std::uint32_t removed) {
    bool changing = refit(leaf_node);
    for (std::uint32_t n = nodes_[leaf_node].parent; n != no_node_index && (changing || removed > 0);
         n = nodes_[n].parent) {
        if (changing) changing = refit(n);
        else nodes_[n].live -= removed;
    }
}

template <Dissimilarity D>
inline void KdTree<D>::rebuild_if_shrunk(BuildStats* stats) {
    if (!shrunk(live_)) return;
    if (stats) ++stats->rebuilds;
    rebuild();
}

/// Whether a refit may have changed what the node's parent reads: its bound, its smallest
/// element, or whether it is live. Without an equality on NodeBound, always.

template <Dissimilarity D>
inline bool KdTree<D>::refit_changed(const Node& node, const NodeBound& old_bound, std::uint32_t old_min,
                                     bool was_live) {
    if constexpr (std::equality_comparable<NodeBound>)
        return was_live != (node.live > 0) || node.min_element != old_min || !(node.bound == old_bound);
    else return true;
}

/// A leaf node's live count, bound and smallest element from its entries, through the
/// policy's D::Fold where it has one; a dead node keeps its last bound.

template <Dissimilarity D>
inline void KdTree<D>::fold_leaf(Node& node) const {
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

template <Dissimilarity D>
inline void KdTree<D>::fold_children(Node& node, std::size_t n) const {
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

template <Dissimilarity D>
inline bool KdTree<D>::refit(std::uint32_t n) {
    Node& node = nodes_[n];
    const NodeBound old_bound = node.bound;
    const std::uint32_t old_min = node.min_element;
    const bool was_live = node.live > 0;
    if (node.is_leaf) fold_leaf(node);
    else fold_children(node, n);
    return refit_changed(node, old_bound, old_min, was_live);
}

} // namespace agglo
