#include <agglo/render/render.hpp>

#include "shading.hpp"

#include <agglo/core/error.hpp>
#include <agglo/core/hash.hpp>
#include <agglo/core/random.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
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

    const detail::TileGrid tiles{settings.width, settings.height, settings.tile_size};
    std::vector<TraversalCounters> eye_counters(tiles.count), shadow_counters(tiles.count);
    tiles.for_each_pixel(settings.progress, [&](std::size_t t, int x, int y, std::size_t pixel) {
        glm::vec3 sum(0);
        for (int s = 0; s < settings.samples_per_pixel; ++s) {
            const Ray ray = view.eye_ray(x, y, s);
            const RayHit hit = bvh.closest_hit(ray, eye_counters[t]);
            if (s == 0) result.primary_hits[pixel] = hit;
            sum += shade(bvh, ray, hit, settings.light, offset, shadow_counters[t]);
        }
        const glm::vec3 colour = sum / float(settings.samples_per_pixel);
        for (int c = 0; c < 3; ++c) result.rgb[pixel * 3 + std::size_t(c)] = detail::to_byte(colour[c]);
    });
    for (std::size_t t = 0; t < tiles.count; ++t) {
        result.eye += eye_counters[t];
        result.shadow += shadow_counters[t];
    }
    return result;
}

std::uint64_t image_hash(const RenderResult& image) { return Fnv1a64().add_bytes(image.rgb).value(); }

} // namespace agglo
