#pragma once

#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/core/parallel.hpp>

#include <atomic>
#include <mutex>
#include <string>
#include <vector>

namespace agglo {

/// Settings of ParallelLocallyOrderedBuilder (a namespace-scope type so that `= {}` default arguments work on
/// every compiler; clang 14 rejects nested structs with member initializers there).
struct ParallelLocallyOrderedBuilderConfig {
    KdTreeConfig index{};           ///< leaf size and rebuild policy of the k-d tree
    std::size_t query_grain = 64;   ///< stale clusters per task in the best-match phase
    std::size_t update_grain = 2048; ///< items per task in the merge and index-update phases
    std::uint64_t perturb_seed = 0; ///< test hook: non-zero sleeps/yields randomly in every task
    BuildStats* stats = nullptr;    ///< where to add work counters; null to skip
};

/// Parallel locally-ordered clustering: Walter et al.'s mutual-best-match merging (RT 2008,
/// Sec. 3.3) done in rounds over a shared k-d tree, after the round-based scheme of the Galois
/// agglomerative clustering benchmark, but exact and deterministic. Each round:
///   1. every stale cluster searches its best match, in parallel (const k-d tree queries,
///      in k-d leaf order for locality); stale are the clusters whose best match was merged
///      away while a live cluster waits on them, and sleeping clusters (new ones, orphans
///      nobody waits on) that a fresh answer points at -- or all sleeping ones when nothing
///      else is left;
///   2. every mutual best pair found among them is merged, in parallel, into output nodes
///      given in the order of the pairs' smaller slot (clusters live in N reused slots);
///   3. the k-d tree drops the merged clusters and takes the new ones in one parallel batch,
///      or is rebuilt in parallel once it has shrunk enough or the batch is large.
/// A cluster that was not stale keeps its best match: for a reducible dissimilarity no new
/// cluster can beat it (CONTRIBUTING.md, condition R). Each round merges at least the globally
/// smallest pair, so it terminates; only stale clusters can form new mutual pairs, so a round
/// costs O(stale log stale) beyond its queries.
///
/// Exactness and determinism: every merge joins a mutual best pair in the strict pair order,
/// so the tree equals the greedy tree (same argument as the sequential builder). Every step's
/// result is a function of the previous round's state only -- best matches are unique, every
/// set is sorted before ids are handed out, the k-d tree's shape never changes an answer -- so node
/// numbering, child order and heights are the same bit for bit for any thread count and any
/// schedule. Runs in the caller's oneTBB task arena (honours tbb::global_control) and starts no
/// threads of its own. O(N) queries on typical inputs (3.5 per element on random boxes, against
/// the sequential chain's 2.7: perf/RESULTS.md) and O(N log N) other work; memory about 120
/// bytes per element beyond the input. When every pair ties (all elements coincident) each
/// round merges one pair: O(N^2) queries (tests/STABILITY.md, finding 1).
struct ParallelLocallyOrderedBuilder {
    using Config = ParallelLocallyOrderedBuilderConfig;

