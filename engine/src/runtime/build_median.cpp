#include "run_builder.hpp"

#include <agglo/dissimilarity/median.hpp>

namespace agglo::detail {

ClusterTree cluster_median(BuilderKind builder, PointRows<double> points, BuildStats* stats,
                           const ApproximateKnobs& knobs) {
    return cluster_any_dimension<Median>(builder, points, stats, knobs);
}

ClusterTree cluster_median(BuilderKind builder, PointRows<float> points, BuildStats* stats,
                           const ApproximateKnobs& knobs) {
    return cluster_any_dimension<Median>(builder, points, stats, knobs);
}

} // namespace agglo::detail
