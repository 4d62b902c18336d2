#pragma once
// Surface-area-heuristic cost of a BVH: the quality measure the paper reports for its trees.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>

#include <span>

namespace agglo {

/// Cost of traversing an element bounding hierarchy under the surface area heuristic,
/// normalised by the root: (0.5 * sum over internal nodes of SA(node box) + 1.0 * sum over
/// leaves of SA(element box)) / SA(root box), with traversal cost 0.5 and intersection cost 1
/// (Walter et al., RT 2008, Sec. 5). This is the general SAH, 0.5 * sum SA(internal) + 1 * sum
/// over leaves of SA(leaf) * (elements in the leaf), for trees whose leaves hold one element
/// each, as every ClusterTree's do (agglomerative and divisive builders alike), so trees from
/// all builders are compared on one scale. Node boxes are the unions of the element boxes below them;
/// everything is computed in double. When the root box has zero surface area (all elements
/// are one point or lie on one axis-parallel segment) every term is zero and 0 is returned.
/// Iterative, so chain-like trees of any depth are fine. O(N) time and memory.
/// Throws InputError when the tree is empty or does not match `elements` (node count, a leaf
/// naming an element out of range or a child index out of range).
[[nodiscard]] double sah_cost(const ClusterTree& tree, std::span<const Box> elements);

} // namespace agglo
