#pragma once
// Scenes generated in code: the embedded default room, random and integer-grid triangles.

#include <agglo/scene/scene.hpp>

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace agglo {

/// The embedded default scene: a closed room with several objects (boxes, spheres, a staircase
/// and a tessellated floor), tens of thousands of triangles, generated in code, deterministic.
[[nodiscard]] Scene default_scene();

/// `count` random small triangles in the unit cube; the same (count, seed) gives the same
/// triangles on every platform (SplitMix64, no std:: distributions).
[[nodiscard]] Scene random_triangles(std::size_t count, std::uint64_t seed = 1);

/// `count` unit right triangles on an integer grid: every d value repeats, a tie stress test.
[[nodiscard]] Scene grid_triangles(std::size_t count);

/// Parses a generator spec: "default", "random:N[:SEED]", "grid:N". Throws InputError naming
/// the bad part of the spec. load_scene (scene_files/spec.hpp) takes these and every other SCENE.
[[nodiscard]] Scene make_scene(std::string_view spec);

} // namespace agglo
