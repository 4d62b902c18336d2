#pragma once
// The nearest-neighbour chain loop that both locally-ordered builders run.

#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/spatial/kd_tree.hpp>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace agglo::detail {

/// The chain starts 0, 1, ..., count - 1, for clusters numbered in k-d leaf order
/// (KdTree::number_in_leaf_order): the range follow_chains reads, without a table. (Clang 14
/// rejects std::views::iota's const operator[] over libstdc++ 12.)
struct FirstIds {
    std::uint32_t count;
    [[nodiscard]] std::size_t size() const { return count; }
    [[nodiscard]] std::uint32_t operator[](std::size_t i) const { return static_cast<std::uint32_t>(i); }
};

/// What a caller of follow_chains decides: `stopped()`, checked before every step, ends the
/// loop early; `usable(entry, best)` false means the answer must wait (the chain is parked);
/// `merge(id, partner, entry, d)` records the merge and returns the joined cluster under `id`.
template <class Stopped, class Usable, class Merge>
struct ChainHooks {
    Stopped stopped;
    Usable usable;
    Merge merge;
};
// Spelled out: clang before 17 does not deduce an aggregate's template arguments.
template <class Stopped, class Usable, class Merge>
ChainHooks(Stopped, Usable, Merge) -> ChainHooks<Stopped, Usable, Merge>;

/// The nearest-neighbour chain over `index` (Walter et al., RT 2008, Sec. 3.3): follow best
/// matches until two clusters are each other's, merge them at once, go on from the rest of the
/// chain. `index` is a KdTree<D> or another index with its interface (FlannIndex). Chains start
/// from `starts` in order, then from the merged clusters in creation order, which get the ids
/// first_merged, first_merged + 1, ... A chain whose answer is not usable is parked with all its
/// clusters, and so is any cluster whose best match is parked; parked clusters stay in the index
/// as they are. Runs until the index holds one cluster or every cluster left is parked (true),
/// or hooks.stopped() (false). Exact for reducible D; a chain longer than the index throws
/// InternalError (DESIGN.md, "The chain cannot cycle", which also says how chains end
/// when the index's answers may be approximate: Index::exact_best_match false). O(1) best-match
/// queries per merge; sequential; touches only `index` and `hooks`. `starts`: cluster ids by
/// size() and operator[] (a span, or FirstIds).
template <class Index, class Starts, class Hooks>
bool follow_chains(Index& index, const Starts& starts, std::uint32_t first_merged, Hooks&& hooks, BuildStats* stats) {
    std::vector<std::uint8_t> parked; // sized at the first park: a builder that never parks pays nothing
    auto is_parked = [&](std::uint32_t c) { return !parked.empty() && parked[c]; };
    auto available = [&](std::uint32_t c) { return index.contains(c) && !is_parked(c); };
    // The chain holds its clusters' entries, so that neither the query at its top nor the link
    // back to the one below looks them up in the index again.
    using Entry = std::remove_cvref_t<decltype(index.entry(std::uint32_t{}))>;
    std::vector<Entry> chain;
    // Exact answers only: link_d[i] is d(chain[i], chain[i + 1]), the answer that pushed
    // chain[i + 1]; after a merge of the two clusters above chain[i], it may decide chain[i]'s
    // next answer without a query.
    using Scalar = typename Index::Metric::Scalar;
    std::vector<Scalar> link_d;
    std::optional<Candidate<Scalar>> known; // the answer for the chain's top, found without a query
    // Approximate answers only: which clusters the chain holds, so that an answer that leads back
    // into it cuts the chain there instead of entering a cluster twice.
    std::vector<std::uint8_t> in_chain;
    if constexpr (!Index::exact_best_match) in_chain.assign(std::size_t(first_merged) + index.size(), 0);
    auto push = [&](std::uint32_t c) {
        chain.push_back(index.entry(c));
        if constexpr (!Index::exact_best_match) in_chain[c] = 1;
    };
    auto pop = [&] {
        if constexpr (!Index::exact_best_match) in_chain[chain.back().id] = 0;
        chain.pop_back();
    };
    std::size_t next_start = 0;
    std::uint32_t next_merged = first_merged, merged_cursor = first_merged;
    while (index.size() > 1) {
        if (hooks.stopped()) return false;
        if (chain.empty()) {
            while (next_start < starts.size() && !available(starts[next_start])) ++next_start;
            while (next_start == starts.size() && merged_cursor < next_merged && !available(merged_cursor))
                ++merged_cursor;
            if (next_start < starts.size()) push(starts[next_start]);
            else if (merged_cursor < next_merged) push(merged_cursor);
            else return true;
        }
        const Entry& entry = chain.back();
        const std::uint32_t a = entry.id;
        const Entry* const below = chain.size() >= 2 ? &chain[chain.size() - 2] : nullptr;
        // The link back to the cluster below bounds the search from its root on (and is the
        // answer whenever the two merge next).
        auto best = [&] {
            if constexpr (Index::exact_best_match) {
                if (known) return *std::exchange(known, std::nullopt);
                return index.best_match(a, entry.summary, stats, below);
            } else {
                return index.best_match(a, entry.summary, stats);
            }
        }();
        if constexpr (!Index::exact_best_match) {
            if (below) {
                const decltype(best) back{Index::Metric::distance(entry.summary, below->summary), below->min_element,
                                          below->id};
                if (back.better_than(best)) best = back;
            }
        }
        if (is_parked(best.partner) || !hooks.usable(entry, best)) {
            if (parked.empty()) parked.assign(std::size_t(next_merged) + index.size(), 0); // every id still to come
            for (const Entry& c : chain) parked[c.id] = 1;
            while (!chain.empty()) pop();
            continue;
        }
        if (below && best.partner == below->id) {
            const auto joined = hooks.merge(next_merged++, *below, entry, best.d);
            const std::uint32_t partner = best.partner;
            pop();
            pop();
            index.replace_pair(a, partner, joined, stats);
            if constexpr (Index::exact_best_match) {
                // The new top's best match was `partner`, part of `joined` now; when `joined` is
                // no farther, it is the new answer (DESIGN.md, "Answers a merge decides").
                if (!chain.empty()) {
                    const Scalar d = Index::Metric::distance(chain.back().summary, joined.summary);
                    if (d == link_d[chain.size() - 1]) {
                        known = Candidate<Scalar>{d, joined.min_element, joined.id};
                        if (stats) ++stats->merge_decided;
                    }
                }
            }
            continue;
        }
        if constexpr (!Index::exact_best_match) {
            if (in_chain[best.partner]) { // a link lower than the chain's own links led back: resume from it
                const Entry top = entry;
                while (chain.back().id != best.partner) pop();
                chain.push_back(top);
                in_chain[top.id] = 1;
                continue;
            }
        }
        if constexpr (Index::exact_best_match) {
            link_d.resize(chain.size());
            link_d.back() = best.d;
        }
        push(best.partner);
        if (stats) ++stats->chain_steps;
        if (chain.size() > index.size())
            throw InternalError("locally-ordered chain of " + std::to_string(chain.size()) + " exceeds the " +
                                std::to_string(index.size()) +
                                " active clusters: the dissimilarity is not reducible as computed");
    }
    return true;
}

