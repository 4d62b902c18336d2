#pragma once
// Triangle scenes for the BVH metrics: built-in generators and their element boxes.

#include <agglo/core/box.hpp>
#include <agglo/core/triangle.hpp>

#include <glm/vec3.hpp>

#include <cstdint>
#include <span>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace agglo {

/// Where a scene's author meant it to be seen from: an eye position inside it and the
/// direction that is up there (Quake III levels: the first player start, z up).
struct Viewpoint {
    glm::vec3 eye{0, 0, 0};
    glm::vec3 up{0, 1, 0};
};

/// A named triangle soup, with the viewpoint its file names, if any. Plain data.
struct Scene {
    std::string name;
    std::vector<Triangle> triangles;
    std::optional<Viewpoint> viewpoint{};
};

/// Bounding box of each triangle: the elements the BVH builders cluster.
[[nodiscard]] std::vector<Box> triangle_boxes(std::span<const Triangle> triangles);

/// The embedded default scene: a closed room with several objects (boxes, spheres, a staircase
/// and a tessellated floor), tens of thousands of triangles, generated in code, deterministic.
[[nodiscard]] Scene default_scene();

/// `count` random small triangles in the unit cube; the same (count, seed) gives the same
/// triangles on every platform (own generator, no std:: distributions).
[[nodiscard]] Scene random_triangles(std::size_t count, std::uint64_t seed = 1);

/// `count` unit right triangles on an integer grid: every d value repeats, a tie stress test.
[[nodiscard]] Scene grid_triangles(std::size_t count);

/// Parses a generator spec: "default", "random:N[:SEED]", "grid:N". Throws InputError naming
/// the bad part of the spec. The apps call agglo::load_scene (agglo/io/scene_file.hpp, library
/// agglo::scene_files), which adds scene files and subdivide:K:SCENE and falls back to this.
[[nodiscard]] Scene make_scene(std::string_view spec);

} // namespace agglo
