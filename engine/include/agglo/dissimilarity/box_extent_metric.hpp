#pragma once
// Shared machinery of the metrics that measure the union bounding box (area, volume).

#include <agglo/core/box.hpp>

#include <algorithm>
#include <cstddef>
#include <limits>

namespace agglo {

/// Base of the union-box metrics: d(A, B) = Measure(extent of box(A + B)), where Measure is
/// non-decreasing in each extent (area, volume). Summary = the cluster's box; merge is exact
/// (min/max), so d(A,B) == measure of merge(A,B) bit for bit, and d is non-decreasing exactly
/// in floating point: the union box only grows, the extent is one rounded subtraction
/// (monotone), and the measure is sums and products of non-negative rounded values (monotone).
///
/// NodeBound keeps, per axis, the smallest upper face, the largest lower face and the smallest
/// extent of the boxes below a node. For every member X and axis k the computed union extent
/// fl(max(Au,Xu) - min(Al,Xl)) is >= fl(max(Au, minU) - min(Al, maxL)) and >= fl(Xu - Xl) >=
/// minExtent, by monotone rounding of the same subtraction; Measure of those per-axis bounds,
/// by the same formula, is then <= d(A, X). No slack factor is needed.
template <class T, class Measure>
struct BoxExtentMetric {
    using Element = BasicBox<T>;
    using Summary = BasicBox<T>;
    using Scalar = T;
    using Vec = glm::vec<3, T>;
    struct NodeBound {
        Vec min_upper;
        Vec max_lower;
        Vec min_extent;
    };
    static constexpr std::size_t key_dimension = 3;
    static constexpr bool non_decreasing = true;
    static constexpr bool reducible = true;

    static void validate(const Element& box, std::size_t index) { validate_box(box, index); }
    static Summary leaf(const Element& box) { return box; }
    static Summary merge(const Summary& a, const Summary& b) { return box_union(a, b); }
    /// Overflow saturates: an infinite extent times a zero one (NaN) counts as +inf, which keeps
    /// the measure monotone in each extent and keeps NaN out of every comparison.
    static Scalar saturated(const Vec& extent) {
        const Scalar m = Measure::of(extent);
        return m == m ? m : std::numeric_limits<Scalar>::infinity();
    }
    static Scalar measure(const Summary& box) { return saturated(box.upper - box.lower); }
    static Scalar distance(const Summary& a, const Summary& b) { return measure(box_union(a, b)); }
    static Scalar key(const Summary& box, std::size_t axis) {
        const auto k = static_cast<glm::length_t>(axis);
        return (box.lower[k] + box.upper[k]) * T(0.5);
    }
    static NodeBound bound(const Summary& box) { return {box.upper, box.lower, box.upper - box.lower}; }
    static NodeBound join(const NodeBound& x, const NodeBound& y) {
        return {glm::min(x.min_upper, y.min_upper), glm::max(x.max_lower, y.max_lower),
                glm::min(x.min_extent, y.min_extent)};
    }
    static Scalar lower_bound(const Summary& q, const NodeBound& node) {
        const Vec spread = glm::max(q.upper, node.min_upper) - glm::min(q.lower, node.max_lower);
        return saturated(glm::max(spread, node.min_extent));
    }
};

} // namespace agglo
