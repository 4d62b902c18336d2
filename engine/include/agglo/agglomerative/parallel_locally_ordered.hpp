#pragma once

#include <agglo/agglomerative/chain_rounds.hpp>
#include <agglo/agglomerative/config.hpp>
#include <agglo/agglomerative/detail/greedy_order.hpp>
#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/agglomerative/detail/nn_chain.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/core/parallel.hpp>

#include <algorithm>
#include <atomic>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

namespace agglo {

/// Settings of ParallelLocallyOrderedBuilder: those of the sequential builders (`index` is the
/// tuning of every part's k-d tree) and the parallel ones.
struct ParallelLocallyOrderedBuilderConfig : KdBuilderConfig {
    std::size_t parts_per_thread = 1; ///< spatial parts per arena thread: load balance against border work
    std::size_t parts = 0;            ///< fixed part count (tests); 0: 1 on one thread, else parts_per_thread x threads
    std::size_t min_part_clusters = 2048; ///< a phase has at most clusters / this many parts (so one below twice it)
    double min_phase_progress = 0.25;    ///< a phase that merges under this share of its clusters halves the part count
    std::uint64_t perturb_seed = 0;      ///< test hook: non-zero sleeps/yields randomly in every task
    double rounds_from_evaluations = 60; ///< ChainRoundsBuilder on 2+ threads from this sample_search cost...
    double rounds_from_crossing = 0.04;  ///< ...and this share of answers across the cut (0, 0: always)
};

/// Parallel locally-ordered clustering: Walter et al.'s nearest-neighbour chains (RT 2008, Sec.
/// 3.3) run by many threads in phases. Median cuts split the active clusters into parts, each with
/// a k-d tree and a lock-free chain task, which uses only answers that no other part's cluster beats
/// (frozen bounds), else parks. Exact, and the same bits for every thread count, part count and
/// schedule (DESIGN.md, "The parallel builder"). O(N) chain queries plus border checks, O(N log N)
/// per phase over O(log N) phases, O(N) memory; runs in the caller's arena; reentrant. Where a
/// sample's queries are expensive and cross the cuts (ChainRoundsBuilder::sample_search: points
/// in several coordinates), it runs ChainRoundsBuilder instead: the same tree.
struct ParallelLocallyOrderedBuilder {
    using Config = ParallelLocallyOrderedBuilderConfig;

    template <ReducibleDissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {});

private:
    /// Whether ChainRoundsBuilder beats the parts here: queries expensive enough to outweigh its
    /// serial steps, and answers that cross the parts' borders (DESIGN.md, "Chains in rounds").
    template <class D>
    static bool rounds_pay(std::span<const typename D::Element> elements, const Config& config) {
        const ChainRoundsBuilder::SearchSample sample = ChainRoundsBuilder::sample_search<D>(elements);
        return sample.evaluations >= config.rounds_from_evaluations && sample.crossing >= config.rounds_from_crossing;
    }

    /// What every phase shares: its clusters, the record of all merges so far, and `order`,
    /// the clusters' positions by part (in each part's k-d leaf order once the part is built),
    /// through which the parts read each other's frozen entries.
    template <class D>
    struct Phase {
        using Entry = typename KdTree<D>::Entry;
        std::span<const typename D::Element> elements; ///< the first phase's clusters are these leaves
        std::vector<Entry> entries;                    ///< later phases' clusters, left over by the one before
        std::vector<std::uint32_t> order;
        std::vector<ClusterNode> merges; ///< merge k is output node N + k, children by cluster id
        std::size_t made = 0;            ///< merges recorded so far

        [[nodiscard]] bool leaves() const { return entries.empty(); }
        [[nodiscard]] Entry entry(std::uint32_t i) const {
            return leaves() ? detail::MergeState<D>::leaf(elements, i) : entries[i];
        }
        [[nodiscard]] std::uint32_t id(std::uint32_t i) const { return leaves() ? i : entries[i].id; }
    };

