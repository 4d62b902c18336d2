#pragma once

#include <agglo/agglomerative/config.hpp>
#include <agglo/agglomerative/detail/greedy_order.hpp>
#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/core/parallel.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace agglo {

/// Settings of ChainRoundsBuilder: those of the sequential builders (`index` is the tuning of
/// the shared k-d tree) and the rounds'.
struct ChainRoundsBuilderConfig : KdBuilderConfig {
    std::size_t queries_per_thread = 128; ///< a round starts chains until it asks this many per arena thread
    std::size_t grain = 16;               ///< best-match queries per task
    double rebuild_fraction = 0.7;  ///< rebuild the tree, in parallel, below this share of its clusters (not index's)
    std::uint64_t perturb_seed = 0; ///< test hook: non-zero sleeps/yields randomly in every task
};

/// Nearest-neighbour chains (Walter et al., RT 2008, Sec. 3.3) grown side by side in rounds
/// over one k-d tree: a round asks every chain's top for its best match at once, in parallel,
/// then merges the mutual pairs found and updates the tree, serially. Where best matches cross
/// any spatial cut (points in many coordinates), it keeps every thread busy without the border
/// checks of ParallelLocallyOrderedBuilder's parts. Exact, and the same bits for every thread
/// count and schedule: the tree ParallelLocallyOrderedBuilder gives (DESIGN.md, "Chains in
/// rounds"). At least 2N - 2 queries, about 3N measured (no linear bound is proven); O(N)
/// memory, about 60 bytes per element beside the tree; runs in the caller's arena; reentrant.
struct ChainRoundsBuilder {
    using Config = ChainRoundsBuilderConfig;

    template <ReducibleDissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {});

    /// What a stride sample of up to 4096 elements (valid ones) says of the input: over 256
    /// best-match queries on its k-d tree, the mean d evaluations per query and the share of
    /// answers that cross the median of the widest key axis, where spatial parts would have
    /// their border. The rounds pay where both are high (DESIGN.md, "Chains in rounds").
    /// Deterministic; sequential; about a millisecond.
    struct SearchSample {
        double evaluations = 0; ///< d evaluations per query
        double crossing = 0;    ///< share of the answers across the median cut
    };
    template <Dissimilarity D>
    [[nodiscard]] static SearchSample sample_search(std::span<const typename D::Element> elements);
};

template <Dissimilarity D>
ChainRoundsBuilder::SearchSample ChainRoundsBuilder::sample_search(std::span<const typename D::Element> elements) {
    using Entry = typename KdTree<D>::Entry;
    const std::size_t n = elements.size(), sample = std::min<std::size_t>(n, 4096);
    if (sample < 2) return {};
    KdTree<D> index(sample);
    std::vector<Entry> entries(sample);
    KeyRange<D> range;
    for (std::size_t i = 0; i < sample; ++i) {
        const auto element = static_cast<std::uint32_t>(i * n / sample);
        entries[i] = {D::leaf(elements[element]), static_cast<std::uint32_t>(i), element};
        range.add(entries[i].summary);
    }
    const std::size_t axis = range.widest_axis();
    std::vector<double> keys(sample);
    for (std::size_t i = 0; i < sample; ++i) keys[i] = double(D::key(entries[i].summary, axis));
    std::vector<double> sorted = keys;
    std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(sample / 2), sorted.end());
    const double median = sorted[sample / 2];
    index.build(std::move(entries));
    BuildStats stats;
    const std::size_t queries = std::min<std::size_t>(sample, 256);
    std::size_t crossing = 0;
    for (std::size_t k = 0; k < queries; ++k) {
        const auto id = static_cast<std::uint32_t>(k * sample / queries);
        const auto best = index.best_match(id, index.entry(id).summary, &stats);
        crossing += (keys[id] < median) != (keys[best.partner] < median);
    }
    return {double(stats.distance_evaluations) / double(queries), double(crossing) / double(queries)};
}

