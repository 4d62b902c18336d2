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
    /// 2 (xy + yz + zx), in double (core/box.hpp), one evaluation order for d and its bound.
    static double of(const glm::dvec3& e) { return surface_area(e); }
};

} // namespace agglo
