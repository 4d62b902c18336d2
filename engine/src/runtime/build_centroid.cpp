#include "run_builder.hpp"

#include <agglo/dissimilarity/centroid.hpp>

namespace agglo::detail {

ClusterTree cluster_centroid(BuilderKind builder, PointView points, BuildStats* stats, const ApproximateKnobs& knobs) {
    return cluster_any_dimension<Centroid>(builder, points, stats, knobs);
}

} // namespace agglo::detail
