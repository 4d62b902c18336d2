#pragma once

#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>

#include <vector>

namespace agglo {

/// Settings of NaiveBuilder.
struct NaiveBuilderConfig {
    BuildStats* stats = nullptr; ///< where to add work counters; null to skip
};

/// The naive greedy loop of Walter et al. (RT 2008, Sec. 3): evaluate d over every pair of
/// active clusters, merge the smallest pair in the strict pair order, repeat. O(N^3) time,
/// O(N) extra space; any dissimilarity. It is the oracle the other builders are tested against,
/// so it is kept exactly as the paper states it. Sequential; reentrant.
struct NaiveBuilder {
    using Config = NaiveBuilderConfig;

    template <Dissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {});
};

// Out of the class, so that the explicit instantiations of agglomerative/precompiled.hpp
// are not instantiated again for inlining in every translation unit that includes both.
template <Dissimilarity D>
ClusterTree NaiveBuilder::build(std::span<const typename D::Element> elements, D, const Config& config) {
    detail::MergeState<D> state(elements);
    std::vector<typename detail::MergeState<D>::Entry> active(elements.size());
    for (std::uint32_t i = 0; i < active.size(); ++i) active[i] = state.leaf(elements, i);
    while (active.size() > 1) {
        std::size_t best_i = 0, best_j = 1;
        PairKey<typename D::Scalar> best{};
        for (std::size_t i = 0; i < active.size(); ++i) {
            for (std::size_t j = i + 1; j < active.size(); ++j) {
                const auto key = PairKey<typename D::Scalar>::of(D::distance(active[i].summary, active[j].summary),
                                                                 active[i].min_element, active[j].min_element);
                if ((i == 0 && j == 1) || key < best) {
                    best = key;
                    best_i = i;
                    best_j = j;
                }
            }
        }
        if (config.stats) config.stats->distance_evaluations += active.size() * (active.size() - 1) / 2;
        active[best_i] = state.merge(active[best_i], active[best_j], best.d);
        active.erase(active.begin() + std::ptrdiff_t(best_j));
    }
    if (config.stats) config.stats->merges += elements.size() - 1;
    return std::move(state.tree);
}

} // namespace agglo
