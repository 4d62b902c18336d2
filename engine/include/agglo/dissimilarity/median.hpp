#pragma once

#include <agglo/dissimilarity/point_cluster_metric.hpp>

namespace agglo {

/// Median linkage (WPGMC, Gower 1967): each cluster is represented by the midpoint of its two
/// parts' representatives, whatever their sizes, and d(A, B) = |mA - mB|^2; not monotone
/// (UnitWeightPointMetric). The midpoint 0.5 (a + b) of two coordinates lies between them, so
/// copies of one point keep it bit for bit; the k-d bound is PointClusterMetric's with weight 1.
/// O(D) per evaluation; stateless, thread-safe.
template <PointType P>
struct Median : UnitWeightPointMetric<P, Median<P>> {
    static constexpr const char* name = "median";
    /// The midpoint of the parts' representatives, whatever their sizes.
    static double merged_coordinate(double, double, double a, double b) { return without_negative_zero(0.5 * (a + b)); }
};

} // namespace agglo
