#pragma once

#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>

#include <string>
#include <vector>

namespace agglo {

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
    struct Config {
        KdTreeConfig index{};        ///< leaf size and rebuild policy of the k-d tree
        BuildStats* stats = nullptr; ///< where to add work counters; null to skip
    };

    template <ReducibleDissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {}) {
        detail::MergeState<D> state(elements);
        KdTree<D> index = state.leaf_index(config.index);
        std::vector<std::uint8_t> alive(state.summary.size(), 0);
        std::fill(alive.begin(), alive.begin() + std::ptrdiff_t(elements.size()), 1);

        std::vector<std::uint32_t> chain;
        std::uint32_t start_cursor = 0; // chains start at the lowest live id: deterministic
        std::size_t active = elements.size();
        while (active > 1) {
            if (chain.empty()) {
                while (!alive[start_cursor]) ++start_cursor;
                chain.push_back(start_cursor);
            }
            const std::uint32_t a = chain.back();
            const auto best = index.best_match(a, state.summary[a], config.stats);
            if (chain.size() >= 2 && best.partner == chain[chain.size() - 2]) {
                chain.pop_back();
                chain.pop_back();
                const std::uint32_t merged = state.merge(best.partner, a, best.d);
                alive[a] = alive[best.partner] = 0;
                alive[merged] = 1;
                index.remove(a, config.stats);
                index.remove(best.partner, config.stats);
                index.insert(state.entry(merged));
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
