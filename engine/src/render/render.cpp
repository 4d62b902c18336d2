#include <agglo/render/render.hpp>

#include "shading.hpp"

#include <agglo/core/error.hpp>
#include <agglo/core/hash.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/core/random.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <string>

namespace agglo {

namespace {

/// Radiance of one eye ray: Lambert-shaded albedo with the light's visibility from a shadow ray.
glm::vec3 shade(const RayBvh& bvh, const Ray& eye_ray, const RayHit& hit, const glm::vec3& light, float offset,
                TraversalCounters& shadow) {
    if (!hit.found()) return detail::background;
    detail::SurfacePoint surface;
    if (!detail::surface_at(bvh, eye_ray, hit, surface)) return {0, 0, 0};
    const glm::vec3 to_light = light - surface.point;
    const float distance = glm::length(to_light);
    float lambert = distance > 0 ? glm::dot(surface.normal, to_light) / distance : 0.0f;
    if (lambert > 0) {
        // Start off the surface along the normal so the shadow ray cannot hit its own triangle.
        Ray shadow_ray{surface.point + offset * surface.normal, {}, 0.0f, 1.0f};
        shadow_ray.direction = light - shadow_ray.origin;
        if (bvh.any_hit(shadow_ray, shadow)) lambert = 0;
    }
    return surface.albedo * (0.12f + 0.88f * std::max(lambert, 0.0f));
}

} // namespace

RenderResult render(const RayBvh& bvh, const RenderSettings& settings) {
    detail::check_image("render", settings.width, settings.height, settings.samples_per_pixel, settings.tile_size);

    RenderResult result;
    result.width = settings.width;
    result.height = settings.height;
    const std::size_t pixels = std::size_t(settings.width) * std::size_t(settings.height);
    result.rgb.resize(pixels * 3);
    result.primary_hits.resize(pixels);
    const detail::ViewFrame view(settings.camera, settings.width, settings.height);
    const float offset = detail::shadow_offset(bvh);

    const int tile = settings.tile_size;
    const std::size_t tiles_x = std::size_t((settings.width + tile - 1) / tile);
    const std::size_t tiles_y = std::size_t((settings.height + tile - 1) / tile);
    const std::size_t tile_count = tiles_x * tiles_y;
    std::vector<TraversalCounters> eye_counters(tile_count), shadow_counters(tile_count);
    std::atomic<std::size_t> tiles_done{0};
    std::mutex progress_mutex;

    parallel::for_chunks(0, tile_count, {1, 0}, [&](std::size_t first, std::size_t last) {
        for (std::size_t t = first; t < last; ++t) {
            const int x0 = int(t % tiles_x) * tile, y0 = int(t / tiles_x) * tile;
            const int x1 = std::min(settings.width, x0 + tile), y1 = std::min(settings.height, y0 + tile);
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    const std::size_t pixel = std::size_t(y) * std::size_t(settings.width) + std::size_t(x);
                    glm::vec3 sum(0);
                    for (int s = 0; s < settings.samples_per_pixel; ++s) {
                        const Ray ray = view.eye_ray(x, y, s);
                        const RayHit hit = bvh.closest_hit(ray, eye_counters[t]);
                        if (s == 0) result.primary_hits[pixel] = hit;
                        sum += shade(bvh, ray, hit, settings.light, offset, shadow_counters[t]);
                    }
                    const glm::vec3 colour = sum / float(settings.samples_per_pixel);
                    for (int c = 0; c < 3; ++c) result.rgb[pixel * 3 + std::size_t(c)] = detail::to_byte(colour[c]);
                }
            const std::size_t done = ++tiles_done;
            if (settings.progress) {
                const std::lock_guard lock(progress_mutex);
                settings.progress(done, tile_count);
            }
        }
    });
    for (std::size_t t = 0; t < tile_count; ++t) {
        result.eye += eye_counters[t];
        result.shadow += shadow_counters[t];
    }
    return result;
}

std::uint64_t image_hash(const RenderResult& image) { return Fnv1a64().add_bytes(image.rgb).value(); }

} // namespace agglo
