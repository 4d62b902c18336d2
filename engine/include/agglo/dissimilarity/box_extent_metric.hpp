#pragma once
// Shared machinery of the metrics that measure the union bounding box (area, volume).

#include <agglo/core/box.hpp>
#include <agglo/core/float.hpp>

#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace agglo {

/// Base of the union-box metrics (area, volume): d(A, B) = Measure(extent of box(A + B)), Measure
/// non-decreasing in each extent and the box merged exactly, so d is non-decreasing as computed
/// (DESIGN.md, "Why the locally-ordered result is the greedy result"). d is a double for float
/// boxes too; double boxes are range-checked (DESIGN.md, "Overflow"). The node bound is a true
/// lower bound of the computed d (DESIGN.md, "The k-d tree's lower bounds"). O(1) per evaluation;
/// stateless, thread-safe.
template <class T, class Measure>
struct BoxExtentMetric {
    using Element = BasicBox<T>;
    using Summary = BasicBox<T>;
    using Scalar = double;
    using Vec = glm::vec<3, T>;
    using Extent = glm::dvec3;
    struct NodeBound {
        Vec min_upper;
        Vec max_lower;
        Vec min_extent; ///< rounded down from the members' double extents
        /// Lets the k-d tree stop a refit where a bound stops changing (faces are never -0).
        [[nodiscard]] friend bool operator==(const NodeBound&, const NodeBound&) = default;
    };
    static constexpr std::size_t key_dimension = 3;
    static constexpr bool non_decreasing = true;
    static constexpr bool reducible = true;

    /// Largest coordinate magnitude validate() accepts: 2^Measure::max_coordinate_exponent.
    static double max_coordinate() { return std::ldexp(1.0, Measure::max_coordinate_exponent); }

    static void validate(const Element& box, std::size_t index) {
        validate_box(box, index);
        // Only double boxes can reach the limit (float coordinates are below 2^128).
        if constexpr (std::numeric_limits<T>::max_exponent > Measure::max_coordinate_exponent) {
            static constexpr const char* axis_name[3] = {"x", "y", "z"};
            const double limit = max_coordinate();
            for (int k = 0; k < 3; ++k)
                for (bool upper : {false, true}) {
                    const double c = upper ? box.upper[k] : box.lower[k];
                    if (std::fabs(c) > limit)
                        throw coordinate_range_error(index, std::string(upper ? "upper." : "lower.") + axis_name[k], c,
                                                     Measure::max_coordinate_exponent, Measure::name,
                                                     std::string("union's ") + Measure::name);
                }
        }
    }
    /// The box with its negative zeros made +0.0 (core/float.hpp); unions of such boxes hold
    /// none either, since min and max return one of their operands.
    static Summary leaf(const Element& box) {
        Summary s;
        for (glm::length_t k = 0; k < 3; ++k) {
            s.lower[k] = without_negative_zero(box.lower[k]);
            s.upper[k] = without_negative_zero(box.upper[k]);
        }
        return s;
    }
    static Summary merge(const Summary& a, const Summary& b) { return box_union(a, b); }
    /// Each face converted to double exactly, then one rounded subtraction (core/box.hpp).
    static Extent extent(const Vec& lower, const Vec& upper) { return agglo::extent(Summary{lower, upper}); }
    /// Overflow (possible only for double boxes that skipped validate()) saturates: an infinite
    /// extent times a zero one (NaN) counts as +inf, which keeps the measure monotone in each
    /// extent and keeps NaN out of every comparison.
    static Scalar saturated(const Extent& extent) {
        // Every coordinate of T within the limit (float's): every measure is finite.
        if constexpr (std::numeric_limits<T>::max_exponent <= Measure::max_coordinate_exponent)
            return Measure::of(extent);
        const Scalar m = Measure::of(extent);
        return m == m ? m : std::numeric_limits<Scalar>::infinity();
    }
    static Scalar measure(const Summary& box) { return saturated(extent(box.lower, box.upper)); }
    static Scalar distance(const Summary& a, const Summary& b) { return measure(box_union(a, b)); }
    /// The box centre, summed in double so float faces near FLT_MAX do not overflow; the exact
    /// midpoint lies between the faces, so its rounding to T is finite.
    static T key(const Summary& box, std::size_t axis) {
        const auto k = static_cast<glm::length_t>(axis);
        return static_cast<T>((double(box.lower[k]) + double(box.upper[k])) * 0.5);
    }
    static NodeBound bound(const Summary& box) {
        return {box.upper, box.lower, rounded_down_extent(extent(box.lower, box.upper))};
    }
    /// A double extent, each axis rounded down to T.
    static Vec rounded_down_extent(const Extent& e) {
        Vec down;
        // Clamped first: converting a double beyond T's range is undefined behaviour.
        for (glm::length_t k = 0; k < 3; ++k)
            down[k] = rounded_down<T>(std::min(e[k], double(std::numeric_limits<T>::max())));
        return down;
    }
    /// bound() of several boxes joined, as a k-d leaf refit folds its members: the smallest
    /// extent kept in double and rounded down once, the same T as rounding each one down, since
    /// rounding down is monotone. O(1) per box, no branch.
    struct Fold {
        Vec min_upper = Vec(std::numeric_limits<T>::infinity());
        Vec max_lower = Vec(-std::numeric_limits<T>::infinity());
        Extent min_extent = Extent(std::numeric_limits<double>::infinity());
        void add(const Summary& box) {
            min_upper = min_per_axis(min_upper, box.upper);
            max_lower = max_per_axis(max_lower, box.lower);
            min_extent = min_per_axis(min_extent, extent(box.lower, box.upper));
        }
        /// For at least one box added.
        [[nodiscard]] NodeBound bound() const { return {min_upper, max_lower, rounded_down_extent(min_extent)}; }
    };
    static NodeBound join(const NodeBound& x, const NodeBound& y) {
        return {min_per_axis(x.min_upper, y.min_upper), max_per_axis(x.max_lower, y.max_lower),
                min_per_axis(x.min_extent, y.min_extent)};
    }
    static Scalar lower_bound(const Summary& q, const NodeBound& node) {
        const Extent spread = extent(min_per_axis(q.lower, node.max_lower), max_per_axis(q.upper, node.min_upper));
        return saturated(max_per_axis(spread, Extent(node.min_extent)));
    }
};

} // namespace agglo
