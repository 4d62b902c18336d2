#pragma once
// What `build` and `render` both do first: load a SCENE and build one BVH over it, timed.

#include "arena.hpp"

#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/scene/scene.hpp>

#include <string_view>
#include <vector>

namespace agglo::app {

/// A scene, the boxes of its triangles and the tree one builder made over them.
struct SceneBvh {
    Scene scene;
    std::vector<Box> boxes;
    ClusterTree tree;
    double build_seconds = 0; ///< wall time of the build alone
};

/// Loads `spec` (generators, mesh files, Quake III levels), refuses an input too large for the
/// builder (check_builder_size), builds in `arena` and checks the tree (validate, heights
/// monotone: area and volume are non-decreasing and the divisive heights are box areas; a bad
/// tree is an InternalError). Adds work counters to `stats` when not null; `knobs` set PLOC's.
[[nodiscard]] SceneBvh build_scene_bvh(std::string_view spec, BuilderKind builder, BoxMetric metric, ThreadArena& arena,
                                       BuildStats* stats = nullptr, const ApproximateKnobs& knobs = {});

} // namespace agglo::app
