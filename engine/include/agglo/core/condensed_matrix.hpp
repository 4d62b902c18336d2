#pragma once
// The condensed dissimilarity matrix of scipy.spatial.distance.pdist: what the matrix
// linkage builders take.

#include <agglo/core/point.hpp>
#include <agglo/core/point_table.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace agglo {

/// Number of entries of the condensed matrix of n observations: n (n - 1) / 2.
[[nodiscard]] constexpr std::uint64_t condensed_size(std::uint64_t n) { return n * (n - 1) / 2; }

/// Position of d(i, j), i != j, in the condensed matrix of n observations: the rows of the
/// upper triangle one after the other, as pdist stores them.
[[nodiscard]] constexpr std::uint64_t condensed_index(std::uint64_t n, std::uint64_t i, std::uint64_t j) {
    if (i > j) {
        const std::uint64_t t = i;
        i = j;
        j = t;
    }
    return n * i - i * (i + 1) / 2 + (j - i - 1);
}

/// The Euclidean distance of two points of `dim` coordinates as pdist computes it: the squared
/// differences summed in coordinate order, then sqrt; the one definition the matrix builders,
/// Boruvka's tree and euclidean_distances share, so that all give pdist's bits. Float
/// coordinates are widened first, as SciPy converts its input to double.
template <class T>
[[nodiscard]] double pdist_euclidean(const T* a, const T* b, std::size_t dim) {
    return std::sqrt(squared_distance(a, b, dim));
}

/// A view of the n (n - 1) / 2 pairwise dissimilarities of n observations in pdist's order:
/// what the matrix builders read (a NumPy buffer, a CondensedMatrix). Never writes.
struct CondensedView {
    std::span<const double> values;
    std::size_t observations = 0;

    [[nodiscard]] double operator()(std::size_t i, std::size_t j) const {
        return values[condensed_index(observations, i, j)];
    }
};

/// The same, owning its entries. Plain data.
struct CondensedMatrix {
    std::size_t observations = 0;
    std::vector<double> values;

    [[nodiscard]] double operator()(std::size_t i, std::size_t j) const {
        return values[condensed_index(observations, i, j)];
    }
    // NOLINTNEXTLINE(google-explicit-constructor): a matrix is usable wherever a view is
    operator CondensedView() const { return {values, observations}; }
};

/// The number of observations whose condensed matrix has `entries` entries; InputError naming
/// the length when it is not n (n - 1) / 2 for an n >= 2 (what scipy's linkage refuses too).
[[nodiscard]] std::size_t observations_of_condensed(std::size_t entries);

/// MemoryError unless the condensed matrix of n observations fits in the machine's memory,
/// before anything allocates it.
void check_condensed_fits(std::size_t n);

/// Throws InputError naming the first entry (and its pair i, j) that is NaN, infinite or
/// negative: the input check of the matrix builders.
void validate_condensed(std::span<const double> values, std::size_t observations);

/// Euclidean distances between the rows of `points` (pdist_euclidean), bit for bit what
/// pdist(X, "euclidean") computes. Rows in parallel in the caller's task arena; O(n^2 D) time, n (n - 1) / 2 doubles.
/// InputError for fewer than 2 rows or a non-finite coordinate (named by row and column).
[[nodiscard]] CondensedMatrix euclidean_distances(const PointTable& points);

} // namespace agglo
