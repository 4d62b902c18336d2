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

/// Treelet restructuring (Karras and Aila, "Fast Parallel Construction of High-Quality Bounding
/// Volume Hierarchies", HPG 2013): every internal node, bottom-up, roots a treelet grown by
/// opening its largest-area leaf until it has `treelet_leaves` leaves (subtrees, kept as they
/// are), and the treelet is rebuilt as the binary tree over those leaves with the least sum of
/// internal surface areas, found exactly by dynamic programming over the leaf subsets. The
/// treelet's root box is the leaves' union whatever its shape, so a rebuild changes no box
/// outside it, and one is kept only if it lowers the cost by more than rounding: the SAH cost
/// never rises (and the input comes back, renumbered, should the total ever say otherwise).
/// A sweep is O(N 3^treelet_leaves). A node is rebuilt once both of its subtrees are, as in a
/// sequential post-order walk, so the result is the same bits for every thread count and
/// schedule (DESIGN.md, "Why the treelet sweep is the same for every schedule"); runs in
/// the caller's task arena; reentrant. Applies to any BVH over `elements`, from any builder or
/// pass. Output: internal nodes in post-order (root last), each node's height the surface area
/// of its box.
struct TreeletOptimizer {
    using Config = TreeletConfig;

    /// Throws InputError when `tree` is not a cluster tree over `elements` or a setting is out of range.
    [[nodiscard]] static ClusterTree optimize(const ClusterTree& tree, std::span<const Box> elements,
                                              const Config& config = {});
};

} // namespace agglo
