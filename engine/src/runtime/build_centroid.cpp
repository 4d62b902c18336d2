#include "run_builder.hpp"

#include <agglo/dissimilarity/centroid.hpp>

namespace agglo::detail {

ClusterTree cluster_centroid(BuilderKind builder, const PointTable& points, BuildStats* stats,
                             const ApproximateKnobs& knobs) {
    return dispatch_dimension<Centroid>(std::make_index_sequence<max_point_dimension>{}, builder, points, stats, knobs);
}

} // namespace agglo::detail
