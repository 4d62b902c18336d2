#pragma once
// KdTree's build: median cuts by (key, cluster id), in parallel above a cutoff, on keys computed
// once in small subtrees; and the rebuild once the tree has shrunk.

#include <agglo/spatial/kd_tree.hpp>

namespace agglo {

template <Dissimilarity D>
inline void KdTree<D>::build(std::vector<Entry> entries, const parallel::Schedule* schedule) {
    if (entries.size() > std::size_t(no_leaf)) throw InputError("k-d tree: too many entries");
    pool_ = std::move(entries);
    built_size_ = pool_.size();
    live_ = pool_.size();
    nodes_.assign(pool_.empty() ? 0 : subtree_nodes(pool_.size()), Node{});
    leaves_.assign((nodes_.size() + 1) / 2, Leaf{});
    if (pool_.empty()) return;
    build_subtree({0, pool_.size(), 0, 0, no_node_index}, schedule);
}

/// Rebuilds over the entries still mapped to a leaf, compacting the pool in place: leaves
/// own increasing pool ranges, so every live entry moves down or stays.

template <Dissimilarity D>
inline void KdTree<D>::rebuild() {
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

template <Dissimilarity D>
inline std::size_t KdTree<D>::subtree_nodes(std::size_t m) const {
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

/// Builds the subtree at `at` over pool_[at.begin, at.end).

template <Dissimilarity D>
inline void KdTree<D>::build_subtree(const Placement& at, const parallel::Schedule* schedule) {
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
            return key_then_id_less(ordered_bits(D::key(a.summary, axis)), a.id, ordered_bits(D::key(b.summary, axis)),
                                    b.id);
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

template <Dissimilarity D>
inline void KdTree<D>::build_keyed_subtree(const Placement& at) {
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
            for (const Entry& e : pooled(leaves_[nodes_[n].leaf_or_right])) leaf_of_[e.id] = nodes_[n].leaf_or_right;
        (void)refit(static_cast<std::uint32_t>(n));
    }
}

/// keyed[i] is pool position base + i's record.

template <Dissimilarity D>
inline void KdTree<D>::cut_keyed(const Placement& at, std::span<KeyedSlot> keyed, std::size_t base) {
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

template <Dissimilarity D>
inline void KdTree<D>::make_leaf(const Placement& at) {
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

template <Dissimilarity D>
template <class Record, class WidestAxis, class KeyLess, class KeyOf>
inline auto KdTree<D>::cut_node(const Placement& at, std::span<Record> records, WidestAxis widest_axis,
                                KeyLess key_less, KeyOf key_of) -> std::pair<Placement, Placement> {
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

template <Dissimilarity D>
inline void KdTree<D>::reorder_pool(std::span<KeyedSlot> keyed, std::size_t base) {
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

} // namespace agglo
