#pragma once
// Points of a fixed dimension: the element type of the data-analysis metrics.

#include <agglo/core/error.hpp>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <glm/vector_relational.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string>

namespace agglo {

/// Adapts a point type to the engine: its dimension and coordinate access. Provided for GLM
/// vectors (dimension 1 to 4) and std::array (any dimension, used by the CSV front end).
template <class P>
struct PointTraits;

template <glm::length_t D, class T, glm::qualifier Q>
struct PointTraits<glm::vec<D, T, Q>> {
    static constexpr std::size_t dimension = D;
    using Scalar = T;
};

template <class T, std::size_t D>
struct PointTraits<std::array<T, D>> {
    static constexpr std::size_t dimension = D;
    using Scalar = T;
};

template <class P>
concept PointType = requires(const P& p) {
    PointTraits<P>::dimension;
    {p[0]};
};

/// Squared Euclidean distance, summed over the axes in order (one evaluation order for a metric
/// and its k-d bound).
template <std::size_t D>
[[nodiscard]] double squared_distance(const std::array<double, D>& a, const std::array<double, D>& b) {
    double sum = 0;
    for (std::size_t k = 0; k < D; ++k) {
        const double diff = a[k] - b[k];
        sum += diff * diff;
    }
    return sum;
}

/// The box of a set of D-dimensional points, as a k-d node bounds point keys; exact (min/max).
template <std::size_t D>
struct PointBox {
    std::array<double, D> lower;
    std::array<double, D> upper;

    [[nodiscard]] static PointBox of(const std::array<double, D>& p) { return {p, p}; }
    [[nodiscard]] static PointBox join(const PointBox& a, const PointBox& b) {
        PointBox r;
        for (std::size_t k = 0; k < D; ++k) {
            r.lower[k] = std::min(a.lower[k], b.lower[k]);
            r.upper[k] = std::max(a.upper[k], b.upper[k]);
        }
        return r;
    }
    /// The point of the box nearest to q (q clamped per axis): for every point x of the set,
    /// each |q - nearest| <= |q - x| per axis, computed by the same subtraction.
    [[nodiscard]] std::array<double, D> nearest(const std::array<double, D>& q) const {
        std::array<double, D> p;
        for (std::size_t k = 0; k < D; ++k) p[k] = std::clamp(q[k], lower[k], upper[k]);
        return p;
    }
};

/// Throws InputError naming `index` and the coordinate when `point` is not finite.
template <PointType P>
void validate_point(const P& point, std::size_t index) {
    for (std::size_t k = 0; k < PointTraits<P>::dimension; ++k)
        check_finite(point[static_cast<decltype(0)>(k)], index, [k] { return "coordinate " + std::to_string(k); });
}

/// As above, and refuses a coordinate beyond 2^max_exponent, naming the element, the coordinate
/// and the metric: each point metric picks the exponent under which its d of any two clusters
/// of such points is finite (CONTRIBUTING.md, "Overflow").
template <PointType P>
void validate_point(const P& point, std::size_t index, int max_exponent, const char* metric) {
    validate_point(point, index);
    const double limit = std::ldexp(1.0, max_exponent);
    for (std::size_t k = 0; k < PointTraits<P>::dimension; ++k) {
        const double v = static_cast<double>(point[static_cast<decltype(0)>(k)]);
        if (std::fabs(v) > limit)
            throw coordinate_range_error(index, "coordinate " + std::to_string(k), v, max_exponent, metric, "d");
    }
}

} // namespace agglo
