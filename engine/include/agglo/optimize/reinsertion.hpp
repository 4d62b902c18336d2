#pragma once
// The reinsertion pass: a finished BVH made cheaper under the SAH by moving subtrees.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/parallel.hpp>

#include <cstdint>
#include <span>

namespace agglo {

/// Work counters of one ReinsertionOptimizer::optimize call.
struct ReinsertionStats {
    std::uint32_t rounds = 0;         ///< rounds run (a round that moves nothing ends the pass)
    std::uint64_t searches = 0;       ///< candidate subtrees searched for a better place
    std::uint64_t nodes_visited = 0;  ///< tree nodes the searches expanded
    std::uint64_t moves_proposed = 0; ///< searches that found a place cheaper than the current one
    std::uint64_t moves_applied = 0;  ///< moves that still lowered the cost when their turn came
    double cost_before = 0.0;         ///< sum of the internal nodes' surface areas, before
    double cost_after = 0.0;          ///< and after
};

/// Settings of ReinsertionOptimizer.
struct ReinsertionConfig {
    std::uint32_t rounds = 8;          ///< rounds of search and moves; 0 returns the tree's clusters unchanged
    double candidate_share = 1.0;      ///< share of the non-root nodes searched per round, the largest first
    parallel::Schedule schedule{64};   ///< candidates per task of a round's parallel search
    ReinsertionStats* stats = nullptr; ///< where to write the counters; null to skip
};

/// Reinsertion (Bittner, Hapala and Havran, CGF 2013) of any BVH over `elements`, in rounds as
/// madmann91/bvh v2 runs it: the candidate_share of nodes with the largest boxes each search, in
/// parallel by branch and bound, the cheapest place to reinsert their subtree; the moves then apply
/// one by one, largest gain first, each only if it still lowers the cost: the SAH cost never rises.
/// A round is O(k (visited nodes + depth log k)) for k candidates; the same bits for every thread
/// count and schedule (DESIGN.md, "Why reinsertion is the same for every schedule"); reentrant.
struct ReinsertionOptimizer {
    using Config = ReinsertionConfig;

    /// Throws InputError when `tree` is not a cluster tree over `elements`.
    [[nodiscard]] static ClusterTree optimize(const ClusterTree& tree, std::span<const Box> elements,
                                              const Config& config = {});
};

} // namespace agglo