// Out of the class, so that the explicit instantiations of agglomerative/precompiled.hpp
// are not instantiated again for inlining in every translation unit that includes both.
template <ReducibleDissimilarity D>
ClusterTree ChainRoundsBuilder::build(std::span<const typename D::Element> elements, D, const Config& config) {
    using Scalar = typename D::Scalar;
    using Entry = typename KdTree<D>::Entry;
    constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
    detail::validate_elements<D>(elements);
    const auto n = static_cast<std::uint32_t>(elements.size());
    const parallel::Schedule schedule{2048, config.perturb_seed};
    const std::size_t ids = 2 * std::size_t(n) - 1;
    KdTreeConfig tree_config = config.index;
    tree_config.rebuild_fraction = 0; // rebuilt here, in parallel
    KdTree<D> index = detail::MergeState<D>::leaf_index(elements, tree_config, &schedule);
    // Leaves numbered in the tree's leaf order, in which the chains start: a round's new
    // chains are then neighbours, and so are the entries their queries read.
    std::vector<std::uint32_t> element_of(n);
    index.number_in_leaf_order([&](std::uint32_t id, std::uint32_t element) { element_of[id] = element; });
    auto node = [&](std::uint32_t id) { return id < n ? element_of[id] : id; };
    std::size_t built = n; // clusters at the tree's last build

    // Per cluster id: its best match once asked (`answered`; valid while the partner lives, by
    // (R)), the clusters whose answer it is (a list through `next_pointing`, headed by
    // `pointing`), a first guess for its next query, and whether the next round asks it.
    std::vector<Candidate<Scalar>> best(ids);
    std::vector<std::uint8_t> answered(ids, 0), asked(ids, 0);
    std::vector<std::uint32_t> pointing(ids, none), next_pointing(ids, none), guess(ids, none);
    std::vector<ClusterNode> merges;
    merges.reserve(n - 1);

    const std::size_t per_round = std::max<std::size_t>(1, config.queries_per_thread * parallel::concurrency());
    std::uint32_t next_start = 0; // chains start from the leaves in order, then from merges in creation order
    std::vector<std::uint32_t> round, next;
    auto ask = [&](std::uint32_t c, std::uint32_t first_guess) {
        if (asked[c]) return;
        asked[c] = 1;
        guess[c] = first_guess;
        next.push_back(c);
    };
    auto start_chains = [&] {
        const auto end = static_cast<std::uint32_t>(n + merges.size());
        while (next.size() < per_round && next_start < end) {
            const std::uint32_t c = next_start++;
            if (index.contains(c) && !answered[c]) ask(c, none);
        }
    };
    start_chains();
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    const parallel::Schedule queries{std::max<std::size_t>(1, config.grain), config.perturb_seed};
    while (index.size() > 1) {
        if (next.empty())
            throw InternalError("chain rounds: no cluster to ask with " + std::to_string(index.size()) +
                                " active: the dissimilarity is not reducible as computed");
        std::swap(round, next);
        next.clear();
        // 1. Every top asks the tree, in parallel: the tree is only read until step 3.
        const BuildStats searched = parallel::reduce(
            0, round.size(), queries, BuildStats{},
            [&](std::size_t first, std::size_t last, BuildStats& partial) {
                for (std::size_t i = first; i < last; ++i) {
                    const std::uint32_t c = round[i];
                    const std::uint32_t g = guess[c];
                    const Entry* first_guess = g != none && index.contains(g) ? &index.entry(g) : nullptr;
                    best[c] =
                        index.best_match(c, index.entry(c).summary, config.stats ? &partial : nullptr, first_guess);
                }
            },
            [](BuildStats& total, const BuildStats& partial) { total += partial; });
        if (config.stats) {
            *config.stats += searched;
            ++config.stats->rounds;
        }
        // 2. Mutual pairs: a pair is found by its member asked last (by the first of the round
        // when both were asked in it). `asked` still marks this round's clusters.
        for (const std::uint32_t c : round) answered[c] = 1;
        pairs.clear();
        for (const std::uint32_t c : round) {
            const std::uint32_t b = best[c].partner;
            if (answered[b] && best[b].partner == c && (!asked[b] || c < b)) pairs.emplace_back(c, b);
        }
        for (const std::uint32_t c : round) {
            asked[c] = 0;
            guess[c] = none;
            const std::uint32_t b = best[c].partner;
            next_pointing[c] = pointing[b];
            pointing[b] = c;
        }
        // 3. The merges, in the order found. A cluster whose answer was merged away is asked
        // again only where another answer names it (it is then on a chain), with the merge as
        // its first guess; otherwise it waits to be named, or started, like a new cluster.
        for (const auto& [a, b] : pairs) {
            const auto id = static_cast<std::uint32_t>(n + merges.size());
            const Entry& ea = index.entry(a);
            const Entry& eb = index.entry(b);
            merges.push_back({node(a), node(b), static_cast<double>(best[a].d)});
            const Entry joined = detail::MergeState<D>::joined(ea, eb, id);
            index.replace_pair(a, b, joined, config.stats);
            answered[a] = answered[b] = 0;
            for (const std::uint32_t gone : {a, b}) {
                for (std::uint32_t c = pointing[gone]; c != none; c = next_pointing[c]) {
                    if (c == a || c == b) continue;
                    answered[c] = 0;
                    if (pointing[c] != none) ask(c, id);
                }
                pointing[gone] = none;
            }
        }
        // A merge leaves the joined cluster in its first child's leaf, so the nodes' bounds
        // grow looser as clusters merge: a fresh tree pays for itself well before the
        // sequential builders' rebuild point.
        if (double(index.size()) < config.rebuild_fraction * double(built)) {
            std::vector<Entry> live;
            live.reserve(index.size());
            index.for_each([&](const Entry& e) { live.push_back(e); });
            built = live.size();
            index.build(std::move(live), &schedule);
            if (config.stats) ++config.stats->rebuilds;
        }
        // 4. Answers that name a cluster without an answer ask it next, with the asker as its
        // first guess: the next link of that chain.
        for (const std::uint32_t c : round) {
            if (!index.contains(c)) continue;
            const std::uint32_t b = best[c].partner;
            if (index.contains(b) && !answered[b]) ask(b, c);
        }
        start_chains();
    }
    if (merges.size() != std::size_t(n) - 1) throw InternalError("chain rounds ended with merges missing");
    if (config.stats) config.stats->merges += n - 1;
    return detail::tree_in_greedy_order(n, std::move(merges), schedule);
}

} // namespace agglo
