#include "run_builder.hpp"

#include <agglo/dissimilarity/centroid.hpp>

namespace agglo::detail {

ClusterTree cluster_centroid(BuilderKind builder, PointRows<double> points, BuildStats* stats,
                             const ApproximateKnobs& knobs) {
    return cluster_any_dimension<Centroid>(builder, points, stats, knobs);
}

ClusterTree cluster_centroid(BuilderKind builder, PointRows<float> points, BuildStats* stats,
                             const ApproximateKnobs& knobs) {
    return cluster_any_dimension<Centroid>(builder, points, stats, knobs);
}

} // namespace agglo::detail
