#pragma once
// Points whose dimension is known only at run time: what the CSV reader returns and
// cluster_points takes.

#include <cstddef>
#include <vector>

namespace agglo {

/// `dimension` coordinates per row, rows stored one after the other. Plain data.
struct PointTable {
    std::size_t dimension = 0;
    std::vector<double> values; ///< row-major: point i is values[i * dimension .. +dimension)

    [[nodiscard]] std::size_t rows() const { return dimension == 0 ? 0 : values.size() / dimension; }
};

} // namespace agglo
