#pragma once
// Lightcuts: rendering with many point lights by cutting a light tree, and the reference that
// sums every light.

#include <agglo/core/light.hpp>
#include <agglo/lightcuts/light_tree.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/ray.hpp>
#include <agglo/render/ray_bvh.hpp>

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

namespace agglo {

/// What render_lightcuts draws and how.
struct LightcutsSettings {
    int width = 320;            ///< image width in pixels
    int height = 240;           ///< image height in pixels
    int samples_per_pixel = 1;  ///< eye rays per pixel (anti-aliasing), each with its own cut
    Camera camera{};            ///< the view
    float error_ratio = 0.02f;  ///< refine until every cut node's error bound is below this share of the estimate
    std::size_t max_cut = 1000; ///< most nodes in one cut, whatever the bounds say
    float min_distance = 0;     ///< light distances are clamped to at least this (the VPL singularity); 0: none
    float exposure = 0;         ///< radiance scale before the 8-bit encoding; 0: the 99th percentile pixel maps to 1
    int tile_size = 16;         ///< pixels per side of the square tiles that are the parallel tasks
    /// Called after each finished tile with (tiles done, tiles in all), one call at a time; empty to skip.
    std::function<void(std::size_t, std::size_t)> progress;
};

/// A Lightcuts image, its linear radiance and the work it took.
struct LightcutsResult {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;     ///< width * height * 3 bytes, rows top to bottom, gamma 2
    std::vector<glm::vec3> radiance;   ///< width * height linear values (before the exposure; misses add 0)
    std::vector<float> coverage;       ///< width * height shares of eye rays that hit a surface
    float exposure = 1;                ///< the radiance scale the bytes were encoded with
    std::uint64_t eye_samples = 0;     ///< eye rays that hit a surface (each had a cut)
    std::uint64_t cut_nodes = 0;       ///< nodes of every cut, added up
    std::uint64_t cuts_at_maximum = 0; ///< cuts stopped by max_cut rather than by the bounds
    TraversalCounters eye;             ///< over all eye rays
    TraversalCounters shadow;          ///< over all shadow rays (one per cut node that can light the point)

    [[nodiscard]] double average_cut_size() const {
        return eye_samples == 0 ? 0.0 : double(cut_nodes) / double(eye_samples);
    }
};

/// Renders with Lightcuts (Walter, Fernandez, Arbree, Bala, Donikian, Greenberg, SIGGRAPH 2005):
/// each eye ray's hit is lit by a cut through `tree`, starting at the root and refining the
/// node with the largest error bound until every bound is below error_ratio of the estimate's
/// luminance, or the cut holds max_cut nodes. A node's estimate is its representative light's
/// contribution (with one shadow ray through `bvh`) scaled to the node's intensity; its bound
/// is the diffuse material and cosine bound over the node's box (Sec. 4.1: the box rotated into
/// the normal's frame), the geometric bound 1 / (closest distance to the box)^2, for oriented
/// lights the cone bound on the emission cosine, and visibility 1. A child that shares its
/// parent's representative reuses its shadow ray. Lights of one channel light in grey.
/// Diffuse surfaces only (the albedo of render()). Tiles run as tasks in the caller's oneTBB
/// arena; every pixel is a pure function of its inputs, so the image and the counts are the
/// same for any thread count. O(pixels x samples x cut size x shadow ray cost). Throws
/// InputError for settings out of range.
template <class Light>
[[nodiscard]] LightcutsResult render_lightcuts(const RayBvh& bvh, const LightTree<Light>& tree,
                                               const LightcutsSettings& settings);

/// The exact image render_lightcuts estimates, at the given pixels (indices y * width + x):
/// the same eye rays, each hit lit by every light with its own shadow ray. O(pixels x samples
/// x lights x shadow ray cost); parallel over pixels in the caller's arena, deterministic.
template <class Light>
[[nodiscard]] std::vector<glm::vec3> reference_radiance(const RayBvh& bvh, std::span<const Light> lights,
                                                        const LightcutsSettings& settings,
                                                        std::span<const std::uint32_t> pixels);

/// 8-bit RGB (gamma 2) of linear radiance scaled by `exposure`, with render()'s background
/// blended in where eye rays missed (1 - coverage): how render_lightcuts encodes its image, for
/// a reference image to match it.
[[nodiscard]] std::vector<std::uint8_t> encode_radiance(std::span<const glm::vec3> radiance,
                                                        std::span<const float> coverage, float exposure);

/// `count` distinct pixel indices of a width x height image, spread evenly in a seeded
/// shuffle (the pixels where reference_radiance measures the error). O(count).
[[nodiscard]] std::vector<std::uint32_t> sample_pixels(int width, int height, std::size_t count,
                                                       std::uint64_t seed = 1);

/// Relative error of an estimate against the reference, in luminance ((r + g + b) / 3):
/// |estimate - reference| / reference for each pixel where either is above 0 (pixels that no
/// light reaches are left out); a pixel whose reference is 0 but whose estimate is not counts 1.
[[nodiscard]] std::vector<double> relative_errors(std::span<const glm::vec3> estimate,
                                                  std::span<const glm::vec3> reference);

} // namespace agglo
