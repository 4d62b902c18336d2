#pragma once
// Several elements per leaf where the surface area heuristic says so, over any BVH.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace agglo {

/// Settings of collapse_leaves. The default costs are sah_cost's (0.5 per internal node, 1 per
/// element, each per unit of surface area), so the collapsed cost is on its scale.
struct LeafCollapseConfig {
    std::uint32_t max_leaf_size = 8; ///< most elements one leaf may hold (Embree's default); 1 collapses nothing
    double traversal_cost = 0.5;     ///< cost of an internal node per unit of its surface area
    double intersection_cost = 1.0;  ///< cost of one element test per unit of its leaf's surface area
};

/// Which subtrees of a BVH become leaves of several elements, and the SAH cost that gives.
struct LeafCollapse {
    /// Per tree node: 1 where the node's subtree is one leaf of the collapsed BVH. Every element
    /// lies below (or is) exactly one such node; an element not in a larger leaf is its own.
    std::vector<std::uint8_t> leaf_root;
    std::size_t leaf_count = 0; ///< leaves of the collapsed BVH
    /// (traversal_cost * sum of SA(internal) + intersection_cost * sum over leaves of SA(leaf) *
    /// elements in it) / SA(root), 0 when the root's area is 0: sah_cost's formula with leaves.
    double cost = 0;
};

/// The SAH-optimal leaves of `tree` (Wald, "On fast construction of SAH-based bounding volume
/// hierarchies", RT 2007, and every SAH builder's termination rule, applied after the build):
/// bottom-up, a subtree of at most max_leaf_size elements becomes one leaf when that costs
/// strictly less than its best split into the tree's own subtrees, so of all the ways to cut
/// this tree into leaves of at most max_leaf_size elements the result costs least (ties keep
/// the split). The tree itself is not changed; RayBvh takes the result. Applies to any
/// builder's output; costs in double. O(N) time and memory; sequential; reentrant. Throws
/// InputError when `tree` is not a cluster tree over `elements` or a setting is out of range.
[[nodiscard]] LeafCollapse collapse_leaves(const ClusterTree& tree, std::span<const Box> elements,
                                           const LeafCollapseConfig& config = {});

} // namespace agglo
