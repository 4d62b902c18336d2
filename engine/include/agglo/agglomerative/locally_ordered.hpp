#pragma once

#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>

#include <algorithm>
#include <string>
#include <vector>

namespace agglo {

/// Settings of LocallyOrderedBuilder (a namespace-scope type so that `= {}` default arguments work on
/// every compiler; clang 14 rejects nested structs with member initializers there).
struct LocallyOrderedBuilderConfig {
    KdTreeConfig index{};        ///< leaf size and rebuild policy of the k-d tree
    BuildStats* stats = nullptr; ///< where to add work counters; null to skip
};

/// Locally-ordered clustering of Walter et al. (RT 2008, Sec. 3.3), kept as a nearest-neighbour
/// chain: follow best matches A -> B -> C ... until two clusters are each other's best match,
/// merge them at once, and go on from the rest of the chain. No heap.
///
/// Exact (the same tree as the greedy builders) for reducible dissimilarities, non-decreasing
/// ones included, which the constraint enforces at compile time: a mutual best pair stays
/// mutual until merged, and the remaining chain links stay best matches, because no merge
/// elsewhere can create a closer partner (CONTRIBUTING.md, "Ties" and "Why locally-ordered is
/// exact"). The chain cannot cycle: each link is strictly smaller in the strict pair order
/// than the one before, so a chain holds at most one entry per active cluster -- checked, and
/// an InternalError is thrown instead of hanging. O(N) best-match queries (about 3 per element);
/// sequential; reentrant.
struct LocallyOrderedBuilder {
    using Config = LocallyOrderedBuilderConfig;

    template <ReducibleDissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {}) {
        detail::MergeState<D> state(elements);
        KdTree<D> index = state.leaf_index(elements, config.index);

        // Chains start from the leaves in k-d leaf order (neighbours one after another, for
        // cache locality), then from the merged clusters in creation order. Any start order
        // gives the same tree; this one is deterministic.
        std::vector<std::uint32_t> starts(elements.size());
        for (std::uint32_t i = 0; i < starts.size(); ++i) starts[i] = i;
        std::sort(starts.begin(), starts.end(), [&](std::uint32_t a, std::uint32_t b) {
            const std::uint32_t la = index.leaf_of(a), lb = index.leaf_of(b);
            return la != lb ? la < lb : a < b;
        });
        std::size_t next_start = 0;
        std::uint32_t merged_cursor = static_cast<std::uint32_t>(elements.size());
        std::vector<std::uint32_t> chain;
        std::size_t active = elements.size();
        while (active > 1) {
            if (chain.empty()) {
                while (next_start < starts.size() && !index.contains(starts[next_start])) ++next_start;
                if (next_start < starts.size()) {
                    chain.push_back(starts[next_start]);
                } else {
                    while (!index.contains(merged_cursor)) ++merged_cursor;
                    chain.push_back(merged_cursor);
                }
            }
            const std::uint32_t a = chain.back();
            const auto best = index.best_match(a, index.entry(a).summary, config.stats);
            if (chain.size() >= 2 && best.partner == chain[chain.size() - 2]) {
                chain.pop_back();
                chain.pop_back();
                const auto merged = state.merge(index.entry(best.partner), index.entry(a), best.d);
                index.remove(a, config.stats);
                index.remove(best.partner, config.stats);
                index.insert(merged);
                --active;
                continue;
            }
            chain.push_back(best.partner);
            if (config.stats) ++config.stats->chain_steps;
            if (chain.size() > active)
                throw InternalError("locally-ordered chain of " + std::to_string(chain.size()) +
                                    " exceeds the " + std::to_string(active) +
                                    " active clusters: the dissimilarity is not reducible as computed");
        }
        if (config.stats) config.stats->merges += elements.size() - 1;
        return std::move(state.tree);
    }
};

} // namespace agglo
