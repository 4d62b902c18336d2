#pragma once
// Treelet restructuring: a finished BVH made cheaper under the SAH by rebuilding small treelets
// optimally.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/parallel.hpp>

#include <cstdint>
#include <span>

namespace agglo {

/// Work counters of one TreeletOptimizer::optimize call.
struct TreeletStats {
    std::uint32_t rounds = 0;       ///< bottom-up sweeps run (a sweep that changes nothing ends the pass)
    std::uint64_t treelets = 0;     ///< treelets searched for their cheapest topology
    std::uint64_t restructured = 0; ///< treelets rebuilt because that topology was cheaper
    double cost_before = 0.0;       ///< sum of the internal nodes' surface areas, before
    double cost_after = 0.0;        ///< and after
};

/// Settings of TreeletOptimizer.
struct TreeletConfig {
    std::uint32_t rounds = 3;         ///< bottom-up sweeps; 0 returns the tree's clusters unchanged
    std::uint32_t treelet_leaves = 7; ///< leaves per treelet, 3 to 10 (the search is O(3^leaves) per node)
    parallel::Schedule schedule{256}; ///< elements per task of a sweep's walks up the tree
    TreeletStats* stats = nullptr;    ///< where to write the counters; null to skip
};

/// Treelet restructuring (Karras and Aila, HPG 2013) of any BVH over `elements`: every internal
/// node, bottom-up, roots a treelet of `treelet_leaves` leaves, grown by opening its largest-area
/// leaf, which is rebuilt as the tree of least internal surface area (dynamic programming over leaf
/// subsets) when that lowers the cost beyond rounding: the SAH cost never rises. A sweep is
/// O(N 3^treelet_leaves); the same bits for every thread count and schedule (DESIGN.md, "Why the
/// treelet sweep is the same for every schedule"); runs in the caller's arena; reentrant.
struct TreeletOptimizer {
    using Config = TreeletConfig;

    /// Throws InputError when `tree` is not a cluster tree over `elements` or a setting is out of range.
    [[nodiscard]] static ClusterTree optimize(const ClusterTree& tree, std::span<const Box> elements,
                                              const Config& config = {});
};

} // namespace agglo
