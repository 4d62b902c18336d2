#pragma once
// Axis-aligned boxes: the element type of the BVH metrics.

#include <agglo/core/error.hpp>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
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

/// Smallest box holding both; exact in floating point (only min and max).
template <class T>
[[nodiscard]] BasicBox<T> box_union(const BasicBox<T>& a, const BasicBox<T>& b) {
    return {glm::min(a.lower, b.lower), glm::max(a.upper, b.upper)};
}

using Box = BasicBox<float>;
using DBox = BasicBox<double>;

/// Throws InputError naming `index` and the field when `box` has a non-finite coordinate or
/// lower > upper on some axis.
template <class T>
void validate_box(const BasicBox<T>& box, std::size_t index) {
    static constexpr const char* axis_name[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(box.lower[k]))
            throw element_error(index, std::string("lower.") + axis_name[k] + " is " +
                                           (std::isnan(box.lower[k]) ? "NaN" : "infinite"));
        if (!std::isfinite(box.upper[k]))
            throw element_error(index, std::string("upper.") + axis_name[k] + " is " +
                                           (std::isnan(box.upper[k]) ? "NaN" : "infinite"));
        if (box.lower[k] > box.upper[k])
            throw element_error(index, std::string("inverted box: lower.") + axis_name[k] + " = " +
                                           std::to_string(box.lower[k]) + " > upper." +
                                           axis_name[k] + " = " + std::to_string(box.upper[k]));
    }
}

} // namespace agglo
