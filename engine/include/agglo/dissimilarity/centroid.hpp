#pragma once

#include <agglo/dissimilarity/point_cluster_metric.hpp>

#include <cmath>

namespace agglo {

/// Centroid linkage (UPGMC): d(A, B) = |cA - cB|^2 between the clusters' centroids (stored
/// squared, reported as the distance by linkage_height, as SciPy does). Neither non-decreasing
/// nor reducible: a merge can bring a centroid closer to a third cluster, heights can invert,
/// so only the naive and heap builders accept it; the locally-ordered builders refuse it at
/// compile time. O(D) per evaluation; thread-safe.
template <PointType P>
struct Centroid : PointClusterMetric<P, Centroid<P>> {
    static constexpr bool non_decreasing = false;
    static constexpr bool reducible = false;
    static constexpr const char* name = "centroid";
    static double weight(double, double) { return 1.0; }
    static double linkage_height(double d) { return std::sqrt(d); }
};

} // namespace agglo
