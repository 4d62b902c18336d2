#pragma once

#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/divisive/detail/top_down.hpp>

#include <algorithm>
#include <cstddef>
#include <span>

namespace agglo {

/// Settings of MedianSplitBuilder.
struct MedianSplitBuilderConfig {
    std::size_t grain = 4096;    ///< ranges of at most this many elements are built by one task
    BuildStats* stats = nullptr; ///< where to add work counters (merges = internal nodes); null to skip
};

/// Object-median split BVH, the classic cheap divisive baseline (Kay and Kajiya 1986; the "median"
/// builder of Wald, RT 2007): each node splits at the median of its box centroids along the
/// longest axis of their bounds, by (centroid coordinate, element index), so the split is unique.
/// Heuristic. O(N log N) time, O(N) memory; the same bits for every thread count (DESIGN.md,
/// "Top-down builds"); runs in the caller's arena; reentrant.
struct MedianSplitBuilder {
    using Config = MedianSplitBuilderConfig;

    [[nodiscard]] static ClusterTree build(std::span<const Box> boxes, const Config& config = {}) {
        detail::TopDownState state(boxes, config.grain == 0 ? 1 : config.grain);
        auto split = [&state](std::size_t begin, std::size_t end) {
            glm::vec3 lower = state.centroids[state.order[begin]], upper = lower;
            for (std::size_t i = begin + 1; i < end; ++i) {
                lower = min_per_axis(lower, state.centroids[state.order[i]]);
                upper = max_per_axis(upper, state.centroids[state.order[i]]);
            }
            const auto axis = static_cast<glm::length_t>(longest_axis(Box{lower, upper}));
            const std::size_t middle = begin + (end - begin) / 2;
            const auto first = state.order.begin() + std::ptrdiff_t(begin);
            // A strict total order, so the set on each side is unique whatever the range's order.
            std::nth_element(first, state.order.begin() + std::ptrdiff_t(middle),
                             state.order.begin() + std::ptrdiff_t(end), [&](std::uint32_t a, std::uint32_t b) {
                                 const float ca = state.centroids[a][axis], cb = state.centroids[b][axis];
                                 return ca < cb || (ca == cb && a < b);
                             });
            return middle;
        };
        return detail::build_top_down(state, config.grain, split, config.stats);
    }
};

} // namespace agglo
