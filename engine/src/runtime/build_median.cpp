#include "run_builder.hpp"

#include <agglo/dissimilarity/median.hpp>

namespace agglo::detail {

ClusterTree cluster_median(BuilderKind builder, PointView points, BuildStats* stats, const ApproximateKnobs& knobs) {
    return cluster_any_dimension<Median>(builder, points, stats, knobs);
}

} // namespace agglo::detail
