#pragma once
// Points whose dimension is known only at run time: what the CSV reader returns and
// cluster_points takes.

#include <agglo/core/error.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace agglo {

/// `dimension` coordinates per row, rows stored one after the other. Plain data.
struct PointTable {
    std::size_t dimension = 0;
    std::vector<double> values; ///< row-major: point i is values[i * dimension .. +dimension)

    [[nodiscard]] std::size_t rows() const { return dimension == 0 ? 0 : values.size() / dimension; }
};

/// Throws InputError unless `table` has at least one coordinate per row and a whole number of
/// rows, naming the short last row.
inline void check_shape(const PointTable& table) {
    if (table.dimension == 0) throw InputError("points have 0 coordinates; at least 1 is needed");
    if (const std::size_t present = table.values.size() % table.dimension; present != 0)
        // Only the last row can be short: rows are consecutive runs of `dimension` values.
        throw InputError("element " + std::to_string(table.values.size() / table.dimension) + ": coordinate " +
                         std::to_string(present) + " is missing (the point table holds " +
                         std::to_string(table.values.size()) + " values, not a multiple of its dimension " +
                         std::to_string(table.dimension) + ")");
}

} // namespace agglo
