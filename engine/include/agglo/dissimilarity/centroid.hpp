#pragma once

#include <agglo/dissimilarity/point_cluster_metric.hpp>

namespace agglo {

/// Centroid linkage (UPGMC): d(A, B) = |cA - cB|^2 between the clusters' centroids; not
/// monotone (UnitWeightPointMetric). O(D) per evaluation; stateless, thread-safe.
template <PointType P>
struct Centroid : UnitWeightPointMetric<P, Centroid<P>> {
    static constexpr const char* name = "centroid";
};

} // namespace agglo
