#pragma once
// A BVH laid out for ray traversal, built from any cluster tree over triangles.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/triangle.hpp>
#include <agglo/render/leaf_collapse.hpp>
#include <agglo/render/ray.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace agglo {

/// A BVH laid out for traversal, built from any ClusterTree over triangles: 32-byte nodes in
/// depth-first order, boxes computed bottom-up in float, exact; a leaf holds one triangle, or the
/// triangles of a collapsed subtree given a LeafCollapse. closest_hit equals
/// closest_hit_brute_force for any tree, and any_hit stops at the first hit (DESIGN.md, "The ray
/// caster"). O(N) construction; a query O(log N) on good trees. Immutable after construction:
/// concurrent queries are safe.
class RayBvh {
public:
    /// Throws InputError when `tree` is not a valid cluster tree over `triangles` or a vertex
    /// is not finite (naming the triangle).
    RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles);
    /// With the leaves of `leaves` (collapse_leaves over the same tree); also throws InputError
    /// when it does not fit the tree.
    RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles, const LeafCollapse& leaves);
    /// A BVH over references, as spatial-split builders make them: element i is the piece of
    /// triangles[i] (a triangle may come several times) inside leaf_boxes[i], which is what its
    /// leaf's box is then. Every point of a triangle must lie in the box of one of its copies;
    /// copies of different triangles keep their order, so ties go as over the triangles
    /// themselves. Also throws InputError when a box is not finite or reaches outside its
    /// triangle's box.
    RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles, std::span<const Box> leaf_boxes);

    [[nodiscard]] RayHit closest_hit(const Ray& ray, TraversalCounters& counters) const;
    /// True when some triangle is hit in (ray.t_min, ray.t_max).
    [[nodiscard]] bool any_hit(const Ray& ray, TraversalCounters& counters) const;

    [[nodiscard]] const Box& bounds() const { return nodes_.front().box; }
    [[nodiscard]] std::size_t node_count() const { return nodes_.size(); }
    [[nodiscard]] std::span<const Triangle> triangles() const { return triangles_; }

private:
    struct Node {
        Box box;
        /// internal: index of the right child; leaf of one triangle: the triangle; of several:
        /// the first of them in leaf_triangles_
        std::uint32_t right_or_triangle = 0;
        std::uint32_t triangles = 0; ///< in the leaf; 0 for an internal node
    };
    RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles, const LeafCollapse* leaves,
           const std::span<const Box>* leaf_boxes);
    template <bool AnyHit, class Stack>
    RayHit traverse(const Ray& ray, TraversalCounters& counters, Stack& stack) const;
    template <bool AnyHit>
    RayHit traverse(const Ray& ray, TraversalCounters& counters) const;

    std::vector<Node> nodes_;
    std::vector<Triangle> triangles_;
    std::vector<std::uint32_t> leaf_triangles_; ///< the triangles of the leaves of several, leaf by leaf
    std::size_t max_depth_ = 0;
};

} // namespace agglo
