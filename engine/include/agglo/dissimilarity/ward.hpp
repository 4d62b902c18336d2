#pragma once

#include <agglo/dissimilarity/point_cluster_metric.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace agglo {

/// Ward's criterion (Ward 1963): d(A, B) = nA nB / (nA + nB) |cA - cB|^2, the increase of the
/// within-cluster sum of squares. Reducible, so the locally-ordered builders accept it, not
/// non-decreasing: DESIGN.md, "Why the locally-ordered result is the greedy result", says when the
/// computed d keeps the greedy tree, "Ward on integer coordinates: one rounding" and "Copies of one
/// point: the centroid clamp" why ties stay ties. linkage_height is SciPy's sqrt(2 d). O(D) per
/// evaluation; stateless, thread-safe.
template <PointType P>
struct Ward : PointClusterMetric<P, Ward<P>, true> {
    static constexpr bool non_decreasing = false;
    static constexpr bool reducible = true;
    static constexpr const char* name = "ward";
    /// Non-decreasing in nb for fixed na: the product and sum of small integers are exact, and a
    /// correctly rounded quotient of an increasing exact function is non-decreasing.
    static double weight(double na, double nb) { return (na * nb) / (na + nb); }
    static double linkage_height(double d) { return std::sqrt(2.0 * d); }

    /// For two clusters whose coordinate sums are all integers below 2^52: d = sum_k (nB sA_k -
    /// nA sB_k)^2 / (nA nB (nA + nB)) with one rounding, where every step before the quotient is
    /// exact (products and the denominator below 2^53, differences up to 2^26, the sum of squares
    /// below 2^53); false where one is not (d then comes from the centroids). Symmetric bit for
    /// bit (DESIGN.md, "Ward on integer coordinates: one rounding").
    static bool distance_from_integer_sums(const double* sum_a, double count_a, const double* sum_b, double count_b,
                                           std::size_t dim, double& d) {
        // Two points: the centroid steps are then the same exact operations (weight 1/2).
        if (count_a == 1 && count_b == 1) return false;
        constexpr double exact_limit = 0x1p53;
        const double denominator = (count_a * count_b) * (count_a + count_b);
        // Computed first and checked after: a product below 2^53 is exact, then so is a
        // difference up to 2^26, its square, and a sum of such squares below 2^53.
        double numerator = 0, largest_product = 0, largest_gap = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const double from_a = count_b * sum_a[k], from_b = count_a * sum_b[k];
            const double gap = from_a - from_b;
            largest_product = std::max(largest_product, std::max(std::fabs(from_a), std::fabs(from_b)));
            largest_gap = std::max(largest_gap, std::fabs(gap));
            numerator += gap * gap;
        }
        if (!(denominator < exact_limit && largest_product < exact_limit && largest_gap <= 0x1p26 &&
              numerator < exact_limit))
            return false;
        d = numerator / denominator;
        return true;
    }
};

} // namespace agglo
