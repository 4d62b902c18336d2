#include <agglo/render/ray_bvh.hpp>

#include "watertight.hpp"

#include <glm/vector_relational.hpp>

#include <agglo/core/error.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>

namespace agglo {

namespace {

using detail::improves;
using detail::infinity;
using detail::ShearedRay;
using detail::watertight_hit;

/// Relative widening of every box interval (see RayBvh): 2^-16, about 500 float ulps.
constexpr float box_slack = 0x1.0p-16f;

/// The per-ray constants of the slab test. A zero direction component has no slab crossing:
/// the ray is inside that slab for every t or for none.
struct SlabRay {
    glm::vec3 origin, inverse;
    std::array<bool, 3> parallel;

    explicit SlabRay(const Ray& ray) : origin(ray.origin) {
        for (int k = 0; k < 3; ++k) {
            parallel[std::size_t(k)] = ray.direction[k] == 0.0f;
            inverse[k] = parallel[std::size_t(k)] ? 0.0f : 1.0f / ray.direction[k];
        }
    }

    /// Entry t of the box clipped to [t_min, t_max], widened by box_slack; +infinity on a miss.
    [[nodiscard]] float entry(const Box& box, float t_min, float t_max) const {
        float near = -infinity, far = infinity;
        for (int k = 0; k < 3; ++k) {
            if (parallel[std::size_t(k)]) {
                if (origin[k] < box.lower[k] || origin[k] > box.upper[k]) return infinity;
                continue;
            }
            float t0 = (box.lower[k] - origin[k]) * inverse[k], t1 = (box.upper[k] - origin[k]) * inverse[k];
            if (t0 > t1) std::swap(t0, t1);
            near = std::max(near, t0);
            far = std::min(far, t1);
        }
        near -= box_slack * std::abs(near);
        far += box_slack * std::abs(far);
        near = std::max(near, t_min);
        far = std::min(far, t_max);
        return near <= far ? near : infinity;
    }
};

} // namespace

RayBvh::RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles)
        : RayBvh(tree, triangles, nullptr, nullptr) {}

RayBvh::RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles, const LeafCollapse& leaves)
        : RayBvh(tree, triangles, &leaves, nullptr) {}

RayBvh::RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles, std::span<const Box> leaf_boxes)
        : RayBvh(tree, triangles, nullptr, &leaf_boxes) {}

RayBvh::RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles, const LeafCollapse* leaves,
               const std::span<const Box>* leaf_boxes)
        : triangles_(triangles.begin(), triangles.end()) {
    const std::size_t n = triangles.size();
    if (n == 0) throw InputError("ray caster: the scene has no triangles");
    if (n >= no_triangle) throw InputError("ray caster: too many triangles (" + std::to_string(n) + ")");
    if (const Validation check = validate(tree, n, false); !check)
        throw InputError("ray caster: not a cluster tree over " + std::to_string(n) + " triangles: " + check.problem);
    for (std::size_t i = 0; i < n; ++i)
        for (const glm::vec3& p : {triangles[i].a, triangles[i].b, triangles[i].c})
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                throw element_error(i, "triangle has a non-finite vertex");
    const bool collapsed = leaves && !leaves->leaf_root.empty();
    if (collapsed && leaves->leaf_root.size() != tree.nodes.size())
        throw InputError("ray caster: the leaf collapse has " + std::to_string(leaves->leaf_root.size()) +
                         " node flags, the tree " + std::to_string(tree.nodes.size()) + " nodes");
    if (leaf_boxes && leaf_boxes->size() != n)
        throw InputError("ray caster: " + std::to_string(leaf_boxes->size()) + " leaf boxes for " + std::to_string(n) +
                         " triangles");
    const bool own_boxes = leaf_boxes != nullptr;
    if (own_boxes)
        for (std::size_t i = 0; i < n; ++i) {
            const Box& box = (*leaf_boxes)[i];
            validate_box(box, i);
            const Box whole = agglo::bounds(triangles[i]);
            if (glm::any(glm::lessThan(box.lower, whole.lower)) || glm::any(glm::greaterThan(box.upper, whole.upper)))
                throw element_error(i, "leaf box reaches outside its triangle's box");
        }

    // Pre-order flattening with an explicit stack (trees may be as deep as N): the left child is
    // emitted right after its parent, the right child's index is patched in when it is emitted.
    nodes_.reserve(tree.nodes.size());
    struct Pending {
        NodeIndex cluster_node;
        std::uint32_t parent; ///< flat index whose right child this is, or no_triangle
        std::size_t depth;
    };
    std::vector<Pending> pending{{tree.root(), no_triangle, 0}};
    while (!pending.empty()) {
        const Pending p = pending.back();
        pending.pop_back();
        const auto index = std::uint32_t(nodes_.size());
        if (p.parent != no_triangle) nodes_[p.parent].right_or_triangle = index;
        max_depth_ = std::max(max_depth_, p.depth);
        if (p.cluster_node < n) { // node i < N is the leaf of element i
            const Box box = own_boxes ? (*leaf_boxes)[p.cluster_node] : agglo::bounds(triangles_[p.cluster_node]);
            nodes_.push_back({box, p.cluster_node, 1});
            continue;
        }
        if (collapsed && leaves->leaf_root[p.cluster_node]) {
            Node leaf{empty_box(), std::uint32_t(leaf_triangles_.size()), 0};
            std::vector<NodeIndex> below{p.cluster_node};
            while (!below.empty()) {
                const NodeIndex i = below.back();
                below.pop_back();
                if (i < n) {
                    leaf_triangles_.push_back(i);
                    leaf.box = box_union(leaf.box, agglo::bounds(triangles_[i]));
                    ++leaf.triangles;
                } else {
                    below.push_back(tree.nodes[i].right);
                    below.push_back(tree.nodes[i].left);
                }
            }
            nodes_.push_back(leaf);
            continue;
        }
        nodes_.push_back({});
        const ClusterNode& node = tree.nodes[p.cluster_node];
        pending.push_back({node.right, index, p.depth + 1});
        pending.push_back({node.left, no_triangle, p.depth + 1});
    }
    // Children follow their parent, so one backward sweep forms every box bottom-up.
    for (std::size_t i = nodes_.size(); i-- > 0;)
        if (nodes_[i].triangles == 0)
            nodes_[i].box = box_union(nodes_[i + 1].box, nodes_[nodes_[i].right_or_triangle].box);
}

