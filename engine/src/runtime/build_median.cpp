#include "run_builder.hpp"

#include <agglo/dissimilarity/median.hpp>

namespace agglo::detail {

ClusterTree cluster_median(BuilderKind builder, const PointTable& points, BuildStats* stats,
                           const ApproximateKnobs& knobs) {
    return dispatch_dimension<Median>(std::make_index_sequence<max_point_dimension>{}, builder, points, stats, knobs);
}

} // namespace agglo::detail
