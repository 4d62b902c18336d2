#pragma once
// Triangles: what scenes hold and the ray caster intersects.

#include <agglo/core/box.hpp>
#include <agglo/core/float.hpp>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <utility>

namespace agglo {

/// A triangle by its three vertices. Plain data.
struct Triangle {
    glm::vec3 a, b, c;
};

/// The smallest box holding the triangle; exact (min and max only).
[[nodiscard]] inline Box bounds(const Triangle& t) {
    return {min_per_axis(min_per_axis(t.a, t.b), t.c), max_per_axis(max_per_axis(t.a, t.b), t.c)};
}

/// The boxes of the parts of `t` on either side of the plane where coordinate `axis` equals
/// `position`, each clipped to `within` (the box of the piece of t being split; t's own box at
/// first): what a spatial-split builder asks for (Stich, Friedrich and Dietrich, "Spatial Splits
/// in Bounding Volume Hierarchies", HPG 2009). Edge crossings are computed in double and rounded
/// outwards, so each box holds every point of its part inside `within`; a side that holds no part
/// gets empty_box(). O(1).
[[nodiscard]] inline std::pair<Box, Box> split_bounds(const Triangle& t, const Box& within, int axis, float position) {
    const auto k = static_cast<glm::length_t>(axis);
    Box left = empty_box(), right = empty_box();
    auto add = [](Box& box, const glm::dvec3& p) {
        for (glm::length_t i = 0; i < 3; ++i) {
            box.lower[i] = std::min(box.lower[i], float_below(p[i]));
            box.upper[i] = std::max(box.upper[i], float_above(p[i]));
        }
    };
    const std::array<glm::vec3, 3> v{t.a, t.b, t.c};
    for (std::size_t e = 0; e < 3; ++e) {
        const glm::vec3 &p = v[e], &q = v[(e + 1) % 3];
        if (p[k] <= position) add(left, glm::dvec3(p));
        if (p[k] >= position) add(right, glm::dvec3(p));
        if ((p[k] < position && q[k] > position) || (p[k] > position && q[k] < position)) {
            const double s = (double(position) - double(p[k])) / (double(q[k]) - double(p[k]));
            glm::dvec3 crossing = glm::dvec3(p) + s * (glm::dvec3(q) - glm::dvec3(p));
            crossing[k] = position;
            add(left, crossing);
            add(right, crossing);
        }
    }
    auto clipped = [&within](Box box) {
        box.lower = max_per_axis(box.lower, within.lower);
        box.upper = min_per_axis(box.upper, within.upper);
        for (glm::length_t i = 0; i < 3; ++i)
            if (!(box.lower[i] <= box.upper[i])) return empty_box();
        return box;
    };
    left.upper[k] = std::min(left.upper[k], position);
    right.lower[k] = std::max(right.lower[k], position);
    return {clipped(left), clipped(right)};
}

} // namespace agglo
