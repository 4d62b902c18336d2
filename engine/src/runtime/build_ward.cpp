#include "run_builder.hpp"

#include <agglo/dissimilarity/ward.hpp>

namespace agglo::detail {

ClusterTree cluster_ward(BuilderKind builder, const PointTable& points, BuildStats* stats,
                         const ApproximateKnobs& knobs) {
    return dispatch_dimension<Ward>(std::make_index_sequence<max_point_dimension>{}, builder, points, stats, knobs);
}

} // namespace agglo::detail
