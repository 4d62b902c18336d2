#pragma once

#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/dissimilarity/concept.hpp>
#include <agglo/divisive/detail/top_down.hpp>

#include <algorithm>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace agglo {

/// Settings of MiddleSplitBuilder.
struct MiddleSplitBuilderConfig {
    std::size_t key_axes = 0;    ///< the leading axes of the dissimilarity's k-d key split on; 0 for all of them
    std::size_t grain = 4096;    ///< ranges of at most this many elements are built by one task
    BuildStats* stats = nullptr; ///< where to add work counters (merges = internal nodes); null to skip
};

/// Spatial-middle split over `D::split_key` (else the k-d key): the divisive light trees Walter et
/// al. compare against (RT 2008, Sec. 5.2), 3D and 6D with LightCluster's split key. Each node
/// splits at the middle of the largest axis of its keys' bounds; a range whose keys coincide, or
/// whose split leaves a side empty, is halved in order. Heights are D::distance of the children;
/// not greedy. O(N log N) for balanced splits (O(N^2) at worst), O(N) memory; the same bits for
/// every thread count (DESIGN.md, "Top-down builds"); runs in the caller's arena; reentrant.
struct MiddleSplitBuilder {
    using Config = MiddleSplitBuilderConfig;

    template <Dissimilarity D>
    [[nodiscard]] static ClusterTree build(std::span<const typename D::Element> elements, D = {},
                                           const Config& config = {}) {
        const std::size_t axes = config.key_axes == 0 ? D::key_dimension : config.key_axes;
        if (axes > D::key_dimension)
            throw InputError("middle split: key_axes " + std::to_string(config.key_axes) + " is above the " +
                             std::to_string(D::key_dimension) + " axes of the " + D::name + " key");
        check_element_count(elements.size());
        for (std::size_t i = 0; i < elements.size(); ++i) D::validate(elements[i], i);
        const std::size_t grain = config.grain == 0 ? 1 : config.grain;
        State<D> state(elements, axes, grain);
        auto split = [&state, axes](std::size_t begin, std::size_t end) {
            return split_range(state, axes, begin, end);
        };
        return detail::build_top_down(state, grain, split, config.stats);
    }

private:
    template <class D>
    static double split_key(const typename D::Summary& s, std::size_t axis) {
        if constexpr (requires { D::split_key(s, axis); }) return double(D::split_key(s, axis));
        else return double(D::key(s, axis));
    }

    /// The numbering, every leaf's summary and its key (`axes` values per element).
    template <class D>
    struct State : detail::TopDownNumbering {
        std::vector<typename D::Summary> summaries; ///< 2N - 1: the leaves', then set_heights' merges
        std::vector<double> keys;

        State(std::span<const typename D::Element> elements, std::size_t axes, std::size_t grain)
                : TopDownNumbering(elements.size()), summaries(2 * elements.size() - 1), keys(elements.size() * axes) {
            parallel::for_chunks(0, elements.size(), {grain, 0}, [&](std::size_t begin, std::size_t end) {
                for (std::size_t i = begin; i < end; ++i) {
                    summaries[i] = D::leaf(elements[i]);
                    for (std::size_t k = 0; k < axes; ++k) keys[i * axes + k] = split_key<D>(summaries[i], k);
                    order[i] = static_cast<std::uint32_t>(i);
                }
            });
        }

        /// Each internal node's summary and height d(left, right), children first (post-order ids).
        void set_heights() {
            for (std::size_t i = element_count(); i < tree.nodes.size(); ++i) {
                ClusterNode& node = tree.nodes[i];
                node.height = double(D::distance(summaries[node.left], summaries[node.right]));
                summaries[i] = D::merge(summaries[node.left], summaries[node.right]);
            }
        }
    };

    template <class D>
    static std::size_t split_range(State<D>& state, std::size_t axes, std::size_t begin, std::size_t end) {
        const std::size_t middle_count = begin + (end - begin) / 2;
        std::size_t best_axis = 0;
        double best_extent = -1, best_middle = 0;
        for (std::size_t k = 0; k < axes; ++k) {
            double lower = state.keys[std::size_t(state.order[begin]) * axes + k], upper = lower;
            for (std::size_t i = begin + 1; i < end; ++i) {
                const double key = state.keys[std::size_t(state.order[i]) * axes + k];
                lower = std::min(lower, key);
                upper = std::max(upper, key);
            }
            if (upper - lower > best_extent) {
                best_axis = k;
                best_extent = upper - lower;
                best_middle = 0.5 * lower + 0.5 * upper; // no overflow for keys near the largest double
            }
        }
        if (!(best_extent > 0)) return middle_count;
        const auto first = state.order.begin() + std::ptrdiff_t(begin);
        const auto middle = std::partition(first, state.order.begin() + std::ptrdiff_t(end), [&](std::uint32_t e) {
            return state.keys[std::size_t(e) * axes + best_axis] < best_middle;
        });
        const auto split = std::size_t(middle - state.order.begin());
        return split == begin || split == end ? middle_count : split;
    }
};

} // namespace agglo
