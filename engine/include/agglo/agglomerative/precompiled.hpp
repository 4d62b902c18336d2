#pragma once
// The builds the engine library compiles once: every agglomerative builder with every shipped
// dissimilarity over the apps' element types (boxes of float and double, 3-D points of double;
// glm::vec3 points for Ward and the hull volume). A translation unit that includes this header
// links them from agglo::engine instead of instantiating and optimising them again, which was
// most of CI's build time in the template-heavy tests; any other dissimilarity or element type
// is instantiated from the builder headers as before. The same code either way: the library is
// compiled with the -ffp-contract=off it imposes on its users.

#include <agglo/agglomerative/aac.hpp>
#include <agglo/agglomerative/chain_rounds.hpp>
#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/agglomerative/ploc.hpp>
#include <agglo/config.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/convex_hull_volume.hpp>
#include <agglo/dissimilarity/diameter.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <glm/vec3.hpp>

#include <array>

#if AGGLO_HAS_FLANN
#include <agglo/agglomerative/flann_chain.hpp>
#endif

namespace agglo::precompiled {

using Point3 = std::array<double, 3>;
using SurfaceAreaF = SurfaceArea<float>;
using SurfaceAreaD = SurfaceArea<double>;
using VolumeF = Volume<float>;
using VolumeD = Volume<double>;
using Ward3 = Ward<Point3>;
using Centroid3 = Centroid<Point3>;
using Diameter3 = Diameter<Point3>;
using ConvexHullVolume3 = ConvexHullVolume<Point3>;
using WardVec3 = Ward<glm::vec3>;
using ConvexHullVolumeVec3 = ConvexHullVolume<glm::vec3>;

} // namespace agglo::precompiled

// KIND is `extern` for the declarations below and empty for the definitions in
// engine/src/agglomerative/precompiled_*.cpp, one file per dissimilarity; both inside namespace agglo.
#define AGGLO_PRECOMPILED_BUILD(KIND, BUILDER, POLICY)                                                                 \
    KIND template ClusterTree BUILDER::build<POLICY>(std::span<const POLICY::Element>, POLICY, const BUILDER::Config&)
/// The builders that take any dissimilarity.
#define AGGLO_PRECOMPILED_ANY(KIND, POLICY)                                                                            \
    AGGLO_PRECOMPILED_BUILD(KIND, NaiveBuilder, POLICY);                                                               \
    AGGLO_PRECOMPILED_BUILD(KIND, HeapBuilder, POLICY);                                                                \
    AGGLO_PRECOMPILED_BUILD(KIND, PlocBuilder, POLICY);                                                                \
    AGGLO_PRECOMPILED_BUILD(KIND, AacBuilder, POLICY)
/// Those and the three that need a reducible one.
#define AGGLO_PRECOMPILED_REDUCIBLE(KIND, POLICY)                                                                      \
    AGGLO_PRECOMPILED_ANY(KIND, POLICY);                                                                               \
    AGGLO_PRECOMPILED_BUILD(KIND, LocallyOrderedBuilder, POLICY);                                                      \
    AGGLO_PRECOMPILED_BUILD(KIND, ParallelLocallyOrderedBuilder, POLICY);                                              \
    AGGLO_PRECOMPILED_BUILD(KIND, ChainRoundsBuilder, POLICY)

// AGGLO_NO_PRECOMPILED leaves the declarations out, so that every build is instantiated where it
// is used: the fuzz targets define it, whose coverage instrumentation must see the builders.
#ifndef AGGLO_NO_PRECOMPILED
namespace agglo {

AGGLO_PRECOMPILED_REDUCIBLE(extern, precompiled::SurfaceAreaF);
AGGLO_PRECOMPILED_REDUCIBLE(extern, precompiled::SurfaceAreaD);
AGGLO_PRECOMPILED_REDUCIBLE(extern, precompiled::VolumeF);
AGGLO_PRECOMPILED_REDUCIBLE(extern, precompiled::VolumeD);
AGGLO_PRECOMPILED_REDUCIBLE(extern, precompiled::Ward3);
#if AGGLO_HAS_FLANN
AGGLO_PRECOMPILED_BUILD(extern, FlannChainBuilder, precompiled::Ward3); // needs a key-gap bound: Ward
#endif
AGGLO_PRECOMPILED_REDUCIBLE(extern, precompiled::Diameter3);
AGGLO_PRECOMPILED_REDUCIBLE(extern, precompiled::ConvexHullVolume3);
AGGLO_PRECOMPILED_REDUCIBLE(extern, precompiled::WardVec3);
AGGLO_PRECOMPILED_REDUCIBLE(extern, precompiled::ConvexHullVolumeVec3);
AGGLO_PRECOMPILED_ANY(extern, precompiled::Centroid3);

} // namespace agglo
#endif
