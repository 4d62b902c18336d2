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
#include <string>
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

/// An Embree device kept across builds, as a renderer keeps one and rebuilds into it. Made
/// with "threads=N" for the most threads any build will use: with oneTBB tasking Embree holds
/// a process-wide tbb::global_control of N while the device lives, so a device of fewer
/// threads would cap every other arena; each build runs in an arena of its own thread count.
/// Not copyable; one build at a time.
class EmbreeDevice {
public:
    explicit EmbreeDevice(int most_threads);
    ~EmbreeDevice();
    EmbreeDevice(const EmbreeDevice&) = delete;
    EmbreeDevice& operator=(const EmbreeDevice&) = delete;

    [[nodiscard]] RTCDevice get() const { return device_; }
    [[nodiscard]] int most_threads() const { return most_threads_; }
    /// The first error Embree reported since the last call, cleared; empty for none.
    [[nodiscard]] std::string take_error();

private:
    RTCDevice device_ = nullptr;
    int most_threads_ = 1;
    std::string error_;
};

/// One rtcBuildBVH in `device`, run inside an arena of `threads` threads (at most the device's);
/// given the triangles, at HIGH quality with spatial splits (room for twice as many
/// references). Times the build call alone. InternalError when Embree fails or breaks its
/// promises (a node of other than 2 children, a leaf of other than 1 primitive).
EmbreeResult embree_build(EmbreeDevice& device, const std::vector<Box>& boxes, RTCBuildQuality quality, int threads,
                          const std::vector<agglo::Triangle>* split_triangles = nullptr);

} // namespace agglo::peers
