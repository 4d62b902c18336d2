#pragma once
// The box of every node of a BVH: what a renderer with its own traversal uploads beside the nodes.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>

#include <span>
#include <vector>

namespace agglo {

/// The bounding box of every node of `tree` over `elements`, indexed as tree.nodes: leaf i's is
/// elements[i], an internal node's the union of its children's. Exact: a union only takes
/// minima and maxima, so no bound is rounded. Works for the trees of every builder, in any node
/// numbering; iterative, so chain-like trees of any depth are fine. O(N) time and memory.
/// Throws InputError when the tree does not fit `elements` (node count, a leaf out of range,
/// a cycle).
[[nodiscard]] std::vector<Box> node_boxes(const ClusterTree& tree, std::span<const Box> elements);

} // namespace agglo