    template <ReducibleDissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {}) {
        constexpr std::uint32_t none = 0xffffffffu;
        const parallel::Schedule update_schedule{config.update_grain, config.perturb_seed};
        detail::MergeState<D> state(elements);
        const std::size_t n = elements.size();
        // Clusters live in N slots: a merge puts A+B in the slot of the smaller one and frees the
        // other, so every per-cluster array (and the k-d tree's leaf map) has N entries, not 2N-1.
        // node_of maps a slot to its cluster's output node.
        KdTree<D> index = state.leaf_index(elements, config.index, &update_schedule, n);
        std::vector<std::uint32_t> partner(n, none), node_of(n); // best match: a slot, or none
        std::vector<std::uint8_t> alive(n, 1), stale_flag(n, 0);
        // Who has slot X as best match: a lock-free list per slot, pushed during the queries,
        // read when X is merged away. Its order is irrelevant: readers sort. A slot stays in the
        // list it was pushed to until that list's cluster is merged (it re-queries only then, and
        // it can only merge with that cluster), so reusing slots never breaks a live list.
        std::vector<std::atomic<std::uint32_t>> watcher_head(n);
        std::vector<std::uint32_t> watcher_next(n, none);
        parallel::for_chunks(0, n, update_schedule, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                watcher_head[i].store(none, std::memory_order_relaxed);
                node_of[i] = static_cast<std::uint32_t>(i);
            }
        });
        std::vector<std::uint32_t> stale(n);
        for (std::uint32_t i = 0; i < n; ++i) stale[i] = i;

        std::mutex stats_mutex;
        std::size_t active = n, rounds = 0;
        std::vector<std::uint32_t> dormant; // may hold slots that were woken or merged since
        std::vector<std::uint32_t> removed;
        std::vector<typename KdTree<D>::Entry> inserted;
        auto watched = [&](std::uint32_t x) { // does a live cluster have x as its best match?
            for (std::uint32_t w = watcher_head[x].load(std::memory_order_acquire); w != none; w = watcher_next[w])
                if (alive[w] && partner[w] == x) return true;
            return false;
        };
        while (active > 1) {
            ++rounds;
            const std::uint64_t perturb = config.perturb_seed ? config.perturb_seed + rounds : 0;
            const parallel::Schedule query_schedule{config.query_grain, perturb};
            const parallel::Schedule round_schedule{config.update_grain, perturb};
            if (stale.empty()) {
                // Nobody is waiting on anybody: every dormant cluster answers (each needs at
                // least one query before it can merge anyway).
                for (std::uint32_t x : dormant)
                    if (alive[x] && partner[x] == none) stale.push_back(x);
                dormant.clear();
                // Two or more live clusters and none to ask would loop for ever: a bug, not input.
                if (stale.empty()) throw InternalError("parallel locally-ordered: no cluster left to query");
            }
            // Only the set of stale clusters matters, not its order: query them in k-d leaf
            // order, so consecutive queries walk the same part of the tree (cache locality).
            parallel::sort(stale.begin(), stale.end(), [&](std::uint32_t a, std::uint32_t b) {
                const std::uint32_t la = index.leaf_of(a), lb = index.leaf_of(b);
                return la != lb ? la < lb : a < b;
            });
            stale.erase(std::unique(stale.begin(), stale.end()), stale.end());

            // 1. Best matches of the stale clusters.
            parallel::for_chunks(0, stale.size(), query_schedule, [&](std::size_t b, std::size_t e) {
                BuildStats local;
                for (std::size_t i = b; i < e; ++i) {
                    const std::uint32_t x = stale[i];
                    const std::uint32_t p = index.best_match(x, index.entry(x).summary, &local).partner;
                    partner[x] = p;
                    stale_flag[x] = 1;
                    std::atomic<std::uint32_t>& head = watcher_head[p];
                    std::uint32_t old = head.load(std::memory_order_relaxed);
                    do watcher_next[x] = old;
                    while (!head.compare_exchange_weak(old, x, std::memory_order_release, std::memory_order_relaxed));
                }
                add_stats(config.stats, local, stats_mutex);
            });

            // 2. Mutual pairs among them, each recorded once and ordered by the smaller slot, and
            //    the dormant clusters they point at, which answer next round.
            const auto pairs = collect<std::pair<std::uint32_t, std::uint32_t>>(stale, round_schedule, [&](std::uint32_t x, auto& out) {
                const std::uint32_t p = partner[x];
                if (partner[p] == x && (x < p || !stale_flag[p])) out.push_back({std::min(x, p), std::max(x, p)});
            });
            std::vector<std::uint32_t> next = collect<std::uint32_t>(stale, round_schedule, [&](std::uint32_t x, auto& out) {
                if (partner[partner[x]] == none) out.push_back(partner[x]);
            });
            parallel::for_chunks(0, stale.size(), round_schedule, [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) stale_flag[stale[i]] = 0;
            });

            // 3. Merge them into consecutive new output nodes, each in the slot of the pair's
            //    first member; the new clusters start dormant. d is recomputed with the same
            //    arguments as the query's, so it is the same value bit for bit.
            const std::uint32_t first_new = state.next_id;
            removed.resize(2 * pairs.size());
            inserted.resize(pairs.size());
            parallel::for_chunks(0, pairs.size(), round_schedule, [&](std::size_t b, std::size_t e) {
                for (std::size_t k = b; k < e; ++k) {
                    const auto [a, c] = pairs[k];
                    const auto& ea = index.entry(a);
                    const auto& ec = index.entry(c);
                    const auto node = static_cast<std::uint32_t>(first_new + k);
                    state.record(node, node_of[a], node_of[c], D::distance(ea.summary, ec.summary));
                    inserted[k] = state.joined(ea, ec, a);
                    removed[2 * k] = a;
                    removed[2 * k + 1] = c;
                    node_of[a] = node;
                    partner[a] = none;
                    alive[c] = 0;
                }
            });
            state.next_id = static_cast<std::uint32_t>(first_new + pairs.size());
            active -= pairs.size();
            if (config.stats) config.stats->merges += pairs.size();

            // 4. Clusters whose best match was merged away: they answer next round if a live
            //    cluster waits on them, and go dormant otherwise. Then the new clusters' slots
            //    start with empty watcher lists.
            const std::vector<std::uint32_t> orphans = collect<std::uint32_t>(pairs, round_schedule, [&](const auto& pair, auto& out) {
                for (std::uint32_t dead : {pair.first, pair.second})
                    for (std::uint32_t w = watcher_head[dead].load(std::memory_order_acquire); w != none; w = watcher_next[w])
                        if (alive[w] && partner[w] == dead) out.push_back(w);
            });
            parallel::for_chunks(0, pairs.size(), round_schedule, [&](std::size_t b, std::size_t e) {
                for (std::size_t k = b; k < e; ++k) watcher_head[pairs[k].first].store(none, std::memory_order_relaxed);
            });
            std::vector<std::uint8_t> orphan_watched(orphans.size());
            parallel::for_chunks(0, orphans.size(), round_schedule, [&](std::size_t b, std::size_t e) {
                for (std::size_t i = b; i < e; ++i) orphan_watched[i] = watched(orphans[i]);
            });
            for (std::size_t i = 0; i < orphans.size(); ++i) {
                partner[orphans[i]] = none;
                (orphan_watched[i] ? next : dormant).push_back(orphans[i]);
            }
            for (const auto& pair : pairs) dormant.push_back(pair.first);
            stale = std::move(next); // sorted and deduplicated at the start of the next round

            // 5. The k-d tree follows.
            if (active > 1 && !pairs.empty()) index.update(removed, inserted, round_schedule, config.stats);
        }
        if (state.next_id != state.id_count()) throw InternalError("parallel locally-ordered ended with merges missing");
        return std::move(state.tree);
    }

