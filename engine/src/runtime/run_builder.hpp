#pragma once
// Internal to the engine's front end: maps a run-time BuilderKind onto the builder templates.

#include <agglo/agglomerative/aac.hpp>
#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/agglomerative/ploc.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/config.hpp>
#include <agglo/core/error.hpp>
#include <agglo/divisive/binned_sah.hpp>
#include <agglo/divisive/median_split.hpp>
#include <agglo/runtime/build.hpp>

#include <agglo/core/point_table.hpp>

#include <algorithm>
#include <array>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#if AGGLO_HAS_FLANN
#include <agglo/agglomerative/flann_chain.hpp>
#endif

namespace agglo::detail {

/// The error of the flann builder in an engine built without FLANN.
inline constexpr std::string_view flann_missing =
    "the flann builder is not in this agglo: it was configured with AGGLO_WITH_FLANN=OFF";

/// Builder's default Config, counting into `stats`.
template <class Builder>
typename Builder::Config counting(BuildStats* stats) {
    typename Builder::Config config;
    config.stats = stats;
    return config;
}

/// Runs the chosen builder with dissimilarity Metric. The locally-ordered builder only exists
/// for reducible metrics; asking for it with another one is an InputError, not a compile error.
template <Dissimilarity Metric>
ClusterTree run_builder(BuilderKind builder, std::span<const typename Metric::Element> elements, BuildStats* stats,
                        const ApproximateKnobs& knobs) {
    constexpr bool reducible = ReducibleDissimilarity<Metric>;
    constexpr bool boxes = std::is_same_v<typename Metric::Element, Box>;
    switch (builder) {
    case BuilderKind::naive: return NaiveBuilder::build<Metric>(elements, {}, counting<NaiveBuilder>(stats));
    case BuilderKind::heap: return HeapBuilder::build<Metric>(elements, {}, counting<HeapBuilder>(stats));
    case BuilderKind::local:
        if constexpr (reducible)
            return LocallyOrderedBuilder::build<Metric>(elements, {}, counting<LocallyOrderedBuilder>(stats));
        else throw InputError("the locally-ordered builder needs a reducible dissimilarity");
    case BuilderKind::parallel:
        if constexpr (reducible)
            return ParallelLocallyOrderedBuilder::build<Metric>(elements, {},
                                                                counting<ParallelLocallyOrderedBuilder>(stats));
        else throw InputError("the parallel locally-ordered builder needs a reducible dissimilarity");
    case BuilderKind::ploc:
        // PLOC and AAC over boxes only: over points each would be one more instantiation per
        // dimension, and the approximate point builders are their own (cluster_points refuses
        // them first).
        if constexpr (boxes) {
            auto config = counting<PlocBuilder>(stats);
            config.radius = knobs.ploc_radius;
            return PlocBuilder::build<Metric>(elements, {}, config);
        } else {
            throw InputError("the ploc builder builds BVHs over boxes only");
        }
    case BuilderKind::aac:
        if constexpr (boxes) {
            auto config = counting<AacBuilder>(stats);
            config.delta = knobs.aac_delta;
            config.epsilon = knobs.aac_epsilon;
            return AacBuilder::build<Metric>(elements, {}, config);
        } else {
            throw InputError("the aac builder builds BVHs over boxes only");
        }
    case BuilderKind::flann:
#if !AGGLO_HAS_FLANN
        throw InputError(std::string(flann_missing));
#else
        if constexpr (reducible && KeyGapBound<Metric>) {
            auto config = counting<FlannChainBuilder>(stats);
            config.checks = knobs.flann_checks;
            return FlannChainBuilder::build<Metric>(elements, {}, config);
        } else {
            throw InputError("the flann builder clusters points under ward linkage only");
        }
#endif
    case BuilderKind::binned_sah:
    case BuilderKind::median:
        // Divisive builders split boxes by their centroids and ignore the metric.
        if constexpr (boxes) {
            if (builder == BuilderKind::median)
                return MedianSplitBuilder::build(elements, counting<MedianSplitBuilder>(stats));
            return BinnedSahBuilder::build(elements, counting<BinnedSahBuilder>(stats));
        } else {
            throw InputError("the " + std::string(name_of(builder)) +
                             " builder is divisive and only builds BVHs over boxes");
        }
    }
    throw InputError("unknown builder kind " + std::to_string(static_cast<int>(builder)));
}

/// Copies the rows of `points` into D-dimensional points and clusters them under Policy<P>.
template <template <class> class Policy, std::size_t D, class T>
ClusterTree cluster_fixed_dimension(BuilderKind builder, PointRows<T> points, BuildStats* stats,
                                    const ApproximateKnobs& knobs) {
    using Point = std::array<double, D>;
    std::vector<Point> elements(points.rows());
    for (std::size_t i = 0; i < elements.size(); ++i) std::copy_n(points.row(i), D, elements[i].begin());
    return run_builder<Policy<Point>>(builder, elements, stats, knobs);
}

/// cluster_fixed_dimension<Policy, D> for the run-time dimension, D = 1..max_point_dimension.
template <template <class> class Policy, class T, std::size_t... Dims>
ClusterTree dispatch_dimension(std::index_sequence<Dims...>, BuilderKind builder, PointRows<T> points,
                               BuildStats* stats, const ApproximateKnobs& knobs) {
    ClusterTree tree;
    const bool found = ((points.dimension == Dims + 1 &&
                         (tree = cluster_fixed_dimension<Policy, Dims + 1>(builder, points, stats, knobs), true)) ||
                        ...);
    if (!found) throw InputError("unsupported dimension " + std::to_string(points.dimension));
    return tree;
}

/// The rows cluster_points passes on, float or double.
using PointView = std::variant<PointRows<double>, PointRows<float>>;

/// dispatch_dimension over every supported dimension.
template <template <class> class Policy>
ClusterTree cluster_any_dimension(BuilderKind builder, PointView points, BuildStats* stats,
                                  const ApproximateKnobs& knobs) {
    return std::visit(
        [&](auto rows) {
            return dispatch_dimension<Policy>(std::make_index_sequence<max_point_dimension>{}, builder, rows, stats,
                                              knobs);
        },
        points);
}

/// One translation unit each (build_ward.cpp, build_centroid.cpp, build_median.cpp): 16
/// dimensions times the builders each policy accepts; float rows share the builders of double
/// points (only the copy differs).
ClusterTree cluster_ward(BuilderKind builder, PointView points, BuildStats* stats, const ApproximateKnobs& knobs);
ClusterTree cluster_centroid(BuilderKind builder, PointView points, BuildStats* stats, const ApproximateKnobs& knobs);
ClusterTree cluster_median(BuilderKind builder, PointView points, BuildStats* stats, const ApproximateKnobs& knobs);

} // namespace agglo::detail
