#include "run_builder.hpp"

#include <agglo/dissimilarity/ward.hpp>

namespace agglo::detail {

ClusterTree cluster_ward(BuilderKind builder, PointRows<double> points, BuildStats* stats,
                         const ApproximateKnobs& knobs) {
    return cluster_any_dimension<Ward>(builder, points, stats, knobs);
}

ClusterTree cluster_ward(BuilderKind builder, PointRows<float> points, BuildStats* stats,
                         const ApproximateKnobs& knobs) {
    return cluster_any_dimension<Ward>(builder, points, stats, knobs);
}

} // namespace agglo::detail