private:
    static void add_stats(BuildStats* total, const BuildStats& local, std::mutex& mutex) {
        if (!total) return;
        std::lock_guard lock(mutex);
        total->best_match_queries += local.best_match_queries;
        total->nodes_visited += local.nodes_visited;
        total->distance_evaluations += local.distance_evaluations;
    }

    /// Runs emit(item, out), which calls out.push_back, over `items` in parallel and returns what it emitted in item order:
    /// the same output for any schedule. Two passes (count, then write in place), so the output
    /// is never held twice.
    template <class Out, class Item, class Emit>
    static std::vector<Out> collect(const std::vector<Item>& items, const parallel::Schedule& schedule, Emit&& emit) {
        struct Counter {
            std::size_t size = 0;
            void push_back(const Out&) { ++size; }
        };
        struct Writer {
            Out* next;
            void push_back(const Out& value) { *next++ = value; }
        };
        const std::size_t grain = std::max<std::size_t>(1, schedule.grain);
        const std::size_t chunks = (items.size() + grain - 1) / grain;
        std::vector<std::size_t> offset(chunks + 1, 0);
        const parallel::Schedule per_chunk{1, schedule.perturb_seed};
        parallel::for_chunks(0, chunks, per_chunk, [&](std::size_t b, std::size_t e) {
            for (std::size_t c = b; c < e; ++c) {
                Counter counter;
                for (std::size_t i = c * grain; i < std::min(items.size(), (c + 1) * grain); ++i) emit(items[i], counter);
                offset[c + 1] = counter.size;
            }
        });
        for (std::size_t c = 0; c < chunks; ++c) offset[c + 1] += offset[c];
        std::vector<Out> out(offset[chunks]);
        parallel::for_chunks(0, chunks, per_chunk, [&](std::size_t b, std::size_t e) {
            for (std::size_t c = b; c < e; ++c) {
                Writer writer{out.data() + offset[c]};
                for (std::size_t i = c * grain; i < std::min(items.size(), (c + 1) * grain); ++i) emit(items[i], writer);
            }
        });
        return out;
    }
};

} // namespace agglo
