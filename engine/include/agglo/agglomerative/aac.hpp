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
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <new>
#include <numeric>
#include <span>
#include <string>
#include <type_traits>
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

/// Approximate agglomerative clustering (AAC) of Gu, He, Fatahalian and Blelloch (HPG 2013):
/// the clusters, sorted by the Morton code of their k-d key, split recursively at the highest
/// differing bit; a subset below delta elements merges greedily down to delta / 2 clusters, a
/// larger one from its halves' clusters down to c n^(0.5 - epsilon), the whole set to one.
/// Approximate (heights may invert); the greedy tree at delta > N. About O(N) distance
/// evaluations for epsilon > 0 after the O(N log N) sort; the same bits for every thread count
/// and schedule (DESIGN.md, "AAC and PLOC"); runs in the caller's arena; reentrant.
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

/// A scratch array of n values, held inline up to `Inline` of them (most AAC subsets are that
/// small) and on the heap beyond; the values start uninitialised, even where T has default
/// member initialisers (a byte array implicitly creates them), so a small subset pays nothing
/// for the inline room it leaves unused.
template <class T, std::size_t Inline>
class ScratchArray {
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

public:
    explicit ScratchArray(std::size_t n)
            : heap_(n <= Inline ? nullptr : std::make_unique_for_overwrite<std::byte[]>(n * sizeof(T))),
              data_(std::launder(reinterpret_cast<T*>(n <= Inline ? inline_ : heap_.get()))) {}
    T& operator[](std::size_t i) { return data_[i]; }
    T* begin() { return data_; }

private:
    alignas(T) std::byte inline_[Inline * sizeof(T)];
    std::unique_ptr<std::byte[]> heap_;
    T* data_;
};

/// Subsets up to this many clusters keep every pair's dissimilarity in a matrix (8 MiB of
/// doubles at most), so re-searching a cluster whose match was merged evaluates nothing, and
/// the pairs within a half come from the half's own matrix.
inline constexpr std::size_t aac_matrix_clusters = 1024;

/// A subset's pair dissimilarities, m x m row-major, or none (data null): the pairs within
/// [0, split) and within [split, m) are filled in already where lower_known and upper_known
/// say so, by the halves whose clusters they are.
template <class Scalar>
struct AacPairMatrix {
    Scalar* data = nullptr;
    Candidate<Scalar>* best = nullptr; ///< each cluster's best match within its half, where known
    std::size_t split = 0;
    bool lower_known = false, upper_known = false;
};

/// Where a subset leaves its kept clusters' pair dissimilarities for its parent: the pair (p, q)
/// at data[p * stride + q]; nowhere when data is null.
template <class Scalar>
struct AacKeptPairs {
    Scalar* data = nullptr;
    std::size_t stride = 0;
    Candidate<Scalar>* best = nullptr; ///< where the kept clusters' best matches among them go
    std::uint32_t first = 0;           ///< the parent's place of the first kept cluster
};

/// The cluster of the smallest best-match key among place(0), ..., place(places - 1): d first,
/// the whole key only on a tie in d.
template <class Scalar, class Place, class Key>
std::uint32_t smallest_key(std::size_t places, Place&& place, const Candidate<Scalar>* best, Key&& key) {
    std::uint32_t a = place(0);
    Scalar a_d = best[a].d;
    for (std::size_t p = 0; p < places; ++p) {
        const std::uint32_t i = place(p);
        const Scalar d = best[i].d;
        if (d < a_d || (d == a_d && key(i) < key(a))) a = i, a_d = d;
    }
    return a;
}

/// The kept clusters' pairs and best matches among them into `kept`, for the parent: the
/// clusters at places live[0, size) of the m x m matrix `pairs`, `place` scratch of m entries.
template <class Scalar>
void keep_pairs(AacKeptPairs<Scalar> kept, std::span<const std::uint32_t> live, const Scalar* pairs, std::size_t m,
                const Candidate<Scalar>* best, std::uint32_t* place) {
    const std::size_t size = live.size();
    if (kept.data)
        for (std::size_t p = 0; p < size; ++p)
            for (std::size_t q = 0; q < size; ++q)
                if (q != p) kept.data[p * kept.stride + q] = pairs[live[p] * m + live[q]];
    if (!kept.best) return;
    for (std::size_t p = 0; p < size; ++p) place[live[p]] = static_cast<std::uint32_t>(p);
    for (std::size_t p = 0; p < size; ++p) {
        const Candidate<Scalar>& found = best[live[p]];
        kept.best[p] = found.found() ? Candidate<Scalar>{found.d, found.partner_min, place[found.partner] + kept.first}
                                     : Candidate<Scalar>{};
    }
}

