#pragma once

#include <agglo/core/float.hpp>
#include <agglo/core/point.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

namespace agglo {

/// Complete linkage on points: d(A, B) = diameter of A + B, the largest distance between two of
/// its elements (stored squared; linkage_height reports the distance). Non-decreasing exactly in
/// floating point (a max over a superset of the same computed terms). The summary must keep the
/// element set, so merge is O(|A| + |B|) and d is O(|A| |B|): exact, meant for small sets.
/// Key: the cluster's first point. NodeBound: key box and smallest diameter below the node;
/// the bound max(diam A, min diam, squared gap from A's key to the box) is <= the computed d,
/// because each term is <= one of the terms d maximises (same formula, monotone rounding).
template <PointType P>
struct Diameter {
    static constexpr std::size_t dim = PointTraits<P>::dimension;
    using Coords = std::array<double, dim>;
    using Element = P;
    using Scalar = double;
    struct Summary {
        std::vector<Coords> points;
        double squared_diameter = 0;
    };
    struct NodeBound {
        PointBox<dim> keys;
        double min_squared_diameter;
    };
    static constexpr std::size_t key_dimension = dim;
    static constexpr bool non_decreasing = true;
    static constexpr bool reducible = true;

    static double cross_diameter(const Summary& a, const Summary& b) {
        double best = 0;
        for (const Coords& p : a.points)
            for (const Coords& q : b.points) best = std::max(best, squared_distance(p, q));
        return best;
    }
    /// |coordinate| <= 2^480 keeps every squared distance finite (core/point.hpp).
    static void validate(const Element& point, std::size_t index) { validate_point(point, index, 480, "diameter"); }
    static Summary leaf(const Element& point) {
        Coords c;
        for (std::size_t k = 0; k < dim; ++k)
            c[k] = without_negative_zero(static_cast<double>(point[static_cast<decltype(0)>(k)]));
        return {{c}, 0.0};
    }
    static Summary merge(const Summary& a, const Summary& b) {
        Summary s{a.points, distance(a, b)};
        s.points.insert(s.points.end(), b.points.begin(), b.points.end());
        return s;
    }
    static Scalar distance(const Summary& a, const Summary& b) {
        return std::max({a.squared_diameter, b.squared_diameter, cross_diameter(a, b)});
    }
    static Scalar key(const Summary& s, std::size_t axis) { return s.points.front()[axis]; }
    static NodeBound bound(const Summary& s) { return {PointBox<dim>::of(s.points.front()), s.squared_diameter}; }
    static NodeBound join(const NodeBound& x, const NodeBound& y) {
        return {PointBox<dim>::join(x.keys, y.keys), std::min(x.min_squared_diameter, y.min_squared_diameter)};
    }
    static Scalar lower_bound(const Summary& q, const NodeBound& node) {
        const Coords& key = q.points.front();
        return std::max({q.squared_diameter, node.min_squared_diameter, squared_distance(key, node.keys.nearest(key))});
    }
    static double linkage_height(double d) { return std::sqrt(d); }
};

} // namespace agglo
