#pragma once

#include <agglo/dissimilarity/point_cluster_metric.hpp>

#include <cmath>

namespace agglo {

/// Median linkage (WPGMC, Gower 1967): each cluster is represented by the midpoint of its two
/// parts' representatives, whatever their sizes, and d(A, B) = |mA - mB|^2 (stored squared,
/// reported as the distance by linkage_height, as SciPy does). Neither non-decreasing nor
/// reducible, so only the naive and heap builders accept it. The midpoint 0.5 (a + b) of two
/// coordinates lies between them, so copies of one point keep it bit for bit; the k-d bound is
/// PointClusterMetric's with weight 1. O(D) per evaluation; stateless, thread-safe.
template <PointType P>
struct Median : PointClusterMetric<P, Median<P>> {
    using Base = PointClusterMetric<P, Median<P>>;
    using typename Base::Summary;
    static constexpr bool non_decreasing = false;
    static constexpr bool reducible = false;
    static constexpr const char* name = "median";
    static double weight(double, double) { return 1.0; }
    static double linkage_height(double d) { return std::sqrt(d); }
    /// Counts and sums add as in every point summary; the representative is the midpoint.
    static Summary merge(const Summary& a, const Summary& b) {
        Summary s;
        s.count = a.count + b.count;
        for (std::size_t k = 0; k < Base::dim; ++k) {
            s.sum[k] = a.sum[k] + b.sum[k];
            s.centroid[k] = without_negative_zero(0.5 * (a.centroid[k] + b.centroid[k]));
        }
        return s;
    }
};

} // namespace agglo