/// Greedy merging of `clusters` down to `target`, each cluster's best match cached and
/// re-searched only when it was one of the merged pair (the brute-force search of AAC's paper),
/// from `matrix` where there is one; the merges take ids first_id, first_id + 1, ...; the lower
/// smallest element goes left; the clusters left end up at the front of `clusters`, in place, in
/// their original order, and their pairs and best matches among them in `kept` when `matrix`
/// has them. Exact greedy steps for any d: the smallest cached key is the smallest pair key, and
/// pair keys are distinct, so the merges depend neither on the clusters' order nor on the order
/// of a scan. O(m^2) distance evaluations for m clusters; returns their number.
template <Dissimilarity D>
std::uint64_t merge_greedily(MergeState<D>& state, std::span<typename MergeState<D>::Entry> clusters,
                             std::size_t target, std::uint32_t first_id, AacPairMatrix<typename D::Scalar> matrix,
                             AacKeptPairs<typename D::Scalar> kept) {
    using Scalar = typename D::Scalar;
    const std::size_t m = clusters.size();
    if (m <= target) return 0;
    constexpr std::size_t inline_clusters = 32;
    Scalar* const pairs = matrix.data;
    // A cluster's best match is ordered by (d, partner's smallest element): the pair order seen
    // from that cluster (core/pair_order.hpp); `partner` holds the partner's place.
    ScratchArray<Candidate<Scalar>, inline_clusters> best(m);
    ScratchArray<std::uint32_t, inline_clusters> smallest(m), live(m), stale(m);
    std::uint64_t evaluations = 0;
    const auto evaluate = [&](std::size_t i, std::size_t j) {
        ++evaluations;
        const Scalar d = D::distance(clusters[i].summary, clusters[j].summary);
        if (pairs) pairs[i * m + j] = pairs[j * m + i] = d;
        return d;
    };
    const auto offer = [&](std::size_t i, Scalar d, std::size_t j) {
        if (best[i].better_than(d, smallest[j])) return;
        best[i] = {d, smallest[j], static_cast<std::uint32_t>(j)};
    };
    std::iota(live.begin(), live.begin() + m, 0u);
    std::fill(best.begin(), best.begin() + m, Candidate<Scalar>{});
    for (std::size_t i = 0; i < m; ++i) smallest[i] = clusters[i].min_element;
    // With a matrix a best match is a scan of a row, the minimum held in registers, rather than
    // an offer to both clusters of every pair (scattered stores, branches hard to predict).
    const auto row_best = [&](std::size_t i, std::size_t from, std::size_t to, Candidate<Scalar> found) {
        const Scalar* const row = pairs + i * m;
        for (std::size_t j = from; j < to; ++j)
            if (!found.better_than(row[j], smallest[j])) found = {row[j], smallest[j], static_cast<std::uint32_t>(j)};
        return found;
    };
    if (!pairs) {
        for (std::size_t i = 0; i < m; ++i)
            for (std::size_t j = i + 1; j < m; ++j) {
                const Scalar d = evaluate(i, j);
                offer(i, d, j);
                offer(j, d, i);
            }
    } else {
        // The pairs within a half that its child did not leave, then the pairs across the halves
        // row by row, each lower cluster's best match taken on the way; a half's own best matches
        // come from its child where it left them.
        const std::size_t split = matrix.split;
        const bool lower_known = matrix.lower_known && matrix.best, upper_known = matrix.upper_known && matrix.best;
        for (std::size_t i = 0; i < m; ++i)
            for (std::size_t j = i + 1; j < (i < split ? split : m); ++j)
                if (!(i < split ? lower_known : upper_known)) evaluate(i, j);
        for (std::size_t i = 0; i < split; ++i) {
            Candidate<Scalar> found = lower_known ? matrix.best[i] : row_best(i, i + 1, split, row_best(i, 0, i, {}));
            for (std::size_t j = split; j < m; ++j) {
                const Scalar d = evaluate(i, j);
                if (!found.better_than(d, smallest[j])) found = {d, smallest[j], static_cast<std::uint32_t>(j)};
            }
            best[i] = found;
        }
        for (std::size_t i = split; i < m; ++i)
            best[i] =
                row_best(i, 0, split, upper_known ? matrix.best[i] : row_best(i, i + 1, m, row_best(i, split, i, {})));
    }
    const auto key = [&](std::uint32_t i) { return PairKey<Scalar>::of(best[i].d, smallest[i], best[i].partner_min); };
    std::size_t size = m; // live[0, size) are the clusters' places in `clusters`
    while (size > target) {
        // d first, the whole key only on a tie in d. With a matrix the scan runs over every place
        // in order, a merged-away one never the smallest (below).
        const auto every_place = [](std::size_t p) { return static_cast<std::uint32_t>(p); };
        const auto live_place = [&](std::size_t p) { return live[p]; };
        const std::uint32_t a =
            pairs ? smallest_key(m, every_place, best.begin(), key) : smallest_key(size, live_place, best.begin(), key);
        const std::uint32_t b = best[a].partner;
        const bool a_left = smallest[a] < smallest[b];
        clusters[a] = state.merge_into(first_id++, clusters[a_left ? a : b], clusters[a_left ? b : a], best[a].d);
        smallest[a] = std::min(smallest[a], smallest[b]);
        *std::find(live.begin(), live.begin() + size, b) = live[size - 1];
        --size;
        // b's place from now on: key (+inf, none, none) and d = +inf to every cluster, so that the
        // scans of whole rows and of every place pass over it.
        best[b] = {};
        smallest[b] = std::numeric_limits<std::uint32_t>::max();
        if (pairs) pairs[a * m + b] = std::numeric_limits<Scalar>::infinity();
        // Every other cluster against the union: its best match unless its old one was merged.
        std::size_t stale_count = 0;
        Candidate<Scalar> found_a;
        for (std::size_t p = 0; p < size; ++p) {
            const std::uint32_t i = live[p];
            if (i == a) continue;
            const Scalar d = evaluate(i, a);
            if (pairs) pairs[i * m + b] = std::numeric_limits<Scalar>::infinity();
            if (!found_a.better_than(d, smallest[i])) found_a = {d, smallest[i], i};
            if (best[i].partner == a || best[i].partner == b) stale[stale_count++] = i;
            else offer(i, d, a);
        }
        best[a] = found_a;
        // The parent takes the kept clusters' best matches among them too.
        if (size > target || (pairs && kept.best))
            for (std::size_t s = 0; s < stale_count; ++s) {
                const std::uint32_t i = stale[s];
                if (pairs) {
                    best[i] = size > 1 ? row_best(i, i + 1, m, row_best(i, 0, i, {})) : Candidate<Scalar>{};
                    continue;
                }
                Candidate<Scalar> found;
                for (std::size_t p = 0; p < size; ++p) {
                    const std::uint32_t j = live[p];
                    if (j != i) {
                        const Scalar d = evaluate(i, j);
                        if (!found.better_than(d, smallest[j])) found = {d, smallest[j], j};
                    }
                }
                best[i] = found;
            }
    }
    // Ascending places move down, never onto a place still to be read.
    std::sort(live.begin(), live.begin() + size);
    for (std::size_t p = 0; p < size; ++p) clusters[p] = clusters[live[p]];
    if (pairs)
        keep_pairs(kept, std::span<const std::uint32_t>(live.begin(), size), pairs, m, best.begin(), stale.begin());
    return evaluations;
}

} // namespace detail

