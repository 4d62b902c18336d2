#pragma once

#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/agglomerative/detail/morton_order.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/core/parallel.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace agglo {

/// Settings of AacBuilder. The paper's two settings: delta 20, epsilon 0.1 ("HQ", the default)
/// and delta 4, epsilon 0.2 ("fast").
struct AacBuilderConfig {
    std::uint32_t delta = 20;      ///< subsets below this size are clustered directly, to delta / 2 clusters; >= 2
    double epsilon = 0.1;          ///< a subset of n keeps c n^(0.5 - epsilon) clusters for its parent; 0 to 0.5
    parallel::Schedule schedule{}; ///< subsets above `grain` elements split into two tasks (and the perturbation)
    BuildStats* stats = nullptr;   ///< where to add work counters; null to skip
};

/// Approximate agglomerative clustering (AAC) of Gu, He, Fatahalian and Blelloch (HPG 2013): the
/// clusters are sorted by the Morton code of their k-d key and the set is split recursively at
/// the highest bit in which a subset's codes differ (in the middle where they are all equal); a
/// subset below delta elements is merged greedily down to f(delta) = delta / 2 clusters, a larger
/// one greedily from the union of its halves' clusters down to f(n) = c n^(0.5 - epsilon) with
/// c = delta^(0.5 + epsilon) / 2, the whole set down to one. Each greedy step sees its subset
/// only, so the tree is approximate and heights may invert; at delta > N the whole set is one
/// subset and the tree is the greedy one, for any d. About O(N) distance evaluations for
/// epsilon > 0 (a level of subsets of n elements costs N n^(-2 epsilon)) after the O(N log N)
/// sort. Every subset's clusters are a function of its elements alone and
/// its merges take ids counted before any merging (the sequential recursion's order), so the
/// tree is the same bits for every thread count and schedule; runs in the caller's task arena;
/// reentrant.
struct AacBuilder {
    using Config = AacBuilderConfig;

    template <Dissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {});
};

namespace detail {

/// One subset of AacBuilder's recursion: elements [first, last) in Morton order, split into
/// [first, mid) and [mid, last) unless it is a leaf subset (mid == last).
struct AacSubset {
    std::size_t first = 0, mid = 0, last = 0;
    std::uint32_t lower = 0, upper = 0; ///< plan indices of the halves; unused in a leaf subset
    std::uint32_t kept = 0;             ///< clusters it hands to its parent
    std::uint32_t merges = 0;           ///< merges in it, its halves' included
};

/// AacBuilder's recursion laid out before any merging, from the sorted codes alone: which
/// subsets there are, how many clusters each keeps and so how many merges each makes, which
/// fixes the ids of every subset's merges. Subsets in pre-order, the whole set first.
class AacPlan {
public:
    AacPlan(std::span<const std::uint64_t> codes, const AacBuilderConfig& config)
            : codes_(codes), delta_(config.delta), alpha_(0.5 - config.epsilon),
              scale_(0.5 * std::pow(double(config.delta), 0.5 + config.epsilon)) {
        subsets.reserve(2 * (codes.size() / std::max<std::size_t>(1, delta_ / 2)) + 1);
        add(0, codes.size(), true);
    }

    std::vector<AacSubset> subsets;

private:
    std::span<const std::uint64_t> codes_;
    std::size_t delta_;
    double alpha_, scale_;

