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

/// Reinsertion (Bittner, Hapala and Havran, "Fast Insertion-Based Optimization of Bounding
/// Volume Hierarchies", CGF 2013), in rounds as madmann91/bvh v2 runs it: each round takes the
/// candidate_share of non-root nodes with the largest boxes, searches for each in parallel the
/// place where re-inserting its subtree (as the sibling of another node) costs least, by
/// branch and bound from the root (Bittner's induced-cost bound), then applies the proposed
/// moves one by one, largest estimated gain first, each only if it still lowers the cost of the
/// tree as it then is. The cost is the sum of the internal nodes' surface areas, which orders
/// trees as sah_cost does, so the SAH cost never rises (and the input comes back, renumbered,
/// should rounding ever say otherwise). Applies to any BVH over `elements`, from any builder.
/// A round is O(k (visited nodes + depth log k)) for k candidates; the searches read a frozen
/// tree and the moves run in a fixed order, so the result is the same bits for every thread
/// count and schedule; runs in the caller's task arena; reentrant. Output: internal nodes in
/// post-order (root last), each node's height the surface area of its box, as the divisive
/// builders give them.
struct ReinsertionOptimizer {
    using Config = ReinsertionConfig;

    /// Throws InputError when `tree` is not a cluster tree over `elements`.
    [[nodiscard]] static ClusterTree optimize(const ClusterTree& tree, std::span<const Box> elements,
                                              const Config& config = {});
};

} // namespace agglo
