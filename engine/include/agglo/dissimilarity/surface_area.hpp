#pragma once

#include <agglo/dissimilarity/box_extent_metric.hpp>

namespace agglo {

/// Surface area of the union bounding box: the BVH metric of Walter et al., "Fast Agglomerative
/// Clustering for Rendering" (RT 2008), Sec. 4. Non-decreasing and exactly symmetric in floating
/// point; O(1) per evaluation. Stateless, thread-safe.
template <class T = float>
struct SurfaceArea : BoxExtentMetric<T, SurfaceArea<T>> {
    /// 2 (xy + yz + zx), one fixed evaluation order shared by d and its lower bound.
    static T of(const glm::vec<3, T>& e) { return T(2) * (e.x * e.y + e.y * e.z + e.z * e.x); }
};

} // namespace agglo
