#pragma once

#include <agglo/agglomerative/config.hpp>
#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>

#include <queue>
#include <vector>

namespace agglo {

/// Heap-based greedy clustering of Walter et al. (RT 2008, Sec. 3.2): a k-d tree finds each
/// cluster's best match and a lazily updated min-heap holds one entry per active cluster. Exact
/// for any dissimilarity, non-monotone ones included: an entry computed before its partner's
/// birth is no larger than the true value, so it surfaces first and is refreshed. O(N log N) heap
/// work plus O(N) k-d tree queries; sequential; reentrant.
struct HeapBuilder {
    using Config = KdBuilderConfig;

    template <Dissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {});
};

// Out of the class, so that the explicit instantiations of agglomerative/precompiled.hpp
// are not instantiated again for inlining in every translation unit that includes both.
template <Dissimilarity D>
ClusterTree HeapBuilder::build(std::span<const typename D::Element> elements, D, const Config& config) {
    using Scalar = typename D::Scalar;
    detail::MergeState<D> state(elements);
    KdTree<D> index = state.leaf_index(elements, config.index);

    struct HeapEntry {
        PairKey<Scalar> key;
        std::uint32_t cluster, partner;
        bool operator>(const HeapEntry& o) const { return o.key < key; }
    };
    std::priority_queue<HeapEntry, std::vector<HeapEntry>, std::greater<>> heap;
    auto push_best = [&](std::uint32_t id) {
        const auto& entry = index.entry(id);
        const Candidate<Scalar> c = index.best_match(id, entry.summary, config.stats);
        if (c.found()) heap.push({PairKey<Scalar>::of(c.d, entry.min_element, c.partner_min), id, c.partner});
    };
    for (std::uint32_t i = 0; i < elements.size(); ++i) push_best(i);

    while (!heap.empty()) {
        const HeapEntry top = heap.top();
        heap.pop();
        if (config.stats) ++config.stats->heap_pops;
        if (!index.contains(top.cluster)) continue;
        if (!index.contains(top.partner)) {
            push_best(top.cluster);
            continue;
        }
        const auto merged = state.merge(index.entry(top.cluster), index.entry(top.partner), top.key.d);
        index.replace_pair(top.cluster, top.partner, merged, config.stats);
        push_best(merged.id);
    }
    if (state.next_id != state.id_count())
        throw InternalError("heap builder ended with " + std::to_string(state.id_count() - state.next_id) +
                            " merges missing");
    if (config.stats) config.stats->merges += elements.size() - 1;
    return std::move(state.tree);
}

} // namespace agglo
