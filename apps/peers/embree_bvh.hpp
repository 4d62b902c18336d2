#pragma once
// Embree 3's rtcBuildBVH as a peer of agglo's builders, for `agglo time` and agglo_bench_bvh:
// one build, timed alone, converted to a ClusterTree over the triangles (or, with spatial
// splits, over pieces of them). Built only where CMake finds Embree 3 (AGGLO_HAS_EMBREE); uses
// agglo's public headers only.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/triangle.hpp>

#include <embree3/rtcore.h>
#include <embree3/rtcore_builder.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace agglo::peers {

/// A BVH over references (pieces of triangles), as spatial splits leave it:
/// element j is the piece pieces[j] of triangle source[j]; the references are
/// in triangle order.
struct ReferenceTree {
    ClusterTree tree;
    std::vector<Box> pieces;
    std::vector<std::uint32_t> source;
};

struct EmbreeResult {
    double seconds = 0;
    ClusterTree tree;
    std::size_t relabelled = 0;
    int threads_seen = 0;
    ReferenceTree references; ///< with spatial splits, instead of tree
};

/// One rtcBuildBVH on a device of `threads` threads, run inside an arena of as
/// many; given the triangles, at HIGH quality with spatial splits (room for
/// twice as many references). InternalError when Embree fails or breaks its
/// promises (a node of other than 2 children, a leaf of other than 1 primitive).
EmbreeResult embree_build(const std::vector<Box>& boxes, RTCBuildQuality quality, int threads,
                          const std::vector<agglo::Triangle>* split_triangles = nullptr);

} // namespace agglo::peers
