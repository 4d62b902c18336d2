#pragma once
// Shared machinery of the centroid-based point metrics (Ward, centroid distance).

#include <agglo/core/float.hpp>
#include <agglo/core/point.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace agglo {

/// Summary of a cluster of points: coordinate sums (exact for integer data below 2^53), the
/// element count and the centroid (PointClusterMetric::merge). Storage: 2D+1 doubles.
template <std::size_t D>
struct PointCluster {
    std::array<double, D> sum{};
    std::array<double, D> centroid{};
    double count = 0;
};

/// Base of the centroid metrics (Ward, centroid linkage): d(A, B) = Weight(nA, nB) |cA - cB|^2.
/// The k-d key is the centroid; NodeBound holds the centroid box and the smallest count below a
/// node, and the bound Weight(nA, min count) x (squared gap from cA to the box) uses distance()'s
/// own steps, so it is <= the computed d (CONTRIBUTING.md, "The k-d tree's lower bounds").
/// O(D) per evaluation; stateless, thread-safe.
template <PointType P, class WeightPolicy>
struct PointClusterMetric {
    static constexpr std::size_t dim = PointTraits<P>::dimension;
    using Element = P;
    using Summary = PointCluster<dim>;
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
        return s;
    }
    /// Sums and counts add; the centroid sum / count is clamped into [min(cA, cB), max(cA, cB)],
    /// where the exact centroid lies, so clusters of copies of one point keep it bit for bit
    /// (CONTRIBUTING.md, "Copies of one point: the centroid clamp"). Symmetric in a and b bit for
    /// bit: no summary holds a -0.0, and the quotient, which can underflow to -0.0, is made +0.0
    /// before the clamp (CONTRIBUTING.md, "Signed zeros").
    static Summary merge(const Summary& a, const Summary& b) {
        Summary s;
        s.count = a.count + b.count;
        for (std::size_t k = 0; k < dim; ++k) {
            s.sum[k] = a.sum[k] + b.sum[k];
            s.centroid[k] = WeightPolicy::merged_coordinate(s.sum[k], s.count, a.centroid[k], b.centroid[k]);
        }
        return s;
    }
    /// One coordinate of the merged representative from the merged sum and count and the parts'
    /// representatives a and b (the clamped centroid; median linkage replaces it).
    static double merged_coordinate(double sum, double count, double a, double b) {
        const auto [lo, hi] = std::minmax(a, b);
        return std::clamp(without_negative_zero(sum / count), lo, hi);
    }
    static Scalar distance(const Summary& a, const Summary& b) {
        return WeightPolicy::weight(a.count, b.count) * squared_distance(a.centroid, b.centroid);
    }
    static Scalar key(const Summary& s, std::size_t axis) { return s.centroid[axis]; }
    static NodeBound bound(const Summary& s) { return {PointBox<dim>::of(s.centroid), s.count}; }
    static NodeBound join(const NodeBound& x, const NodeBound& y) {
        return {PointBox<dim>::join(x.centroids, y.centroids), std::min(x.min_count, y.min_count)};
    }
    static Scalar lower_bound(const Summary& q, const NodeBound& node) {
        return WeightPolicy::weight(q.count, node.min_count) *
               squared_distance(q.centroid, node.centroids.nearest(q.centroid));
    }
    /// <= distance(q, s) for every s whose centroid lies at a squared distance of at least
    /// `squared_gap` from q's, as squared_distance or FLANN computes it: the weight at the
    /// smallest count, 1, times the gap shrunk by both sums' rounding; 0 where the gap could be
    /// subnormal (CONTRIBUTING.md, "FLANN's answers, certified").
    static Scalar lower_bound_beyond(const Summary& q, double squared_gap) {
        if (!(squared_gap >= 0x1p-900)) return 0;
        return WeightPolicy::weight(q.count, 1.0) * (squared_gap * (1.0 - double(4 * dim + 8) * 0x1p-53));
    }
};

} // namespace agglo
