#pragma once

#include <agglo/dissimilarity/box_extent_metric.hpp>

namespace agglo {

/// Volume of the union bounding box (Walter et al. RT 2008 discuss it beside surface area).
/// Non-decreasing and exactly symmetric in floating point; O(1) per evaluation. Flat inputs give
/// many zero-volume ties, which the pair order resolves. Stateless, thread-safe.
template <class T = float>
struct Volume : BoxExtentMetric<T, Volume<T>> {
    static T of(const glm::vec<3, T>& e) { return e.x * e.y * e.z; }
};

} // namespace agglo