    /// One spatial part of a phase: the clusters order[begin, begin + size). They have local
    /// ids: 0..size-1 for those it starts with, numbered in its k-d tree's leaf order, in which
    /// the chains start (order[begin + id] is their position in the phase), and size.. for the
    /// merges it makes, whose records go to merges[scratch..] (a range no other part writes)
    /// with local child ids until gather() renames and packs them. Cache-line aligned: a part's
    /// task writes its own tree while the others read its frozen fields.
    template <class D>
    struct alignas(64) Part {
        KdTree<D> index;
        typename KdTree<D>::Bounds frozen; ///< the index's bounds at the start of the phase
        std::size_t begin = 0;
        std::uint32_t size = 0;
        std::uint32_t merges = 0;
        std::size_t scratch = 0;
    };

    /// Permutes phase.order (all active clusters) into `count` runs by recursive median cuts on
    /// the widest key axis, ties by smallest element (a function of the clusters only); returns
    /// where each run starts, and the end.
    template <class D>
    static std::vector<std::size_t> median_cuts(Phase<D>& phase, std::size_t count,
                                                const parallel::Schedule& schedule) {
        std::vector<std::uint32_t>& order = phase.order;
        std::vector<std::size_t> bounds(count + 1);
        bounds[count] = order.size();
        auto split = [&](auto&& self, std::size_t begin, std::size_t end, std::size_t first,
                         std::size_t parts) -> void {
            bounds[first] = begin;
            if (parts == 1) return;
            const std::size_t axis = parallel::reduce(
                                         begin, end, schedule, KeyRange<D>{},
                                         [&](std::size_t first, std::size_t last, KeyRange<D>& range) {
                                             for (std::size_t i = first; i < last; ++i)
                                                 range.add(phase.entry(order[i]).summary);
                                         },
                                         [](KeyRange<D>& total, const KeyRange<D>& range) { total.join(range); })
                                         .widest_axis();
            const std::size_t left_parts = parts / 2;
            const std::size_t mid = begin + (end - begin) * left_parts / parts;
            // The median by key, ties by smallest element, in place on `order`: a flat copy of
            // the keys would raise the peak memory by a quarter, since freeing it moves glibc's
            // mmap threshold and the parts' buffers then stay resident.
            auto by_key = [&, axis](std::uint32_t a, std::uint32_t b) {
                const auto ea = phase.entry(a), eb = phase.entry(b);
                const double ka = double(D::key(ea.summary, axis)), kb = double(D::key(eb.summary, axis));
                return ka < kb || (ka == kb && ea.min_element < eb.min_element);
            };
            std::nth_element(order.begin() + std::ptrdiff_t(begin), order.begin() + std::ptrdiff_t(mid),
                             order.begin() + std::ptrdiff_t(end), by_key);
            parallel::invoke([&] { self(self, begin, mid, first, left_parts); },
                             [&] { self(self, mid, end, first + left_parts, parts - left_parts); });
        };
        split(split, 0, order.size(), 0, count);
        return bounds;
    }

    /// Splits the phase's `active` clusters into `count` parts (median_cuts), builds each part's
    /// k-d tree and, when there are several, freezes its bounds and writes its clusters into
    /// phase.order in the tree's leaf order, where the other parts find them.
    template <class D>
    static std::vector<Part<D>> cut(Phase<D>& phase, std::size_t active, std::size_t count, const Config& config,
                                    const parallel::Schedule& schedule) {
        using Entry = typename KdTree<D>::Entry;
        std::vector<std::uint32_t>& order = phase.order;
        order.resize(active);
        for (std::uint32_t i = 0; i < active; ++i) order[i] = i;
        const std::vector<std::size_t> bounds = median_cuts(phase, count, schedule);

        std::vector<Part<D>> parts;
        parts.reserve(count);
        std::size_t scratch = phase.made;
        for (std::size_t p = 0; p < count; ++p) {
            const auto size = static_cast<std::uint32_t>(bounds[p + 1] - bounds[p]);
            parts.push_back({KdTree<D>(2 * std::size_t(size) - 1, config.index), {}, bounds[p], size, 0, scratch});
            scratch += size - 1;
        }
        parallel::for_chunks(0, count, parallel::Schedule{1, schedule.perturb_seed}, [&](std::size_t b, std::size_t e) {
            for (std::size_t p = b; p < e; ++p) {
                Part<D>& part = parts[p];
                const auto first = order.begin() + std::ptrdiff_t(part.begin);
                // Only while the part is cut: once its clusters are numbered in leaf order,
                // order[begin + id] names them.
                std::vector<std::uint32_t> source_of(first, first + part.size);
                std::vector<Entry> local(part.size);
                for (std::uint32_t i = 0; i < part.size; ++i) {
                    local[i] = phase.entry(source_of[i]);
                    local[i].id = i;
                }
                // A lone part has the whole arena to itself: build its tree in parallel then.
                part.index.build(std::move(local), count == 1 ? &schedule : nullptr);
                part.index.number_in_leaf_order(
                    [&](std::uint32_t id, std::uint32_t old) { first[std::ptrdiff_t(id)] = source_of[old]; });
                if (count > 1) part.frozen = part.index.bounds();
            }
        });
        return parts;
    }

