#include <agglo/agglomerative/precompiled.hpp>

namespace agglo {

AGGLO_PRECOMPILED_REDUCIBLE(, precompiled::Ward3);
#if AGGLO_HAS_FLANN
AGGLO_PRECOMPILED_BUILD(, FlannChainBuilder, precompiled::Ward3);
#endif

} // namespace agglo
