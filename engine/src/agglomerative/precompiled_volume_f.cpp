#include <agglo/agglomerative/precompiled.hpp>

namespace agglo {

AGGLO_PRECOMPILED_REDUCIBLE(, precompiled::VolumeF);

} // namespace agglo
