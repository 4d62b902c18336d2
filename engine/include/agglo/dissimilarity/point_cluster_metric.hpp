#pragma once
// Shared machinery of the centroid-based point metrics (Ward, centroid and median linkage).

#include <agglo/core/float.hpp>
#include <agglo/core/point.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace agglo {

/// Nothing: a PointCluster of a policy that does not track integer sums.
struct NoIntegerFlag {};

/// Summary of a cluster of points: coordinate sums (exact for integer data below 2^53), the
/// element count and the centroid (PointClusterMetric::merge), and, for a policy that computes
/// d from integer sums (Ward), whether every sum is an integer below 2^52. Storage: 2D+1
/// doubles, and one flag where tracked.
template <std::size_t D, bool TracksIntegers = false>
struct PointCluster {
    std::array<double, D> sum{};
    std::array<double, D> centroid{};
    double count = 0;
    [[no_unique_address]] std::conditional_t<TracksIntegers, bool, NoIntegerFlag> integer_sums{};
};

/// Base of the centroid metrics (Ward, centroid linkage): d(A, B) = Weight(nA, nB) |cA - cB|^2,
/// or, with ExactOnIntegers, the policy's distance_from_integer_sums where both clusters' sums
/// are integers and it applies (Ward). The k-d key is the centroid; NodeBound holds the
/// centroid box and the smallest count below a node, and the bound Weight(nA, min count) x
/// (squared gap from cA to the box) uses distance()'s own steps, so it is <= the computed d,
/// each gap shrunk where d may come from the sums (DESIGN.md, "The k-d tree's lower
/// bounds"). O(D) per evaluation; stateless, thread-safe.
template <PointType P, class WeightPolicy, bool ExactOnIntegers = false>
struct PointClusterMetric {
    static constexpr std::size_t dim = PointTraits<P>::dimension;
    using Element = P;
    using Summary = PointCluster<dim, ExactOnIntegers>;
    static constexpr bool exact_on_integers = ExactOnIntegers;
    using Scalar = double;
    struct NodeBound {
        PointBox<dim> centroids;
        double min_count;
    };
    static constexpr std::size_t key_dimension = dim;

