#pragma once

#include <agglo/core/float.hpp>
#include <agglo/core/point.hpp>

#include <glm/vec3.hpp>

#include <cstddef>
#include <vector>

namespace agglo {

/// Vertices and volume of the convex hull of a small 3D point set (incremental algorithm,
/// O(n^2)); degenerate (coplanar, collinear, coincident) sets keep their distinct points and
/// have volume 0. Exact for integer coordinates below 2^16 (every orientation determinant is
/// then exact in double); elsewhere it is ordinary double-precision geometry, with the volume
/// clamped at 0 (a flat set's rounded faces can sum to slightly below).
struct Hull {
    std::vector<glm::dvec3> vertices;
    double volume = 0;
};
[[nodiscard]] Hull convex_hull(std::vector<glm::dvec3> points);

/// Volume of the convex hull of A + B (Walter et al. RT 2008 list it among example metrics).
/// Non-decreasing in exact arithmetic (the hull of a superset contains the hull); as computed it
/// is exactly so for integer coordinates below 2^16, which the tests use. The summary keeps only
/// the hull's vertices. The k-d tree bound is 0 -- the one bound that is valid for hull volumes
/// computed in floating point whatever their rounding -- so searches are exhaustive: exact,
/// O(n) per query, meant for small sets. Thread-safe (no shared state).
template <PointType P>
requires(PointTraits<P>::dimension == 3) struct ConvexHullVolume {
    using Element = P;
    using Summary = Hull;
    using Scalar = double;
    struct NodeBound {};
    static constexpr std::size_t key_dimension = 3;
    static constexpr bool non_decreasing = true;
    static constexpr bool reducible = true;

    /// |coordinate| <= 2^300 keeps every orientation determinant (products of three coordinate
    /// differences, at most 2^903 each) and hence every volume finite.
    static void validate(const Element& point, std::size_t index) { validate_point(point, index, 300, "hull volume"); }
    static Summary leaf(const Element& p) {
        return {{glm::dvec3(without_negative_zero(double(p[0])), without_negative_zero(double(p[1])),
                            without_negative_zero(double(p[2])))},
                0.0};
    }
    static Summary merge(const Summary& a, const Summary& b) {
        std::vector<glm::dvec3> points = a.vertices;
        points.insert(points.end(), b.vertices.begin(), b.vertices.end());
        return convex_hull(std::move(points));
    }
    static Scalar distance(const Summary& a, const Summary& b) { return merge(a, b).volume; }
    static Scalar key(const Summary& s, std::size_t axis) {
        return s.vertices.front()[static_cast<glm::length_t>(axis)];
    }
    static NodeBound bound(const Summary&) { return {}; }
    static NodeBound join(const NodeBound&, const NodeBound&) { return {}; }
    static Scalar lower_bound(const Summary&, const NodeBound&) { return 0.0; }
};

} // namespace agglo