/// The sequential locally-ordered builders' whole build: follow_chains over `index`, which holds
/// the N leaves of `state`, from `starts` until one cluster is left, every merge recorded in
/// `state` under the ids N, N + 1, ... and counted in `stats`. `element_of`, where not empty,
/// names the element of each leaf id of the index (KdTree::number_in_leaf_order), which the
/// records then name; empty: leaf id i is element i.
template <class Index, class Starts, class D>
void merge_every_chain(Index& index, const Starts& starts, MergeState<D>& state, BuildStats* stats,
                       std::span<const std::uint32_t> element_of = {}) {
    using Entry = typename MergeState<D>::Entry;
    const auto leaves = static_cast<std::uint32_t>(starts.size());
    auto node = [&](std::uint32_t id) { return id < leaves && !element_of.empty() ? element_of[id] : id; };
    follow_chains(index, starts, leaves,
                  ChainHooks{[] { return false; },
                             [](const Entry&, const Candidate<typename D::Scalar>&) { return true; },
                             [&](std::uint32_t id, const Entry& partner, const Entry& entry, typename D::Scalar d) {
                                 state.record(id, node(partner.id), node(entry.id), d);
                                 return MergeState<D>::joined(partner, entry, id);
                             }},
                  stats);
    if (stats && leaves > 0) stats->merges += leaves - 1;
}

} // namespace agglo::detail
