#pragma once
// The one box geometry: axis-aligned boxes, their union, extent, surface area and longest axis,
// used by every box metric, builder, cost and benchmark, so that all of them round alike.

#include <agglo/core/error.hpp>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

namespace agglo {

/// An axis-aligned box [lower, upper] in 3D with scalar type T. A degenerate box (lower == upper
/// on some axis) is valid; lower > upper on any axis is not.
template <class T>
struct BasicBox {
    using coordinate_type = T; ///< not the type of d: the box metrics measure in double
    glm::vec<3, T> lower{};
    glm::vec<3, T> upper{};

    [[nodiscard]] friend bool operator==(const BasicBox&, const BasicBox&) = default;
};

/// Per-axis pick(a.x, b.x), ... of two 3-vectors, spelled out per component: glm's operator[]
/// is a switch on the index, which a loop GCC does not unroll keeps.
template <class T, glm::qualifier Q, class Pick>
[[nodiscard]] [[gnu::always_inline]] inline glm::vec<3, T, Q> per_axis(const glm::vec<3, T, Q>& a,
                                                                       const glm::vec<3, T, Q>& b, Pick pick) {
    return {pick(a.x, b.x), pick(a.y, b.y), pick(a.z, b.z)};
}

/// Per-axis minimum and maximum of two 3-vectors, by std::min's and std::max's rule (glm::min's
/// and glm::max's too), always inlined: GCC leaves glm's generic per-component call out of line
/// in large functions, a call per vector in the k-d search. On values, not std::min's
/// references, which GCC compiled to branches in the binning loops.
template <class T, glm::qualifier Q>
[[nodiscard]] [[gnu::always_inline]] inline glm::vec<3, T, Q> min_per_axis(const glm::vec<3, T, Q>& a,
                                                                           const glm::vec<3, T, Q>& b) {
    return per_axis(a, b, [](T x, T y) { return y < x ? y : x; });
}
template <class T, glm::qualifier Q>
[[nodiscard]] [[gnu::always_inline]] inline glm::vec<3, T, Q> max_per_axis(const glm::vec<3, T, Q>& a,
                                                                           const glm::vec<3, T, Q>& b) {
    return per_axis(a, b, [](T x, T y) { return x < y ? y : x; });
}

/// Smallest box holding both; exact in floating point (only min and max).
template <class T>
[[nodiscard]] BasicBox<T> box_union(const BasicBox<T>& a, const BasicBox<T>& b) {
    return {min_per_axis(a.lower, b.lower), max_per_axis(a.upper, b.upper)};
}

/// The box every union with a real box replaces: lower = +max, upper = -max.
template <class T = float>
[[nodiscard]] BasicBox<T> empty_box() {
    constexpr T big = std::numeric_limits<T>::max();
    return {glm::vec<3, T>(big), glm::vec<3, T>(-big)};
}

/// Per-axis extent upper - lower, each face converted to double exactly and subtracted once.
template <class T>
[[nodiscard]] glm::dvec3 extent(const BasicBox<T>& box) {
    return glm::dvec3(box.upper) - glm::dvec3(box.lower);
}

/// xy + yz + zx of an extent, in this order: half the surface area.
[[nodiscard]] inline double half_area(const glm::dvec3& e) { return e.x * e.y + e.y * e.z + e.z * e.x; }

/// Surface area 2 (xy + yz + zx) of an extent. Non-decreasing in each non-negative extent (sums
/// and products of non-negative numbers, monotone rounding).
[[nodiscard]] inline double surface_area(const glm::dvec3& e) { return 2.0 * half_area(e); }

/// Surface area of a box, in double.
template <class T>
[[nodiscard]] double surface_area(const BasicBox<T>& box) {
    return surface_area(extent(box));
}

/// The axis of the largest of v[0], ..., v[dims - 1]; the lowest such axis on ties.
template <class Vec>
[[nodiscard]] std::size_t largest_axis(const Vec& v, std::size_t dims = 3) {
    std::size_t axis = 0;
    for (std::size_t k = 1; k < dims; ++k)
        if (v[static_cast<glm::length_t>(k)] > v[static_cast<glm::length_t>(axis)]) axis = k;
    return axis;
}

/// The axis along which the box is longest (its extent in T), the lowest on ties.
template <class T>
[[nodiscard]] std::size_t longest_axis(const BasicBox<T>& box) {
    return largest_axis(box.upper - box.lower);
}

using Box = BasicBox<float>;
using DBox = BasicBox<double>;

/// Throws InputError naming `index` and the field when `box` has a non-finite coordinate or
/// lower > upper on some axis.
template <class T>
void validate_box(const BasicBox<T>& box, std::size_t index) {
    static constexpr const char* axis_name[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
        check_finite(box.lower[k], index, [&] { return std::string("lower.") + axis_name[k]; });
        check_finite(box.upper[k], index, [&] { return std::string("upper.") + axis_name[k]; });
        if (box.lower[k] > box.upper[k])
            throw element_error(index, std::string("inverted box: lower.") + axis_name[k] + " = " +
                                           std::to_string(box.lower[k]) + " > upper." + axis_name[k] + " = " +
                                           std::to_string(box.upper[k]));
    }
}

} // namespace agglo