    /// |coordinate| <= 2^480 keeps every squared centroid gap, weighted, finite (core/point.hpp).
    static constexpr int max_exponent = 480;
    static void validate(const Element& point, std::size_t index) {
        validate_point(point, index, max_exponent, WeightPolicy::name);
    }
    static Summary leaf(const Element& point) {
        Summary s;
        for (std::size_t k = 0; k < dim; ++k)
            s.sum[k] = s.centroid[k] = without_negative_zero(static_cast<double>(point[static_cast<decltype(0)>(k)]));
        s.count = 1;
        if constexpr (ExactOnIntegers) s.integer_sums = std::all_of(s.sum.begin(), s.sum.end(), is_small_integer);
        return s;
    }
    /// Sums and counts add; the centroid sum / count is clamped into [min(cA, cB), max(cA, cB)],
    /// where the exact centroid lies, so clusters of copies of one point keep it bit for bit
    /// (DESIGN.md, "Copies of one point: the centroid clamp"). Symmetric in a and b bit for
    /// bit: no summary holds a -0.0, and the quotient, which can underflow to -0.0, is made +0.0
    /// before the clamp (DESIGN.md, "Signed zeros").
    static Summary merge(const Summary& a, const Summary& b) {
        Summary s;
        s.count = a.count + b.count;
        for (std::size_t k = 0; k < dim; ++k) {
            s.sum[k] = a.sum[k] + b.sum[k];
            s.centroid[k] = WeightPolicy::merged_coordinate(s.sum[k], s.count, a.centroid[k], b.centroid[k]);
        }
        if constexpr (ExactOnIntegers)
            s.integer_sums = a.integer_sums && b.integer_sums &&
                             std::all_of(s.sum.begin(), s.sum.end(), [](double x) { return std::fabs(x) < 0x1p52; });
        return s;
    }
    /// One coordinate of the merged representative from the merged sum and count and the parts'
    /// representatives a and b (the clamped centroid; median linkage replaces it).
    static double merged_coordinate(double sum, double count, double a, double b) {
        const auto [lo, hi] = std::minmax(a, b);
        return std::clamp(without_negative_zero(sum / count), lo, hi);
    }
    static Scalar distance(const Summary& a, const Summary& b) {
        if constexpr (ExactOnIntegers)
            if (a.integer_sums && b.integer_sums) [[unlikely]]
                if (double d;
                    WeightPolicy::distance_from_integer_sums(a.sum.data(), a.count, b.sum.data(), b.count, dim, d))
                    return d;
        return WeightPolicy::weight(a.count, b.count) * squared_distance(a.centroid, b.centroid);
    }
    static Scalar key(const Summary& s, std::size_t axis) { return s.centroid[axis]; }
    static NodeBound bound(const Summary& s) { return {PointBox<dim>::of(s.centroid), s.count}; }
    static NodeBound join(const NodeBound& x, const NodeBound& y) {
        return {PointBox<dim>::join(x.centroids, y.centroids), std::min(x.min_count, y.min_count)};
    }
    static Scalar lower_bound(const Summary& q, const NodeBound& node) {
        if constexpr (ExactOnIntegers)
            if (q.integer_sums) [[unlikely]] // keeps the centroid path as tight as without the flag
                return WeightPolicy::weight(q.count, node.min_count) * shrunk_squared_gap(q.centroid, node.centroids);
        return WeightPolicy::weight(q.count, node.min_count) *
               squared_distance(q.centroid, node.centroids.nearest(q.centroid));
    }
    /// <= distance(q, s) for every s whose centroid lies at a squared distance of at least
    /// `squared_gap` from q's, as squared_distance or FLANN computes it: the weight at the
    /// smallest count, 1, times the gap shrunk by both sums' rounding; 0 where the gap could be
    /// subnormal (DESIGN.md, "FLANN's answers, certified").
    static Scalar lower_bound_beyond(const Summary& q, double squared_gap) {
        if (!(squared_gap >= 0x1p-900)) return 0;
        const double shrunk = squared_gap * (1.0 - double(4 * dim + 8) * 0x1p-53);
        if constexpr (ExactOnIntegers)
            if (q.integer_sums) {
                // The exact centroids lie within 2^-52 of the stored ones' magnitudes, and a key
                // beyond the gap at most |cq| + gap away from the origin.
                double magnitude = 0;
                for (double c : q.centroid) magnitude = std::max(magnitude, std::fabs(c));
                const double root = std::sqrt(shrunk),
                             slack = 0x1p-49 * std::sqrt(double(dim)) * (2 * magnitude + root);
                const double gap = std::max(0.0, root - slack);
                return WeightPolicy::weight(q.count, 1.0) * (gap * gap * (1.0 - 0x1p-48));
            }
        return WeightPolicy::weight(q.count, 1.0) * shrunk;
    }

private:
    /// squared_distance from c to the box's nearest point, each axis' gap first shrunk by 2^-50 of
    /// the magnitudes involved (more than the error of a centroid rounded from an exact sum,
    /// clamped) and the sum by the steps' rounding: <= the exact squared distance of the exact
    /// centroids, and <= the unshrunk bound (DESIGN.md, "The k-d tree's lower bounds").
    static double shrunk_squared_gap(const std::array<double, dim>& c, const PointBox<dim>& box) {
        double sum = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const double x = c[k], lo = box.lower[k], hi = box.upper[k];
            const double gap = std::max(std::max(lo - x, x - hi), 0.0);
            const double slack = 0x1p-50 * (std::fabs(x) + std::max(std::fabs(lo), std::fabs(hi)));
            const double shrunk = std::max(0.0, gap - slack);
            sum += shrunk * shrunk;
        }
        return sum * (1.0 - double(dim + 8) * 0x1p-52);
    }
};

/// Base of centroid and median linkage: weight 1 whatever the sizes, d stored squared and
/// reported as the distance, as SciPy does. Neither non-decreasing nor reducible (a merge can
/// bring a representative closer to a third cluster, heights can invert), so only the naive and
/// heap builders accept them; the locally-ordered builders refuse them at compile time.
template <PointType P, class Policy>
struct UnitWeightPointMetric : PointClusterMetric<P, Policy> {
    static constexpr bool non_decreasing = false;
    static constexpr bool reducible = false;
    static double weight(double, double) { return 1.0; }
    static double linkage_height(double d) { return std::sqrt(d); }
};

} // namespace agglo
