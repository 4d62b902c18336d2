#pragma once

#include <agglo/dissimilarity/box_extent_metric.hpp>

namespace agglo {

/// Volume of the union bounding box (Walter et al. RT 2008 discuss it beside surface area).
/// Non-decreasing and exactly symmetric in floating point; O(1) per evaluation. Flat inputs give
/// many zero-volume ties, which the pair order resolves. Measured in double for float boxes too
/// (finite for every finite float box); double boxes must keep |coordinate| <= 2^340.
/// Stateless, thread-safe.
template <class T = float>
struct Volume : BoxExtentMetric<T, Volume<T>> {
    static constexpr const char* name = "volume";
    /// Extents up to 2^341 keep x y z below 2^1023 (box_extent_metric.hpp).
    static constexpr int max_coordinate_exponent = 340;
    static double of(const glm::dvec3& e) { return e.x * e.y * e.z; }
};

} // namespace agglo
