#pragma once

#include <agglo/dissimilarity/point_cluster_metric.hpp>

#include <cmath>

namespace agglo {

/// Ward's criterion (Ward 1963): d(A, B) = nA nB / (nA + nB) |cA - cB|^2, the increase of the
/// within-cluster sum of squares caused by merging A and B. Reducible (Lance-Williams), so the
/// NN-chain / locally-ordered builders accept it; NOT non-decreasing in Walter et al.'s sense
/// (merging a far cluster C into B can move B's centroid towards A). With ties the equality
/// case of reducibility forces d(A,B) = d(A,C) = d(B,C), so the smallest-index tie key keeps the
/// order reducible in exact arithmetic. In double precision the zero ties are kept exactly:
/// the merged centroid is clamped into the children's centroid interval (PointClusterMetric::
/// merge), so clusters of copies of one point all have that point as centroid and d = 0 between
/// them bit for bit, as greedy needs to merge them first in index order (without the clamp,
/// sum / count moved such centroids by an ulp and local/parallel differed from greedy on
/// duplicated points). Otherwise the equality to greedy holds unless rounding reorders two
/// pairs whose exact values differ by under an ulp (CONTRIBUTING.md).
/// linkage_height maps d to SciPy's Ward height sqrt(2 d). O(D) per evaluation; thread-safe.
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
