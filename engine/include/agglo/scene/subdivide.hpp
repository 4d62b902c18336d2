#pragma once
// Subdivision of a scene's triangles: million-triangle scaling runs on real geometry.

#include <agglo/scene/scene.hpp>

namespace agglo {

/// Splits each triangle into 4 at its edge midpoints, `levels` times: N * 4^levels triangles on
/// the same surfaces. A midpoint is (p + q) * 0.5f, the same for both triangles of a shared
/// edge, so no cracks appear. Throws InputError for a negative level count or a result beyond
/// max_scene_triangles. O(result size).
[[nodiscard]] Scene subdivide(const Scene& scene, int levels);

} // namespace agglo
