#pragma once
// Rays, hits and the work counters of a traversal.

#include <glm/vec3.hpp>

#include <cstdint>
#include <limits>

namespace agglo {

inline constexpr std::uint32_t no_triangle = std::numeric_limits<std::uint32_t>::max();

/// A ray origin + t * direction for t in the open interval (t_min, t_max). The direction need
/// not be normalised (t is then in units of its length) but must not be zero.
struct Ray {
    glm::vec3 origin{};
    glm::vec3 direction{0, 0, 1};
    float t_min = 0;
    float t_max = std::numeric_limits<float>::infinity();
};

/// The nearest hit of a ray: the triangle index (no_triangle when nothing was hit) and t.
/// Two triangles hit at the same t (a shared edge or vertex) resolve to the smaller index, so
/// the answer depends only on the triangles, never on the BVH or the traversal order.
struct RayHit {
    std::uint32_t triangle = no_triangle;
    float t = std::numeric_limits<float>::infinity();
    [[nodiscard]] bool found() const { return triangle != no_triangle; }
    friend bool operator==(const RayHit&, const RayHit&) = default;
};

/// Work a traversal did, added up over rays.
struct TraversalCounters {
    std::uint64_t rays = 0;           ///< rays traced
    std::uint64_t nodes_visited = 0;  ///< node boxes tested against a ray (leaves included)
    std::uint64_t triangle_tests = 0; ///< ray-triangle tests
    TraversalCounters& operator+=(const TraversalCounters& o) {
        rays += o.rays;
        nodes_visited += o.nodes_visited;
        triangle_tests += o.triangle_tests;
        return *this;
    }
};

} // namespace agglo