// Out of the class, so that the explicit instantiations of agglomerative/precompiled.hpp
// are not instantiated again for inlining in every translation unit that includes both.
template <Dissimilarity D>
ClusterTree AacBuilder::build(std::span<const typename D::Element> elements, D, const Config& config) {
    using State = detail::MergeState<D>;
    using Entry = typename State::Entry;
    using Scalar = typename D::Scalar;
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
    // A subset's halves leave their kept clusters' pairs in its matrix (if it has one), so it
    // evaluates only the pairs across the halves, and returns whether it left its own in `kept`.
    const auto run = [&](const auto& self, std::uint32_t index, std::uint32_t first_id,
                         detail::AacKeptPairs<Scalar> kept) -> bool {
        const detail::AacSubset& subset = plan.subsets[index];
        const bool leaf = subset.mid == subset.last;
        const std::size_t inputs =
            leaf ? subset.last - subset.first : plan.subsets[subset.lower].kept + plan.subsets[subset.upper].kept;
        const bool cached = inputs > subset.kept && inputs <= detail::aac_matrix_clusters;
        detail::ScratchArray<Scalar, 1024> pairs(cached ? inputs * inputs : 0);
        detail::ScratchArray<Candidate<Scalar>, 32> halves_best(cached ? inputs : 0);
        detail::AacPairMatrix<Scalar> matrix{cached ? pairs.begin() : nullptr, cached ? halves_best.begin() : nullptr};
        if (!leaf) {
            const detail::AacSubset &lower = plan.subsets[subset.lower], &upper = plan.subsets[subset.upper];
            const detail::AacKeptPairs<Scalar> lower_kept{matrix.data, inputs, matrix.best, 0},
                upper_kept{matrix.data ? matrix.data + lower.kept * (inputs + 1) : nullptr, inputs,
                           matrix.best ? matrix.best + lower.kept : nullptr, lower.kept};
            const auto lower_task = [&] { matrix.lower_known = self(self, subset.lower, first_id, lower_kept); };
            const auto upper_task = [&] {
                matrix.upper_known = self(self, subset.upper, first_id + lower.merges, upper_kept);
            };
            if (subset.last - subset.first > grain)
                parallel::invoke(config.schedule, subset.first, lower_task, upper_task);
            else lower_task(), upper_task();
            first_id += lower.merges + upper.merges;
            // The upper half's clusters move down to follow the lower half's.
            std::copy(clusters.begin() + std::ptrdiff_t(upper.first),
                      clusters.begin() + std::ptrdiff_t(upper.first + upper.kept),
                      clusters.begin() + std::ptrdiff_t(lower.first + lower.kept));
            matrix.split = lower.kept;
        }
        evaluations[index] = detail::merge_greedily<D>(state, std::span<Entry>(clusters).subspan(subset.first, inputs),
                                                       subset.kept, first_id, matrix, kept);
        return cached && kept.data;
    };
    run(run, 0, static_cast<std::uint32_t>(elements.size()), {});
    if (config.stats) {
        config.stats->merges += elements.size() - 1;
        for (const std::uint64_t e : evaluations) config.stats->distance_evaluations += e;
    }
    return std::move(state.tree);
}

} // namespace agglo
