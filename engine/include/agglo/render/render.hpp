#pragma once
// Ray casting an image through a RayBvh: eye rays, Lambert shading, shadow rays.

#include <agglo/render/camera.hpp>
#include <agglo/render/ray.hpp>
#include <agglo/render/ray_bvh.hpp>

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace agglo {

/// What render() draws and how.
struct RenderSettings {
    int width = 320;           ///< image width in pixels
    int height = 240;          ///< image height in pixels
    int samples_per_pixel = 1; ///< eye rays per pixel, each followed by one shadow ray when lit
    Camera camera{};           ///< the view
    glm::vec3 light{0, 0, 0};  ///< point light position
    int tile_size = 16;        ///< pixels per side of the square tiles that are the parallel tasks
    /// Called after each finished tile with (tiles done, tiles in all), one call at a time, from
    /// whichever thread finished it; empty to skip.
    std::function<void(std::size_t, std::size_t)> progress;
};

/// An image and the work it took.
struct RenderResult {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;    ///< width * height * 3 bytes, rows top to bottom
    std::vector<RayHit> primary_hits; ///< nearest hit of each pixel's first eye ray
    TraversalCounters eye;            ///< over all eye rays
    TraversalCounters shadow;         ///< over all shadow rays
};

/// Ray casts the scene of `bvh` (a Whitted-style ray caster with one point light): per pixel,
/// `samples_per_pixel` eye rays jittered inside the pixel by a hash of (pixel, sample), each hit
/// shaded by a Lambert term towards the light, with one shadow ray (any_hit) when the surface
/// faces it. Tiles run as tasks in the caller's oneTBB arena; every pixel is a pure function of
/// the triangles and the settings, and counters are added in tile order, so the image and the
/// counts are the same for any thread count, and the image for any BVH over the same triangles.
/// O(pixels x samples x query cost). Throws InputError for a size or sample count below 1, or a
/// width * height over 2^28.
[[nodiscard]] RenderResult render(const RayBvh& bvh, const RenderSettings& settings);

/// 64-bit FNV-1a hash of an image's bytes (to compare renders in scripts).
[[nodiscard]] std::uint64_t image_hash(const RenderResult& image);

} // namespace agglo
