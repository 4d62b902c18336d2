#pragma once
// The hybrid top: a finished BVH's small clusters kept, the levels above them rebuilt top-down by
// the SAH.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>

#include <cstddef>
#include <cstdint>
#include <span>

namespace agglo {

/// What a kept bottom cluster weighs in the top's SAH: its share of the estimated cost of the side
/// it falls on, which is that side's box area times the summed weights.
enum class HybridTopWeight {
    unit,        ///< 1: each cluster one leaf; what the top adds is its own nodes, the clusters' costs are fixed
    elements,    ///< its element count, as if the cluster were a leaf of that many elements
    subtree_cost ///< its own subtree's SAH cost (sah_cost's terms, over its own box): what a ray pays inside it
};

/// Counters of one HybridTopBuilder::build call.
struct HybridTopStats {
    std::size_t clusters = 0; ///< kept bottom clusters: the items the top was built over
    std::size_t largest = 0;  ///< elements in the largest of them
    double cost_before = 0.0; ///< sum of the internal nodes' surface areas of the input tree
    double cost_after = 0.0;  ///< and of the output (may be higher: the top is heuristic)
};

/// Settings of HybridTopBuilder.
struct HybridTopConfig {
    std::size_t cluster_size = 8;                   ///< most elements of a kept bottom cluster; >= 1
    HybridTopWeight weight = HybridTopWeight::unit; ///< a cluster's weight in the top's SAH
    std::size_t bins = 0;                           ///< 0: a full sweep of all three axes; else bins along the longest
    std::size_t grain = 4096;                       ///< ranges of at most this many clusters go to one task
    HybridTopStats* stats = nullptr;                ///< where to write the counters; null to skip
};

/// A hybrid BVH over a finished one: its maximal subtrees of at most cluster_size elements are
/// kept, and the levels above them are rebuilt top-down by the SAH with each kept cluster one item
/// (a full sweep, or Wald's binned SAH, RT 2007, with bins > 0). Meant for the greedy tree of
/// Walter et al. (RT 2008): Gu et al.'s AAC (HPG 2013) turned over (DESIGN.md, "Why the hybrid's
/// top is top-down"). Greedy bottom, heuristic top. O(N) plus O(K log^2 K) over K clusters
/// (O(K log K) binned); the same bits for every thread count, in the caller's arena; reentrant.
struct HybridTopBuilder {
    using Config = HybridTopConfig;

    /// Throws InputError when `tree` is not a cluster tree over `elements`, a box is not finite,
    /// or cluster_size is 0.
    [[nodiscard]] static ClusterTree build(const ClusterTree& tree, std::span<const Box> elements,
                                           const Config& config = {});
};

} // namespace agglo
