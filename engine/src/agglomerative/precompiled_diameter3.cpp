#include <agglo/agglomerative/precompiled.hpp>

namespace agglo {

AGGLO_PRECOMPILED_REDUCIBLE(, precompiled::Diameter3);

} // namespace agglo
