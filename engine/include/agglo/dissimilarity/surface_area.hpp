#pragma once

#include <agglo/dissimilarity/box_extent_metric.hpp>

namespace agglo {

/// Surface area of the union bounding box: the BVH metric of Walter et al., "Fast Agglomerative
/// Clustering for Rendering" (RT 2008), Sec. 4. Non-decreasing and exactly symmetric in floating
/// point; O(1) per evaluation. Measured in double for float boxes too (finite for every finite
/// float box); double boxes must keep |coordinate| <= 2^508. Stateless, thread-safe.
template <class T = float>
struct SurfaceArea : BoxExtentMetric<T, SurfaceArea<T>> {
    static constexpr const char* name = "area";
    /// Extents up to 2^509 keep 2 (xy + yz + zx) below 2^1021 (box_extent_metric.hpp).
    static constexpr int max_coordinate_exponent = 508;
    /// 2 (xy + yz + zx), in double, one fixed evaluation order shared by d and its lower bound.
    static double of(const glm::dvec3& e) { return 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x); }
};

} // namespace agglo
