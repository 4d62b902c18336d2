#pragma once
// What `build`, `render` and `lightcuts` do first: load a SCENE and run one BVH recipe over it.

#include "arena.hpp"

#include <agglo/core/box.hpp>
#include <agglo/runtime/bvh_recipe.hpp>
#include <agglo/scene/scene.hpp>

#include <string_view>
#include <vector>

namespace agglo::app {

/// A scene, the boxes of its triangles and what the recipe made over them.
struct SceneBvh {
    Scene scene;
    std::vector<Box> boxes;
    BvhResult bvh;
    double init_seconds = 0; ///< the arena's start (ThreadArena::start), before the build's timer
};

/// Loads `spec` (generators, mesh files, Quake III levels), starts `arena` and runs `recipe` over
/// its triangle boxes there (build_bvh: the recipe is checked against the scene's size first, its errors
/// naming the command's options, and the builder's tree is checked after the build).
[[nodiscard]] SceneBvh build_scene_bvh(std::string_view spec, const BvhRecipe& recipe, ThreadArena& arena,
                                       const BvhRunOptions& options = {});

} // namespace agglo::app
