#pragma once

#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/agglomerative/detail/nn_chain.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/spatial/flann_index.hpp>

#include <cstdint>
#include <numeric>
#include <vector>

namespace agglo {

/// Settings of FlannChainBuilder.
struct FlannChainBuilderConfig {
    std::uint32_t checks = 32;    ///< points FLANN examines per best match, also the most candidates; 0: exact
    std::uint32_t branching = 16; ///< fan-out of FLANN's k-means tree; >= 2
    std::uint32_t seed = 1;       ///< seeds FLANN's centre choice: the same seed, the same tree
    BuildStats* stats = nullptr;  ///< where to add work counters; null to skip
};

/// Locally-ordered clustering (Walter et al., RT 2008, Sec. 3.3: detail::follow_chains) with best
/// matches from FLANN's k-means tree under a budget of `checks` points per query (Muja and Lowe
/// 2009; FlannIndex). checks = 0 gives the greedy tree, ties included, for reducible policies
/// with a key-gap bound (DESIGN.md, "FLANN's answers, certified"); a budget approximates, which
/// pays with many key dimensions. O(N) queries of O(checks) points; sequential, deterministic;
/// builds may run concurrently.
struct FlannChainBuilder {
    using Config = FlannChainBuilderConfig;

    template <ReducibleDissimilarity D>
    requires KeyGapBound<D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {});
};

template <ReducibleDissimilarity D>
requires KeyGapBound<D> ClusterTree FlannChainBuilder::build(std::span<const typename D::Element> elements, D,
                                                             const Config& config) {
    detail::MergeState<D> state(elements);
    using Entry = typename FlannIndex<D>::Entry;
    std::vector<Entry> leaves(elements.size());
    for (std::uint32_t i = 0; i < leaves.size(); ++i) leaves[i] = state.leaf(elements, i);
    FlannIndex<D> index(leaves, state.id_count(), {config.checks, config.branching, config.seed});
    leaves = {};
    std::vector<std::uint32_t> starts(elements.size());
    std::iota(starts.begin(), starts.end(), 0u);
    detail::merge_every_chain(index, starts, state, config.stats);
    return std::move(state.tree);
}

} // namespace agglo
