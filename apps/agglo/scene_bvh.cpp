#include "scene_bvh.hpp"

#include "recipe_options.hpp"

#include <agglo/scene_files/spec.hpp>

namespace agglo::app {

SceneBvh build_scene_bvh(std::string_view spec, const BvhRecipe& recipe, ThreadArena& arena,
                         const BvhRunOptions& options) {
    SceneBvh result;
    result.scene = load_scene(spec);
    result.boxes = triangle_boxes(result.scene.triangles);
    validate(recipe, result.boxes.size(), recipe_option);
    result.init_seconds = arena.start();
    result.bvh = arena.run([&] { return build_bvh(recipe, result.boxes, options, recipe_option); });
    return result;
}

} // namespace agglo::app
