#pragma once
// A scene: the triangles a BVH is built over, and where it is meant to be seen from.

#include <agglo/core/box.hpp>
#include <agglo/core/triangle.hpp>

#include <glm/vec3.hpp>

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace agglo {

/// Largest number of triangles a generated, loaded or subdivided scene may have: about 3.6 GB
/// of vertices. Larger requests are typing mistakes or corrupt files far more often than intent.
inline constexpr std::size_t max_scene_triangles = 100'000'000;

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

} // namespace agglo
