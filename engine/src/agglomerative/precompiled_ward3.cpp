#include <agglo/agglomerative/precompiled.hpp>

namespace agglo {

AGGLO_PRECOMPILED_REDUCIBLE(, precompiled::Ward3);
AGGLO_PRECOMPILED_BUILD(, FlannChainBuilder, precompiled::Ward3);

} // namespace agglo
