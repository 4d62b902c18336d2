#pragma once

#include <agglo/agglomerative/config.hpp>
#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/agglomerative/detail/nn_chain.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>

#include <algorithm>
#include <vector>

namespace agglo {

/// Locally-ordered clustering of Walter et al. (RT 2008, Sec. 3.3), kept as a nearest-neighbour
/// chain: follow best matches A -> B -> C ... until two clusters are each other's best match,
/// merge them at once, and go on from the rest of the chain (detail::follow_chains). No heap.
/// Exact -- the greedy tree -- for reducible dissimilarities, which the constraint enforces at
/// compile time (CONTRIBUTING.md, "Why the locally-ordered result is the greedy result"); a
/// chain longer than the active clusters, impossible by "The chain cannot cycle", throws
/// InternalError instead of hanging. O(N) best-match queries; sequential; reentrant.
struct LocallyOrderedBuilder {
    using Config = KdBuilderConfig;

    template <ReducibleDissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {});
};

// Out of the class, so that the explicit instantiations of agglomerative/precompiled.hpp
// are not instantiated again for inlining in every translation unit that includes both.
template <ReducibleDissimilarity D>
ClusterTree LocallyOrderedBuilder::build(std::span<const typename D::Element> elements, D, const Config& config) {
    detail::MergeState<D> state(elements);
    KdTree<D> index = state.leaf_index(elements, config.index);

    // Chains start from the leaves in k-d leaf order (neighbours one after another, for
    // cache locality), then from the merged clusters in creation order. Any start order
    // gives the same tree; this one is deterministic.
    // Leaf by leaf as the tree lists them, by id within a leaf: O(N), no sort of all N.
    std::vector<std::uint32_t> starts;
    starts.reserve(elements.size());
    index.for_each([&](const auto& entry) { starts.push_back(entry.id); });
    for (auto run = starts.begin(); run != starts.end();) {
        const std::uint32_t leaf = index.leaf_of(*run);
        const auto end = std::find_if(run, starts.end(), [&](std::uint32_t id) { return index.leaf_of(id) != leaf; });
        std::sort(run, end);
        run = end;
    }
    detail::merge_every_chain(index, starts, state, config.stats);
    return std::move(state.tree);
}

} // namespace agglo