    /// The sequential chain algorithm (detail::follow_chains, as in LocallyOrderedBuilder) on
    /// part p, where an answer that a frozen cluster of another part could beat is not usable:
    /// its chain is parked for the next phase. Returns false when `stop` ended it first (never
    /// for a lone part, which always finishes the build).
    template <class D>
    static bool run_chains(Phase<D>& phase, std::vector<Part<D>>& parts, std::size_t p, const std::atomic<bool>& stop,
                           BuildStats* stats) {
        using Entry = typename KdTree<D>::Entry;
        Part<D>& part = parts[p];
        const std::uint32_t size = part.size;
        const bool alone = parts.size() == 1;
        auto beatable = [&](const typename D::Summary& summary, const Candidate<typename D::Scalar>& best) {
            for (std::size_t q = 0; q < parts.size(); ++q) {
                if (q == p) continue;
                const std::size_t begin = parts[q].begin;
                auto beats = [&](std::uint32_t k) {
                    const auto frozen = phase.entry(phase.order[begin + k]);
                    return Candidate<typename D::Scalar>{D::distance(summary, frozen.summary), frozen.min_element}
                        .better_than(best);
                };
                if (parts[q].frozen.may_hold_better(summary, best, beats)) return true;
            }
            return false;
        };
        std::uint32_t merges = 0; // counted here, stored once: the other parts read this Part
        const bool finished = detail::follow_chains(
            part.index, detail::FirstIds{size}, size,
            detail::ChainHooks{
                [&] { return !alone && stop.load(std::memory_order_relaxed); },
                [&](const Entry& entry, const Candidate<typename D::Scalar>& best) {
                    return alone || !beatable(entry.summary, best);
                },
                [&](std::uint32_t merged, const Entry& partner, const Entry& entry, typename D::Scalar d) {
                    phase.merges[part.scratch + (merged - size)] = {partner.id, entry.id, static_cast<double>(d)};
                    ++merges;
                    return detail::MergeState<D>::joined(partner, entry, merged);
                }},
            stats);
        part.merges = merges;
        return finished;
    }

    /// Ends a phase: renames every part's merge records to cluster ids (the parts' merges in
    /// part order, each part's in its order), packs them after the merges already made, and
    /// makes the clusters still active the next phase's. Returns how many there are.
    template <class D>
    static std::size_t gather(Phase<D>& phase, std::vector<Part<D>>& parts, const parallel::Schedule& schedule) {
        const std::size_t n = phase.elements.size();
        std::vector<std::size_t> first_merge(parts.size()), first_left(parts.size() + 1, 0);
        std::size_t next = phase.made;
        for (std::size_t p = 0; p < parts.size(); ++p) {
            first_merge[p] = next;
            next += parts[p].merges;
            first_left[p + 1] = first_left[p] + (parts[p].size - parts[p].merges);
        }
        auto global = [&](std::size_t p, NodeIndex local) {
            const Part<D>& part = parts[p];
            return local < part.size ? phase.id(phase.order[part.begin + local])
                                     : static_cast<NodeIndex>(n + first_merge[p] + (local - part.size));
        };
        // In place, in part order: a record only moves down, and never over one not yet read.
        for (std::size_t p = 0; p < parts.size(); ++p)
            for (std::uint32_t k = 0; k < parts[p].merges; ++k) {
                ClusterNode node = phase.merges[parts[p].scratch + k];
                node.left = global(p, node.left);
                node.right = global(p, node.right);
                phase.merges[first_merge[p] + k] = node;
            }
        phase.made = next;
        std::vector<typename KdTree<D>::Entry> left(first_left.back());
        parallel::for_chunks(
            0, parts.size(), parallel::Schedule{1, schedule.perturb_seed}, [&](std::size_t b, std::size_t e) {
                for (std::size_t p = b; p < e; ++p) {
                    std::size_t out = first_left[p];
                    parts[p].index.for_each([&](const auto& entry) {
                        left[out++] = {entry.summary, global(p, entry.id), entry.min_element};
                    });
                    parts[p] = Part<D>{KdTree<D>(0), {}, 0, 0, 0, 0}; // memory back before the next cut
                }
            });
        phase.entries = std::move(left);
        phase.order = std::vector<std::uint32_t>();
        return phase.entries.size();
    }
};

