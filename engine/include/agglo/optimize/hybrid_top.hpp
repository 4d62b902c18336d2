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

/// A hybrid BVH over a finished one: the tree is cut into its maximal subtrees of at most
/// cluster_size elements, each kept as it is, and the levels above them are rebuilt top-down by
/// the SAH with each such cluster one item (its box, its weight). Meant for the exact greedy tree
/// (Walter et al., "Fast Agglomerative Clustering for Rendering", RT 2008), whose bottom is where
/// greedy merging is at its best and whose top it decides last, from clusters whose shapes the
/// bottom already fixed; building the top differently is the idea of Gu et al.'s AAC (HPG 2013)
/// turned over. The top is a full SAH sweep: at each node the clusters are sorted by box centroid
/// along each axis and every cut is costed; with bins > 0 it is Wald's binned SAH ("On fast
/// construction of SAH-based bounding volume hierarchies", RT 2007) instead.
/// Exactness: the bottom clusters are the greedy ones (the input's, whatever built it), the top
/// is heuristic, and its SAH cost may exceed the input's (DESIGN.md, "Why the hybrid's top
/// is top-down"). With cluster_size >= N the input's clusters come back; with 1 and 16 bins,
/// BinnedSahBuilder's tree bit for bit (every weight is then 1).
/// O(N) to cut and reassemble, plus the top over K clusters: O(K log^2 K) expected for the sweep
/// (a sort per node and axis), O(K log K) binned; O(N) memory.
/// Thread safety and determinism: splits are functions of their range's contents alone and node
/// ids of the ranges alone (divisive/detail/top_down.hpp), so the result is the same bits for
/// every thread count; runs in the caller's oneTBB arena (large halves by parallel::invoke, large
/// nodes sorted by parallel::sort or binned by parallel::reduce), starts no threads; reentrant.
/// Output: internal nodes in post-order (root last), each node's height the surface area of its
/// box, as the divisive builders give them.
struct HybridTopBuilder {
    using Config = HybridTopConfig;

    /// Throws InputError when `tree` is not a cluster tree over `elements`, a box is not finite,
    /// or cluster_size is 0.
    [[nodiscard]] static ClusterTree build(const ClusterTree& tree, std::span<const Box> elements,
                                           const Config& config = {});
};

} // namespace agglo
