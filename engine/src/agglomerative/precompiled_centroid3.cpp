#include <agglo/agglomerative/precompiled.hpp>

namespace agglo {

AGGLO_PRECOMPILED_ANY(, precompiled::Centroid3);

} // namespace agglo
