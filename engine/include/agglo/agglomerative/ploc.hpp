#pragma once

#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/agglomerative/detail/morton_order.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/core/parallel.hpp>

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

namespace agglo {

/// Settings of PlocBuilder.
struct PlocBuilderConfig {
    std::uint32_t radius = 16;     ///< clusters searched on either side in Morton order; >= 1
    parallel::Schedule schedule{}; ///< chunks of the parallel loops (and the tests' perturbation)
    BuildStats* stats = nullptr;   ///< where to add work counters; null to skip
};

/// Parallel locally-ordered clustering (PLOC) of Meister and Bittner (IEEE TVCG 2018): clusters in
/// the Morton order of their k-d key each search the `radius` clusters on either side, every mutual
/// best pair merges at once into the pair's first place, until one is left. Approximate; the greedy
/// tree at radius >= N - 1 for a reducible d (DESIGN.md, "AAC and PLOC"). O(N r) distance
/// evaluations per round, about O(log N) rounds on spatial data; the same bits for every thread
/// count and schedule; runs in the caller's arena; reentrant.
struct PlocBuilder {
    using Config = PlocBuilderConfig;

    template <Dissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {});
};

// Out of the class, so that the explicit instantiations of agglomerative/precompiled.hpp
// are not instantiated again for inlining in every translation unit that includes both.
template <Dissimilarity D>
ClusterTree PlocBuilder::build(std::span<const typename D::Element> elements, D, const Config& config) {
    using State = detail::MergeState<D>;
    using Entry = typename State::Entry;
    using Scalar = typename D::Scalar;
    if (config.radius == 0) throw InputError("PLOC radius 0: at least 1 neighbour on each side is needed");
    State state(elements);
    const parallel::Schedule& schedule = config.schedule;
    const std::size_t n = elements.size();
    std::vector<Entry> clusters = detail::morton_order<D>(elements, schedule).leaves;

    constexpr std::uint32_t none = 0xffffffffu;
    std::vector<std::uint32_t> partner;
    std::vector<Scalar> partner_d;
    std::vector<std::uint64_t> before; // per position: (merges << 32) + kept clusters before it
    std::vector<Entry> next;
    std::uint32_t next_id = static_cast<std::uint32_t>(n);
    std::uint64_t rounds = 0, evaluations = 0;
    while (clusters.size() > 1) {
        const std::size_t m = clusters.size(), r = std::min<std::size_t>(config.radius, m - 1);
        partner.assign(m, none);
        partner_d.resize(m);
        // Every cluster's best match in its window, by the global pair key, which is a strict
        // total order: the smallest pair of any window is mutual, so every round merges.
        parallel::for_chunks(0, m, schedule, [&](std::size_t first, std::size_t last) {
            for (std::size_t i = first; i < last; ++i) {
                const std::size_t lo = i >= r ? i - r : 0, hi = std::min(m - 1, i + r);
                PairKey<Scalar> best{};
                for (std::size_t j = lo; j <= hi; ++j) {
                    if (j == i) continue;
                    const auto key = PairKey<Scalar>::of(D::distance(clusters[i].summary, clusters[j].summary),
                                                         clusters[i].min_element, clusters[j].min_element);
                    if (partner[i] == none || key < best) {
                        best = key;
                        partner[i] = static_cast<std::uint32_t>(j);
                    }
                }
                partner_d[i] = best.d;
            }
        });
        if (config.stats) // the window sizes summed: r on each side, cut at both ends
            for (std::size_t i = 0; i < m; ++i) evaluations += std::min(m - 1, i + r) - (i >= r ? i - r : 0);
        const auto merges_here = [&](std::size_t i) { return partner[i] > i && partner[partner[i]] == i; };
        const auto merged_away = [&](std::size_t i) { return partner[i] < i && partner[partner[i]] == i; };
        const std::uint64_t totals = parallel::exclusive_scan(m, schedule, before, [&](std::size_t i) -> std::uint64_t {
            return (std::uint64_t{merges_here(i)} << 32) + std::uint64_t{!merged_away(i)};
        });
        next.resize(static_cast<std::uint32_t>(totals));
        parallel::for_chunks(0, m, schedule, [&](std::size_t first, std::size_t last) {
            for (std::size_t i = first; i < last; ++i) {
                if (merged_away(i)) continue;
                const auto slot = static_cast<std::uint32_t>(before[i]);
                if (!merges_here(i)) {
                    next[slot] = clusters[i];
                    continue;
                }
                const auto id = next_id + static_cast<std::uint32_t>(before[i] >> 32);
                next[slot] = state.merge_into(id, clusters[i], clusters[partner[i]], partner_d[i]);
            }
        });
        next_id += static_cast<std::uint32_t>(totals >> 32);
        clusters.swap(next);
        ++rounds;
    }
    if (config.stats) {
        config.stats->merges += n - 1;
        config.stats->distance_evaluations += evaluations;
        config.stats->rounds += rounds;
    }
    return std::move(state.tree);
}

} // namespace agglo