// Out of the class, so that the explicit instantiations of agglomerative/precompiled.hpp
// are not instantiated again for inlining in every translation unit that includes both.
template <ReducibleDissimilarity D>
ClusterTree ParallelLocallyOrderedBuilder::build(std::span<const typename D::Element> elements, D,
                                                 const Config& config) {
    detail::validate_elements<D>(elements);
    const std::size_t n = elements.size();
    const std::size_t threads = parallel::concurrency();
    if (threads > 1 && config.parts == 0 && n >= 1024 && rounds_pay<D>(elements, config)) {
        ChainRoundsBuilder::Config rounds;
        rounds.index = config.index;
        rounds.stats = config.stats;
        rounds.perturb_seed = config.perturb_seed;
        return ChainRoundsBuilder::build<D>(elements, {}, rounds);
    }
    std::size_t part_count = config.parts ? config.parts : threads <= 1 ? 1 : config.parts_per_thread * threads;
    Phase<D> phase{elements, {}, {}, {}, 0};
    std::size_t active = n;
    std::mutex stats_mutex;
    for (std::uint64_t phase_index = 1; active > 1; ++phase_index) {
        const std::size_t most = std::max<std::size_t>(1, active / std::max<std::size_t>(1, config.min_part_clusters));
        part_count = std::min(part_count, most);
        const parallel::Schedule schedule{2048, config.perturb_seed ? config.perturb_seed + phase_index : 0};
        std::vector<Part<D>> parts;
        auto cut_parts = [&] { parts = cut(phase, active, part_count, config, schedule); };
        // Zeroing the merge records is serial and page-faults
        // (perf/RESULTS.md, "Parallel builder: scaling and peak memory"): beside the first cut,
        // whose top median cut is serial too, and which does not touch them.
        if (phase_index == 1)
            parallel::invoke(
                schedule, 0, [&] { phase.merges.resize(n - 1); }, cut_parts);
        else cut_parts();
        // Once fewer parts are left running than there are threads, the phase ends: a
        // thread would idle, and the next phase's cut shares the rest out again. The parts
        // stopped then keep every merge they made, which were all exact.
        std::atomic<std::size_t> running{parts.size()};
        std::atomic<bool> stop{false};
        parallel::for_chunks(
            0, parts.size(), parallel::Schedule{1, schedule.perturb_seed}, [&](std::size_t b, std::size_t e) {
                for (std::size_t p = b; p < e; ++p) {
                    BuildStats local;
                    if (run_chains(phase, parts, p, stop, &local) && running.fetch_sub(1) - 1 < threads)
                        stop.store(true, std::memory_order_relaxed);
                    if (config.stats) {
                        std::lock_guard lock(stats_mutex);
                        *config.stats += local;
                    }
                }
            });
        const std::size_t before = active;
        active = gather(phase, parts, schedule);
        if (config.stats) ++config.stats->phases;
        if (double(before - active) < config.min_phase_progress * double(before))
            part_count = std::max<std::size_t>(1, part_count / 2);
    }
    if (phase.made != n - 1) throw InternalError("parallel locally-ordered ended with merges missing");
    if (config.stats) config.stats->merges += n - 1;
    return detail::tree_in_greedy_order(n, std::move(phase.merges), parallel::Schedule{2048, config.perturb_seed});
}

} // namespace agglo