template <bool AnyHit, class Stack>
RayHit RayBvh::traverse(const Ray& ray, TraversalCounters& counters, Stack& stack) const {
    ++counters.rays;
    const SlabRay slab(ray);
    const ShearedRay sheared(ray.direction);
    RayHit best;
    best.t = ray.t_max;
    Ray clipped = ray;
    std::size_t top = 0; // stack entries: (node, box entry t)
    ++counters.nodes_visited;
    if (slab.entry(nodes_[0].box, ray.t_min, ray.t_max) == infinity) return {};
    std::uint32_t node = 0;
    for (;;) {
        const Node& current = nodes_[node];
        bool descended = false;
        if (current.triangles > 0) {
            for (std::uint32_t k = 0; k < current.triangles; ++k) {
                const std::uint32_t triangle =
                    current.triangles == 1 ? current.right_or_triangle : leaf_triangles_[current.right_or_triangle + k];
                ++counters.triangle_tests;
                // Once a hit is known, admit an equal t too: the smaller index wins the tie.
                clipped.t_max = best.found() ? std::nextafter(best.t, infinity) : ray.t_max;
                const float t = watertight_hit(clipped, sheared, triangles_[triangle]);
                if (t != infinity && improves(t, triangle, best)) {
                    best = {triangle, t};
                    if constexpr (AnyHit) return best;
                }
            }
        } else {
            const std::uint32_t left = node + 1, right = current.right_or_triangle;
            counters.nodes_visited += 2;
            const float left_entry = slab.entry(nodes_[left].box, ray.t_min, best.t);
            const float right_entry = slab.entry(nodes_[right].box, ray.t_min, best.t);
            if (left_entry != infinity && right_entry != infinity) {
                const bool left_first = left_entry <= right_entry;
                stack[top++] = {left_first ? right : left, left_first ? right_entry : left_entry};
                node = left_first ? left : right;
                descended = true;
            } else if (left_entry != infinity || right_entry != infinity) {
                node = left_entry != infinity ? left : right;
                descended = true;
            }
        }
        if (descended) continue;
        // Pop the next subtree that can still hold a hit no worse than the best.
        for (;;) {
            if (top == 0) return best.found() ? best : RayHit{};
            const auto [candidate, entry] = stack[--top];
            if (entry <= best.t) {
                node = candidate;
                break;
            }
        }
    }
}

template <bool AnyHit>
RayHit RayBvh::traverse(const Ray& ray, TraversalCounters& counters) const {
    using Entry = std::pair<std::uint32_t, float>;
    // A stack of max_depth entries suffices (one far child per level); shallow trees keep it
    // on the call stack, deep (chain-like) ones on the heap.
    if (max_depth_ < 64) {
        std::array<Entry, 64> stack;
        return traverse<AnyHit>(ray, counters, stack);
    }
    std::vector<Entry> stack(max_depth_ + 1);
    return traverse<AnyHit>(ray, counters, stack);
}

RayHit RayBvh::closest_hit(const Ray& ray, TraversalCounters& counters) const { return traverse<false>(ray, counters); }

bool RayBvh::any_hit(const Ray& ray, TraversalCounters& counters) const {
    return traverse<true>(ray, counters).found();
}

} // namespace agglo