    /// f(n), the clusters a subset of n elements keeps; at least 1.
    [[nodiscard]] std::size_t reduced(std::size_t n) const {
        return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(scale_ * std::pow(double(n), alpha_))));
    }

    /// The first position whose code has the highest bit set in which the subset's codes differ
    /// (sorted codes share every bit above it); the middle when all codes are equal.
    [[nodiscard]] std::size_t split(std::size_t first, std::size_t last) const {
        const std::uint64_t low = codes_[first], high = codes_[last - 1];
        if (low == high) return first + (last - first) / 2;
        const std::uint64_t bit = std::uint64_t{1} << (63 - std::countl_zero(low ^ high));
        return static_cast<std::size_t>(std::partition_point(codes_.begin() + std::ptrdiff_t(first),
                                                             codes_.begin() + std::ptrdiff_t(last),
                                                             [bit](std::uint64_t code) { return (code & bit) == 0; }) -
                                        codes_.begin());
    }

    std::uint32_t add(std::size_t first, std::size_t last, bool whole_set = false) {
        const auto index = static_cast<std::uint32_t>(subsets.size());
        subsets.push_back({first, last, last});
        const std::size_t n = last - first;
        std::size_t inputs = n, merges_below = 0;
        const std::size_t target = whole_set    ? 1
                                   : n < delta_ ? (delta_ + 1) / 2
                                                : reduced(n); // (delta + 1) / 2 = f(delta)
        if (n >= delta_) {
            const std::size_t mid = split(first, last);
            const std::uint32_t lower = add(first, mid);
            const std::uint32_t upper = add(mid, last);
            AacSubset& subset = subsets[index];
            subset.mid = mid;
            subset.lower = lower;
            subset.upper = upper;
            inputs = subsets[lower].kept + subsets[upper].kept;
            merges_below = subsets[lower].merges + subsets[upper].merges;
        }
        AacSubset& subset = subsets[index];
        subset.kept = static_cast<std::uint32_t>(std::min(inputs, target));
        subset.merges = static_cast<std::uint32_t>(merges_below + inputs - subset.kept);
        return index;
    }
};

/// Greedy merging of `clusters` down to `target`, each cluster's best match cached and
/// re-searched only when it was one of the merged pair (the brute-force search of AAC's paper);
/// the merges take ids first_id, first_id + 1, ...; the lower smallest element goes left; the
/// clusters left end up at the front of `clusters`, in place. Exact greedy steps for any d: the
/// smallest cached key is the smallest pair key. O(m^2) distance evaluations for m clusters;
/// returns their number.
template <Dissimilarity D>
std::uint64_t merge_greedily(MergeState<D>& state, std::span<typename MergeState<D>::Entry> clusters,
                             std::size_t target, std::uint32_t first_id) {
    using Key = PairKey<typename D::Scalar>;
    using Entry = typename MergeState<D>::Entry;
    std::size_t size = clusters.size();
    if (size <= target) return 0;
    const auto key = [&](const Entry& a, const Entry& b) {
        return Key::of(D::distance(a.summary, b.summary), a.min_element, b.min_element);
    };
    std::vector<Key> best(size);
    std::vector<std::uint32_t> partner(size);
    std::uint64_t evaluations = size * (size - 1) / 2;
    for (std::size_t i = 0; i < size; ++i)
        for (std::size_t j = i + 1; j < size; ++j) {
            const Key k = key(clusters[i], clusters[j]);
            if ((i == 0 && j == 1) || k < best[i]) best[i] = k, partner[i] = static_cast<std::uint32_t>(j);
            if (i == 0 || k < best[j]) best[j] = k, partner[j] = static_cast<std::uint32_t>(i);
        }
    const auto search = [&](std::size_t i) {
        bool found = false;
        for (std::size_t j = 0; j < size; ++j) {
            if (j == i) continue;
            const Key k = key(clusters[i], clusters[j]);
            if (!found || k < best[i]) best[i] = k, partner[i] = static_cast<std::uint32_t>(j);
            found = true;
        }
        evaluations += size - 1;
    };
    std::vector<std::uint32_t> stale;
    while (size > target) {
        std::size_t a = 0;
        for (std::size_t i = 1; i < size; ++i)
            if (best[i] < best[a]) a = i;
        const std::size_t b = partner[a], keep = std::min(a, b), gone = std::max(a, b);
        const bool a_left = clusters[a].min_element < clusters[b].min_element;
        clusters[keep] = state.merge_into(first_id++, clusters[a_left ? a : b], clusters[a_left ? b : a], best[a].d);
        // Every other cluster against the union: its best match unless its old one was merged.
        stale.clear();
        bool found = false;
        for (std::size_t i = 0; i < size; ++i) {
            if (i == keep || i == gone) continue;
            const Key k = key(clusters[i], clusters[keep]);
            if (!found || k < best[keep]) best[keep] = k, partner[keep] = static_cast<std::uint32_t>(i);
            found = true;
            if (partner[i] == a || partner[i] == b) stale.push_back(static_cast<std::uint32_t>(i));
            else if (k < best[i]) best[i] = k, partner[i] = static_cast<std::uint32_t>(keep);
        }
        evaluations += size - 2;
        // The last cluster moves into the freed place.
        const std::size_t last = --size;
        if (gone != last) {
            clusters[gone] = clusters[last];
            best[gone] = best[last];
            partner[gone] = partner[last];
            for (std::size_t i = 0; i < size; ++i)
                if (partner[i] == last) partner[i] = static_cast<std::uint32_t>(gone);
            for (std::uint32_t& i : stale)
                if (i == last) i = static_cast<std::uint32_t>(gone);
        }
        if (size > target)
            for (const std::uint32_t i : stale) search(i);
    }
    return evaluations;
}

} // namespace detail

