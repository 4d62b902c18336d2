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
#include <span>
#include <utility>
#include <vector>

namespace agglo {

/// Most axes a Morton code interleaves; further key axes are left out of the order (7 bits per
/// axis at 8 axes).
inline constexpr std::size_t max_morton_axes = 8;

/// The (shift, mask) steps that spread 21 or 31 bits to strides 3 or 2 (Baert, "Morton
/// encoding/decoding through bit interleaving", 2013): each step x = (x | x << shift) & mask.
inline constexpr std::array<std::pair<unsigned, std::uint64_t>, 5> spread_steps_2{{{16, 0x0000ffff0000ffff},
                                                                                   {8, 0x00ff00ff00ff00ff},
                                                                                   {4, 0x0f0f0f0f0f0f0f0f},
                                                                                   {2, 0x3333333333333333},
                                                                                   {1, 0x5555555555555555}}};
inline constexpr std::array<std::pair<unsigned, std::uint64_t>, 5> spread_steps_3{{{32, 0x001f00000000ffff},
                                                                                   {16, 0x001f0000ff0000ff},
                                                                                   {8, 0x100f00f00f00f00f},
                                                                                   {4, 0x10c30c30c30c30c3},
                                                                                   {2, 0x1249249249249249}}};

/// The low 63 / stride bits of x, bit b moved to bit b * stride (the other bits zero): shifts
/// and masks for the strides 2 and 3, bit by bit for the others.
[[nodiscard]] constexpr std::uint64_t spread_bits(std::uint64_t x, std::size_t stride) {
    const auto spread = [](std::uint64_t v, const auto& steps) {
        for (const auto& [shift, mask] : steps) v = (v | v << shift) & mask;
        return v;
    };
    switch (stride) {
    case 1: return x & ~(std::uint64_t{1} << 63);
    case 2: return spread(x & 0x7fffffff, spread_steps_2);
    case 3: return spread(x & 0x1fffff, spread_steps_3);
    default: {
        std::uint64_t spread = 0;
        for (std::size_t b = 0; b < 63 / stride; ++b) spread |= ((x >> b) & 1u) << (b * stride);
        return spread;
    }
    }
}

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
            for (std::size_t a = 0; a < axes; ++a) code |= spread_bits(cell[a], axes) << (axes - 1 - a);
            codes[i] = code;
        }
    });
    return codes;
}

/// A Morton code and the index of the point it belongs to.
struct CodedIndex {
    std::uint64_t code;
    std::uint32_t index;
};

/// The points ordered by (code, index): a least-significant-digit radix sort, 11 bits a pass,
/// stable, so equal codes keep their index order; a pass in which every code has the same digit
/// is skipped. O(n) per pass, at most 6 passes; sequential, since at 1 and 2 threads it is still
/// faster than a parallel comparison sort (about twice as fast at one thread).
[[nodiscard]] inline std::vector<CodedIndex> sorted_by_code(std::span<const std::uint64_t> codes) {
    constexpr unsigned digit_bits = 11, digits = (64 + digit_bits - 1) / digit_bits;
    constexpr std::size_t buckets = std::size_t{1} << digit_bits;
    const std::size_t n = codes.size();
    std::vector<std::array<std::uint32_t, buckets>> count(digits);
    for (auto& c : count) c.fill(0);
    std::vector<CodedIndex> order(n), spare(n);
    for (std::size_t i = 0; i < n; ++i) {
        order[i] = {codes[i], static_cast<std::uint32_t>(i)};
        for (unsigned d = 0; d < digits; ++d) ++count[d][(codes[i] >> (d * digit_bits)) & (buckets - 1)];
    }
    for (unsigned d = 0; d < digits; ++d) {
        std::array<std::uint32_t, buckets>& offset = count[d];
        if (std::find(offset.begin(), offset.end(), n) != offset.end()) continue;
        std::uint32_t sum = 0;
        for (std::uint32_t& c : offset) sum += std::exchange(c, sum);
        for (const CodedIndex& item : order) spare[offset[(item.code >> (d * digit_bits)) & (buckets - 1)]++] = item;
        order.swap(spare);
    }
    return order;
}

} // namespace agglo
