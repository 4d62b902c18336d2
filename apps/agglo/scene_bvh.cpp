#include "scene_bvh.hpp"

#include "commands.hpp"
#include "stopwatch.hpp"

#include <agglo/core/error.hpp>
#include <agglo/scene/spec.hpp>

#include <chrono>
#include <string>

namespace agglo::app {

SceneBvh build_scene_bvh(std::string_view spec, BuilderKind builder, BoxMetric metric, ThreadArena& arena,
                         BuildStats* stats, const ApproximateKnobs& knobs) {
    SceneBvh result;
    result.scene = load_scene(spec);
    result.boxes = triangle_boxes(result.scene.triangles);
    check_builder_size(builder, result.boxes.size());
    const auto start = std::chrono::steady_clock::now();
    arena.run([&] { result.tree = build_boxes(builder, metric, result.boxes, stats, knobs); });
    result.build_seconds = seconds_since(start);
    if (const Validation check = validate(result.tree, result.boxes.size(), true); !check)
        throw InternalError("the " + std::string(name_of(builder)) +
                            " builder produced an invalid tree: " + check.problem);
    return result;
}

} // namespace agglo::app
