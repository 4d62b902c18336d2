#pragma once

#include <agglo/agglomerative/config.hpp>
#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/agglomerative/detail/nn_chain.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>

#include <cstdint>
#include <vector>

namespace agglo {

/// Locally-ordered clustering of Walter et al. (RT 2008, Sec. 3.3), kept as a nearest-neighbour
/// chain: follow best matches A -> B -> C ... until two clusters are each other's best match,
/// merge them at once, and go on from the rest of the chain (detail::follow_chains). No heap.
/// Exact -- the greedy tree -- for reducible dissimilarities, which the constraint enforces at
/// compile time (DESIGN.md, "Why the locally-ordered result is the greedy result"); a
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

    // The index numbers the leaves in its leaf order, by element within a leaf, and the chains
    // start from them in that order, then from the merged clusters in creation order. Any start
    // order gives the same tree; this one is deterministic, and neighbours, with neighbouring
    // ids, find their entries in the index's per-id map together. The records name elements.
    const auto n = static_cast<std::uint32_t>(elements.size());
    std::vector<std::uint32_t> element_of(n);
    index.number_in_leaf_order([&](std::uint32_t id, std::uint32_t element) { element_of[id] = element; });
    detail::merge_every_chain(index, detail::FirstIds{n}, state, config.stats, element_of);
    return std::move(state.tree);
}

} // namespace agglo
