#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/parallel.hpp>

#include <cmath>
#include <string>

namespace agglo {

std::size_t observations_of_condensed(std::size_t entries) {
    // n = (1 + sqrt(1 + 8 m)) / 2, checked exactly in integers around the rounded root.
    const auto root = static_cast<std::uint64_t>(std::sqrt(8.0 * double(entries) + 1.0));
    for (std::uint64_t n = root / 2; n <= root / 2 + 2; ++n)
        if (n >= 2 && condensed_size(n) == entries) return n;
    throw InputError("condensed distance matrix of length " + std::to_string(entries) +
                     ": the length must be n (n - 1) / 2 for some n >= 2 observations");
}

void validate_condensed(std::span<const double> values, std::size_t observations) {
    if (values.size() != condensed_size(observations))
        throw InputError("condensed distance matrix of length " + std::to_string(values.size()) + " for " +
                         std::to_string(observations) + " observations (expected " +
                         std::to_string(condensed_size(observations)) + ")");
    for (std::size_t k = 0; k < values.size(); ++k) {
        const double v = values[k];
        if (std::isfinite(v) && v >= 0) continue;
        // Row i holds n - 1 - i entries; walk to the pair only on failure.
        std::size_t i = 0, first = 0;
        while (first + (observations - 1 - i) <= k) first += observations - 1 - i++;
        const std::size_t j = i + 1 + (k - first);
        throw InputError("condensed distance matrix entry " + std::to_string(k) + " (observations " +
                         std::to_string(i) + " and " + std::to_string(j) + ") is " +
                         (std::isnan(v)   ? "NaN"
                          : std::isinf(v) ? "infinite"
                                          : "negative") +
                         ": distances must be finite and non-negative");
    }
}

void check_condensed_fits(std::size_t n) {
    if (n >= 2)
        check_fits_in_memory(condensed_size(n), sizeof(double),
                             "the condensed distance matrix of " + std::to_string(n) + " observations");
}

CondensedMatrix euclidean_distances(const PointTable& points) {
    const std::size_t n = points.rows(), dim = points.dimension;
    if (n < 2) throw InputError("at least 2 observations are needed, got " + std::to_string(n));
    for (std::size_t k = 0; k < points.values.size(); ++k)
        check_finite(points.values[k], k / dim, [&] { return "coordinate " + std::to_string(k % dim); });
    check_condensed_fits(n);
    CondensedMatrix matrix{n, std::vector<double>(condensed_size(n))};
    // Row i costs n - 1 - i distances: small chunks keep the triangle's rows balanced.
    parallel::for_chunks(0, n - 1, parallel::Schedule{16}, [&](std::size_t first, std::size_t last) {
        for (std::size_t i = first; i < last; ++i) {
            const double* x = &points.values[i * dim];
            double* out = &matrix.values[condensed_index(n, i, i + 1)];
            for (std::size_t j = i + 1; j < n; ++j) *out++ = pdist_euclidean(x, &points.values[j * dim], dim);
        }
    });
    return matrix;
}

} // namespace agglo
