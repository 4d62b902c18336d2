#include "run_builder.hpp"

#include <agglo/dissimilarity/ward.hpp>

namespace agglo::detail {

ClusterTree cluster_ward(BuilderKind builder, PointView points, BuildStats* stats, const ApproximateKnobs& knobs) {
    return cluster_any_dimension<Ward>(builder, points, stats, knobs);
}

} // namespace agglo::detail
