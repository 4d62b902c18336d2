#pragma once
// Morton (Z-order) codes of points on a grid over their bounding box, for the builders that
// order clusters along a space-filling curve.

#include <agglo/core/parallel.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace agglo {

/// Most axes a Morton code interleaves; further key axes are left out of the order (7 bits per
/// axis at 8 axes).
inline constexpr std::size_t max_morton_axes = 8;

/// Morton codes of n points, point i's coordinate on axis a being key(i, a) for a < axes
/// (at most max_morton_axes are used): each axis is quantised to 63 / axes bits (21 for 3 axes) on a grid over the
/// points' bounding box, and the bits interleaved from the most significant down, axis 0 first.
/// An axis on which all points agree contributes zeros. Coordinates must be finite. O(n) work in
/// the caller's task arena; the codes do not depend on the schedule (min and max are exact).
template <class Key>
[[nodiscard]] std::vector<std::uint64_t> morton_codes(std::size_t n, std::size_t axes,
                                                      const parallel::Schedule& schedule, Key&& key) {
    axes = std::clamp<std::size_t>(axes, 1, max_morton_axes);
    using Range = std::array<double, 2 * max_morton_axes>; // lo of every axis, then hi
    Range identity{};
    for (std::size_t a = 0; a < max_morton_axes; ++a) {
        identity[a] = std::numeric_limits<double>::infinity();
        identity[max_morton_axes + a] = -std::numeric_limits<double>::infinity();
    }
    const Range range = parallel::reduce(
        0, n, schedule, identity,
        [&](std::size_t first, std::size_t last, Range& r) {
            for (std::size_t i = first; i < last; ++i)
                for (std::size_t a = 0; a < axes; ++a) {
                    const double k = static_cast<double>(key(i, a));
                    r[a] = std::min(r[a], k);
                    r[max_morton_axes + a] = std::max(r[max_morton_axes + a], k);
                }
        },
        [&](Range& total, const Range& r) {
            for (std::size_t a = 0; a < max_morton_axes; ++a) {
                total[a] = std::min(total[a], r[a]);
                total[max_morton_axes + a] = std::max(total[max_morton_axes + a], r[max_morton_axes + a]);
            }
        });
    const unsigned bits = static_cast<unsigned>(63 / axes);
    const double cells = std::ldexp(1.0, static_cast<int>(bits)); // 2^bits grid cells per axis
    const double last_cell = std::nextafter(cells, 0.0);          // so that a cell number fits in `bits`
    std::array<double, max_morton_axes> scale{};
    for (std::size_t a = 0; a < axes; ++a) {
        // Halving each term keeps the span finite for coordinates near the largest double.
        const double half_span = 0.5 * range[max_morton_axes + a] - 0.5 * range[a];
        scale[a] = half_span > 0 && std::isfinite(half_span) ? 0.5 * cells / half_span : 0.0;
    }
    std::vector<std::uint64_t> codes(n);
    parallel::for_chunks(0, n, schedule, [&](std::size_t first, std::size_t last) {
        std::array<std::uint64_t, max_morton_axes> cell{};
        for (std::size_t i = first; i < last; ++i) {
            for (std::size_t a = 0; a < axes; ++a) {
                const double t = (static_cast<double>(key(i, a)) - range[a]) * scale[a];
                cell[a] = t > 0 ? static_cast<std::uint64_t>(std::min(t, last_cell)) : 0; // NaN-safe
            }
            std::uint64_t code = 0;
            for (unsigned b = bits; b-- > 0;)
                for (std::size_t a = 0; a < axes; ++a) code = code << 1 | ((cell[a] >> b) & 1u);
            codes[i] = code;
        }
    });
    return codes;
}

} // namespace agglo