// Out of the class, so that the explicit instantiations of agglomerative/precompiled.hpp
// are not instantiated again for inlining in every translation unit that includes both.
template <Dissimilarity D>
ClusterTree AacBuilder::build(std::span<const typename D::Element> elements, D, const Config& config) {
    using State = detail::MergeState<D>;
    using Entry = typename State::Entry;
    if (config.delta < 2) throw InputError("AAC delta " + std::to_string(config.delta) + ": at least 2 is needed");
    if (!(config.epsilon >= 0.0 && config.epsilon <= 0.5))
        throw InputError("AAC epsilon " + std::to_string(config.epsilon) + ": must lie in [0, 0.5]");
    State state(elements);
    detail::MortonOrder<D> order = detail::morton_order<D>(elements, config.schedule);
    const detail::AacPlan plan(order.codes, config);
    std::vector<std::uint64_t> evaluations(plan.subsets.size(), 0);
    // A subset merges in place in its own range of `clusters` and leaves its kept clusters at
    // the front of it, so concurrent subsets touch disjoint entries.
    std::vector<Entry>& clusters = order.leaves;
    const std::size_t grain = std::max<std::size_t>(2, config.schedule.grain);
    const auto run = [&](const auto& self, std::uint32_t index, std::uint32_t first_id) -> void {
        const detail::AacSubset& subset = plan.subsets[index];
        std::size_t inputs = subset.last - subset.first;
        if (subset.mid != subset.last) {
            const detail::AacSubset &lower = plan.subsets[subset.lower], &upper = plan.subsets[subset.upper];
            const auto lower_task = [&] { self(self, subset.lower, first_id); };
            const auto upper_task = [&] { self(self, subset.upper, first_id + lower.merges); };
            if (subset.last - subset.first > grain)
                parallel::invoke(config.schedule, subset.first, lower_task, upper_task);
            else lower_task(), upper_task();
            first_id += lower.merges + upper.merges;
            // The upper half's clusters move down to follow the lower half's.
            std::copy(clusters.begin() + std::ptrdiff_t(upper.first),
                      clusters.begin() + std::ptrdiff_t(upper.first + upper.kept),
                      clusters.begin() + std::ptrdiff_t(lower.first + lower.kept));
            inputs = lower.kept + upper.kept;
        }
        evaluations[index] = detail::merge_greedily<D>(state, std::span<Entry>(clusters).subspan(subset.first, inputs),
                                                       subset.kept, first_id);
    };
    run(run, 0, static_cast<std::uint32_t>(elements.size()));
    if (config.stats) {
        config.stats->merges += elements.size() - 1;
        for (const std::uint64_t e : evaluations) config.stats->distance_evaluations += e;
    }
    return std::move(state.tree);
}

} // namespace agglo
