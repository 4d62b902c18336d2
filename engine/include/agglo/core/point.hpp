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

/// Squared Euclidean distance of two `dim`-coordinate vectors, summed over the axes in order
/// (one evaluation order for a metric, its k-d bound and its run-time-dimension builders);
/// float coordinates widened to double first.
template <class T>
[[nodiscard]] double squared_distance(const T* a, const T* b, std::size_t dim) {
    double sum = 0;
    for (std::size_t k = 0; k < dim; ++k) {
        const double diff = double(a[k]) - double(b[k]);
        sum += diff * diff;
    }
    return sum;
}

/// Continues squared_distance(a, b[j], .) over the coordinates [first, last) in sum[j] for
/// j < Lanes, in the same order, so sums started at 0 and run over [0, dim) in pieces equal
/// squared_distance bit for bit. The lanes interleave: independent additions in flight instead
/// of one chain of dependent ones.
template <std::size_t Lanes, class T>
void add_squared_distances(const T* a, const T* const (&b)[Lanes], std::size_t first, std::size_t last,
                           double (&sum)[Lanes]) {
    for (std::size_t k = first; k < last; ++k)
        for (std::size_t j = 0; j < Lanes; ++j) {
            const double diff = double(a[k]) - double(b[j][k]);
            sum[j] += diff * diff;
        }
}

template <std::size_t D>
[[nodiscard]] double squared_distance(const std::array<double, D>& a, const std::array<double, D>& b) {
    return squared_distance(a.data(), b.data(), D);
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

/// Throws InputError naming `index` and the coordinate when one of the `dim` coordinates at p is
/// not finite or lies beyond 2^max_exponent, naming the metric too: each point metric picks the
/// exponent under which its d of any two clusters of such points is finite (DESIGN.md,
/// "Overflow").
template <class T>
void validate_point(const T* p, std::size_t dim, std::size_t index, int max_exponent, const char* metric) {
    for (std::size_t k = 0; k < dim; ++k)
        check_finite(double(p[k]), index, [k] { return "coordinate " + std::to_string(k); });
    const double limit = std::ldexp(1.0, max_exponent);
    for (std::size_t k = 0; k < dim; ++k)
        if (std::fabs(double(p[k])) > limit)
            throw coordinate_range_error(index, "coordinate " + std::to_string(k), double(p[k]), max_exponent, metric,
                                         "d");
}

/// The same for a point of a fixed dimension.
template <PointType P>
void validate_point(const P& point, std::size_t index, int max_exponent, const char* metric) {
    std::array<double, PointTraits<P>::dimension> coordinates;
    for (std::size_t k = 0; k < coordinates.size(); ++k)
        coordinates[k] = static_cast<double>(point[static_cast<decltype(0)>(k)]);
    validate_point(coordinates.data(), coordinates.size(), index, max_exponent, metric);
}

} // namespace agglo
