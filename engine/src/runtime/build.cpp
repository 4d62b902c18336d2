#include <agglo/runtime/build.hpp>

#include "run_builder.hpp"

#include <agglo/core/error.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/median.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <algorithm>
#include <array>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace agglo {

std::string choice_list(std::span<const std::string_view> names) {
    std::string list;
    for (std::size_t i = 0; i < names.size(); ++i)
        list += std::string(i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string(names[i]);
    return list;
}

namespace {

// Indexed by the enumerators: the one table of each kind of name.
constexpr std::array<std::string_view, 9> builder_table{"naive", "heap",  "local",      "parallel", "ploc",
                                                        "aac",   "flann", "binned-sah", "median"};
constexpr std::array<std::string_view, 2> box_metric_names{"area", "volume"};
constexpr std::array<std::string_view, 7> linkage_names{"ward",    "centroid", "single", "complete",
                                                        "average", "weighted", "median"};

/// Whether `which` selects `kind`.
bool selects(BuilderNames which, BuilderKind kind) {
    return which == BuilderNames::all || (which == BuilderNames::points ? clusters_points(kind) : builds_boxes(kind));
}

/// The names of the builders `which` selects, in table order.
std::vector<std::string_view> names_of(BuilderNames which) {
    std::vector<std::string_view> names;
    for (const BuilderKind kind : all_builders)
        if (selects(which, kind)) names.push_back(name_of(kind));
    return names;
}

/// The kind named `name` among those `which` selects, or an InputError: a builder of the other
/// element type says which command takes it; an unknown name lists the exact agglomerative
/// builders, then the approximate ones and the divisive baselines apart, since they are
/// different kinds of builder.
BuilderKind parse_builder_among(std::string_view name, BuilderNames which) {
    std::vector<std::string_view> exact, approximate, divisive;
    for (const BuilderKind kind : all_builders) {
        if (name_of(kind) == name) {
            if (selects(which, kind)) return kind;
            if (which == BuilderNames::points)
                throw InputError("the " + std::string(name) + " builder builds BVHs over boxes: cluster points with " +
                                 choice_list(names_of(BuilderNames::points)));
            throw InputError("the " + std::string(name) + " builder clusters points only: use it with agglo cluster");
        }
        if (selects(which, kind))
            (is_exact(kind) ? exact : is_approximate(kind) ? approximate : divisive).push_back(name_of(kind));
    }
    if (name == name_of(BuilderKind::flann)) throw InputError(std::string(detail::flann_missing));
    std::string expected = choice_list(exact);
    if (!approximate.empty())
        expected += std::string(divisive.empty() ? ", or" : ",") + " an approximate one: " + choice_list(approximate);
    if (!divisive.empty()) expected += ", or a divisive baseline: " + choice_list(divisive);
    throw InputError("unknown builder '" + std::string(name) + "' (expected " + expected + ")");
}

} // namespace

std::string builder_names(std::string_view separator, BuilderNames which) {
    const std::vector<std::string_view> names = names_of(which);
    std::string joined;
    for (std::size_t i = 0; i < names.size(); ++i)
        joined += std::string(i == 0 ? "" : separator) + std::string(names[i]);
    return joined;
}

BuilderKind parse_any_builder(std::string_view name) { return parse_builder_among(name, BuilderNames::all); }
BuilderKind parse_builder(std::string_view name) { return parse_builder_among(name, BuilderNames::points); }
BuilderKind parse_bvh_builder(std::string_view name) { return parse_builder_among(name, BuilderNames::boxes); }
BoxMetric parse_box_metric(std::string_view name) { return parse_choice<BoxMetric>("metric", name, box_metric_names); }
Linkage parse_linkage(std::string_view name) { return parse_choice<Linkage>("linkage", name, linkage_names); }

std::string_view name_of(BuilderKind kind) { return builder_table.at(static_cast<std::size_t>(kind)); }
std::string_view name_of(BoxMetric metric) { return box_metric_names.at(static_cast<std::size_t>(metric)); }
std::string_view name_of(Linkage linkage) { return linkage_names.at(static_cast<std::size_t>(linkage)); }

ClusterTree build_boxes(BuilderKind builder, BoxMetric metric, std::span<const Box> boxes, BuildStats* stats,
                        const ApproximateKnobs& knobs) {
    if (metric == BoxMetric::area) return detail::run_builder<SurfaceArea<float>>(builder, boxes, stats, knobs);
    return detail::run_builder<Volume<float>>(builder, boxes, stats, knobs);
}

namespace {

template <class T>
ClusterTree cluster_rows(BuilderKind builder, Linkage linkage, PointRows<T> points, BuildStats* stats,
                         const ApproximateKnobs& knobs) {
    if (!clusters_points(builder))
        throw InputError("the " + std::string(name_of(builder)) + " builder " +
                         (is_divisive(builder) ? "is divisive and builds" : "builds") +
                         " BVHs over boxes: cluster points with " + choice_list(names_of(BuilderNames::points)));
    if (!has_point_policy(linkage))
        throw InputError(std::string(name_of(linkage)) +
                         " linkage has no point builder: it runs on the distance matrix (agglo::linkage)");
    if (linkage != Linkage::ward &&
        (builder == BuilderKind::local || builder == BuilderKind::parallel || builder == BuilderKind::flann))
        throw InputError(std::string(name_of(linkage)) + " linkage is not reducible: use --builder naive or heap");
    if (points.dimension == 0 || points.dimension > max_point_dimension)
        throw InputError("points have " + std::to_string(points.dimension) + " coordinates; 1 to " +
                         std::to_string(max_point_dimension) + " are supported");
    check_shape(points);
    if (linkage == Linkage::ward) return detail::cluster_ward(builder, points, stats, knobs);
    if (linkage == Linkage::centroid) return detail::cluster_centroid(builder, points, stats, knobs);
    return detail::cluster_median(builder, points, stats, knobs);
}

} // namespace

ClusterTree cluster_points(BuilderKind builder, Linkage linkage, const PointTable& points, BuildStats* stats,
                           const ApproximateKnobs& knobs) {
    return cluster_rows(builder, linkage, rows_of(points), stats, knobs);
}

ClusterTree cluster_points(BuilderKind builder, Linkage linkage, PointRows<double> points, BuildStats* stats,
                           const ApproximateKnobs& knobs) {
    return cluster_rows(builder, linkage, points, stats, knobs);
}

ClusterTree cluster_points(BuilderKind builder, Linkage linkage, PointRows<float> points, BuildStats* stats,
                           const ApproximateKnobs& knobs) {
    return cluster_rows(builder, linkage, points, stats, knobs);
}

std::vector<LinkageRow> scipy_linkage(Linkage linkage, const ClusterTree& tree) {
    if (!has_point_policy(linkage))
        throw InputError(std::string(name_of(linkage)) + " linkage has no point builder whose heights to map");
    // linkage_height does not depend on the point type; any instantiation gives the mapping.
    using AnyPoint = std::array<double, 1>;
    auto height_of = linkage == Linkage::ward       ? &agglo::linkage_height<Ward<AnyPoint>>
                     : linkage == Linkage::centroid ? &agglo::linkage_height<Centroid<AnyPoint>>
                                                    : &agglo::linkage_height<Median<AnyPoint>>;
    std::vector<double> heights(tree.nodes.size(), 0.0);
    for (std::size_t i = 0; i < tree.nodes.size(); ++i)
        if (!tree.nodes[i].is_leaf()) heights[i] = height_of(tree.nodes[i].height);
    return to_linkage(tree, heights);
}

} // namespace agglo
