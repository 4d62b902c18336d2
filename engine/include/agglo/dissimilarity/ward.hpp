#pragma once

#include <agglo/dissimilarity/point_cluster_metric.hpp>

#include <cmath>

namespace agglo {

/// Ward's criterion (Ward 1963): d(A, B) = nA nB / (nA + nB) |cA - cB|^2, the increase of the
/// within-cluster sum of squares caused by merging A and B. Reducible (Lance-Williams), so the
/// locally-ordered builders accept it, but not non-decreasing (merging a far cluster into B can
/// move B's centroid towards A): CONTRIBUTING.md, "Why the locally-ordered result is the greedy
/// result", says when the computed d keeps the greedy tree, and "Copies of one point: the
/// centroid clamp" how zero ties stay exact. linkage_height maps d to SciPy's Ward height
/// sqrt(2 d). O(D) per evaluation; stateless, thread-safe.
template <PointType P>
struct Ward : PointClusterMetric<P, Ward<P>> {
    static constexpr bool non_decreasing = false;
    static constexpr bool reducible = true;
    static constexpr const char* name = "ward";
    /// Non-decreasing in nb for fixed na: the product and sum of small integers are exact, and a
    /// correctly rounded quotient of an increasing exact function is non-decreasing.
    static double weight(double na, double nb) { return (na * nb) / (na + nb); }
    static double linkage_height(double d) { return std::sqrt(2.0 * d); }
};

} // namespace agglo
