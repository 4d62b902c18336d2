#include <agglo/agglomerative/precompiled.hpp>

namespace agglo {

AGGLO_PRECOMPILED_REDUCIBLE(, precompiled::WardVec3);

} // namespace agglo
