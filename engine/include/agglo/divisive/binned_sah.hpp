#pragma once

#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/divisive/detail/top_down.hpp>

#include <algorithm>
#include <array>
#include <cstddef>
#include <limits>
#include <span>

namespace agglo {

/// Settings of BinnedSahBuilder.
struct BinnedSahBuilderConfig {
    std::size_t grain = 4096;    ///< ranges of at most this many elements are binned and built by one task
    BuildStats* stats = nullptr; ///< where to add work counters (merges = internal nodes); null to skip
};

/// Binned surface-area-heuristic BVH of Wald (RT 2007): at each node the box centroids fall into 16
/// bins along the longest axis of their bounds, and the plane of least SA(left) n_left + SA(right)
/// n_right (ties: the lowest) splits it, stably; coincident centroids are halved in element order.
/// Heuristic: the baseline the greedy trees are compared against. O(N log N) expected (O(N^2) for
/// adversarial chains), O(N) memory; the same bits for every thread count (DESIGN.md, "Top-down
/// builds"); runs in the caller's arena; reentrant.
struct BinnedSahBuilder {
    using Config = BinnedSahBuilderConfig;

    /// Bins per node, as in the paper (15 candidate planes).
    static constexpr std::size_t bin_count = 16;

    [[nodiscard]] static ClusterTree build(std::span<const Box> boxes, const Config& config = {}) {
        const std::size_t grain = config.grain == 0 ? 1 : config.grain;
        detail::TopDownState state(boxes, grain);
        auto split = [&state, grain](std::size_t begin, std::size_t end) {
            return split_range(state, begin, end, grain);
        };
        return detail::build_top_down(state, grain, split, config.stats);
    }

private:
    struct Bin {
        Box box = empty_box();
        std::size_t count = 0;
    };
    using Bins = std::array<Bin, bin_count>;

    static std::size_t split_range(detail::TopDownState& state, std::size_t begin, std::size_t end, std::size_t grain) {
        const auto& order = state.order;
        const std::size_t halfway = begin + (end - begin) / 2;
        const auto binning = detail::CentroidBins::fit(state.centroids, state.order, begin, end, grain, bin_count);
        // All centroids coincide along the axis: halve in element order.
        if (!binning) return halfway;
        auto bin_of = [&](std::uint32_t element) { return binning->bin_of(state.centroids[element]); };
        const Bins bins = parallel::reduce(
            begin, end, {grain, 0}, Bins{},
            [&](std::size_t first, std::size_t last, Bins& partial) {
                for (std::size_t i = first; i < last; ++i) {
                    Bin& bin = partial[bin_of(order[i])];
                    bin.box = box_union(bin.box, state.boxes[order[i]]);
                    ++bin.count;
                }
            },
            [](Bins& total, const Bins& partial) {
                for (std::size_t b = 0; b < bin_count; ++b) {
                    total[b].box = box_union(total[b].box, partial[b].box);
                    total[b].count += partial[b].count;
                }
            });

        // Sweep: SAH cost of every plane between bin b and b + 1 (b = 0..14).
        std::array<double, bin_count> right_area{};
        std::array<std::size_t, bin_count> right_count{};
        Box right_box = empty_box();
        std::size_t right_total = 0;
        for (std::size_t b = bin_count - 1; b > 0; --b) {
            right_box = box_union(right_box, bins[b].box);
            right_total += bins[b].count;
            right_area[b] = right_total ? surface_area(right_box) : 0.0;
            right_count[b] = right_total;
        }
        Box left_box = empty_box();
        std::size_t left_total = 0, best_plane = bin_count;
        double best_cost = std::numeric_limits<double>::infinity();
        for (std::size_t b = 0; b + 1 < bin_count; ++b) {
            left_box = box_union(left_box, bins[b].box);
            left_total += bins[b].count;
            if (left_total == 0 || right_count[b + 1] == 0) continue;
            const double cost =
                surface_area(left_box) * double(left_total) + right_area[b + 1] * double(right_count[b + 1]);
            if (cost < best_cost) {
                best_cost = cost;
                best_plane = b;
            }
        }
        if (best_plane == bin_count) return halfway; // every centroid in one bin (rounding): halve

        const auto first = state.order.begin() + std::ptrdiff_t(begin);
        const auto middle = std::stable_partition(first, state.order.begin() + std::ptrdiff_t(end),
                                                  [&](std::uint32_t element) { return bin_of(element) <= best_plane; });
        return begin + std::size_t(middle - first);
    }
};

} // namespace agglo
