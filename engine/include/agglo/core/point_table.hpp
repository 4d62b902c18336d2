#pragma once
// Points whose dimension is known only at run time: what the CSV reader returns and
// cluster_points takes.

#include <agglo/core/error.hpp>

#include <concepts>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace agglo {

/// `dimension` coordinates per row, rows stored one after the other. Plain data.
struct PointTable {
    std::size_t dimension = 0;
    std::vector<double> values; ///< row-major: point i is values[i * dimension .. +dimension)

    [[nodiscard]] std::size_t rows() const { return dimension == 0 ? 0 : values.size() / dimension; }
    [[nodiscard]] const double* row(std::size_t i) const { return values.data() + i * dimension; }
};

/// `dimension` coordinates of type T (double or float) per row, rows one after the other in a
/// caller's buffer (a NumPy array, a PointTable's values): what linkage() reads in place. Each
/// coordinate is read as the double it converts to exactly, so float rows give the trees of
/// their values widened to double. A view: the buffer outlives it and does not change.
template <class T>
struct PointRows {
    std::span<const T> values;
    std::size_t dimension = 0;

    [[nodiscard]] std::size_t rows() const { return dimension == 0 ? 0 : values.size() / dimension; }
    [[nodiscard]] const T* row(std::size_t i) const { return values.data() + i * dimension; }
};

/// A PointTable or PointRows: what the builders of observations that only read them take.
template <class P>
concept RowsOfPoints = requires(const P& points, std::size_t i) {
    { points.dimension } -> std::convertible_to<std::size_t>;
    { points.rows() } -> std::same_as<std::size_t>;
    { points.values.size() } -> std::convertible_to<std::size_t>;
    {double(*points.row(i))};
};

/// The rows of `table`, in place.
[[nodiscard]] inline PointRows<double> rows_of(const PointTable& table) { return {table.values, table.dimension}; }

/// Throws InputError unless `table` has at least one coordinate per row and a whole number of
/// rows, naming the short last row.
template <RowsOfPoints Points>
void check_shape(const Points& table) {
    if (table.dimension == 0) throw InputError("points have 0 coordinates; at least 1 is needed");
    if (const std::size_t present = table.values.size() % table.dimension; present != 0)
        // Only the last row can be short: rows are consecutive runs of `dimension` values.
        throw InputError("element " + std::to_string(table.values.size() / table.dimension) + ": coordinate " +
                         std::to_string(present) + " is missing (the point table holds " +
                         std::to_string(table.values.size()) + " values, not a multiple of its dimension " +
                         std::to_string(table.dimension) + ")");
}

} // namespace agglo
