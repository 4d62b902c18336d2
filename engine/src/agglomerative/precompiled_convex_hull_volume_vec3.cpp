#include <agglo/agglomerative/precompiled.hpp>

namespace agglo {

AGGLO_PRECOMPILED_REDUCIBLE(, precompiled::ConvexHullVolumeVec3);

} // namespace agglo
