#include <agglo/render/render.hpp>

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

/// The camera as ray generator: forward, right and up vectors scaled by the field of view.
struct ViewFrame {
    glm::vec3 eye, forward, right, up;

    ViewFrame(const Camera& camera, int width, int height) : eye(camera.eye) {
        forward = glm::normalize(camera.target - camera.eye);
        glm::vec3 side = glm::cross(forward, camera.up);
        if (glm::dot(side, side) < 1e-12f) side = glm::cross(forward, glm::vec3(0, 0, 1)); // looking along up
        if (glm::dot(side, side) < 1e-12f) side = glm::cross(forward, glm::vec3(0, 1, 0));
        right = glm::normalize(side);
        up = glm::cross(right, forward);
        const float half_height = std::tan(0.5f * camera.vertical_fov_degrees * 3.14159265358979f / 180.0f);
        up *= half_height;
        right *= half_height * float(width) / float(height);
    }

    /// Direction through the image point (sx, sy) in [0, 1]^2, (0, 0) the top-left corner.
    [[nodiscard]] glm::vec3 direction(float sx, float sy) const {
        return forward + (2.0f * sx - 1.0f) * right + (1.0f - 2.0f * sy) * up;
    }
};

/// Radiance of one eye ray: Lambert-shaded albedo (tinted by the normal's orientation, so
/// walls facing different ways are told apart) with the light's visibility from a shadow ray.
glm::vec3 shade(const RayBvh& bvh, const Ray& eye_ray, const RayHit& hit, const glm::vec3& light, float offset,
                TraversalCounters& shadow) {
    if (!hit.found()) return {0.08f, 0.09f, 0.13f};
    const Triangle& tri = bvh.triangles()[hit.triangle];
    glm::vec3 normal = glm::cross(tri.b - tri.a, tri.c - tri.a);
    const float length = glm::length(normal);
    if (!(length > 0)) return {0, 0, 0};
    normal /= length;
    if (glm::dot(normal, eye_ray.direction) > 0) normal = -normal; // two-sided: face the viewer
    const glm::vec3 albedo = 0.45f + 0.4f * glm::abs(normal);
    const glm::vec3 point = eye_ray.origin + hit.t * eye_ray.direction;
    const glm::vec3 to_light = light - point;
    const float distance = glm::length(to_light);
    float lambert = distance > 0 ? glm::dot(normal, to_light) / distance : 0.0f;
    if (lambert > 0) {
        // Start off the surface along the normal so the shadow ray cannot hit its own triangle.
        Ray shadow_ray{point + offset * normal, {}, 0.0f, 1.0f};
        shadow_ray.direction = light - shadow_ray.origin;
        if (bvh.any_hit(shadow_ray, shadow)) lambert = 0;
    }
    return albedo * (0.12f + 0.88f * std::max(lambert, 0.0f));
}

std::uint8_t to_byte(float linear) {
    const float encoded = std::sqrt(std::clamp(linear, 0.0f, 1.0f)); // gamma 2
    return static_cast<std::uint8_t>(encoded * 255.0f + 0.5f);
}

} // namespace

RenderResult render(const RayBvh& bvh, const RenderSettings& settings) {
    if (settings.width < 1 || settings.height < 1)
        throw InputError("render: image size " + std::to_string(settings.width) + " x " +
                         std::to_string(settings.height) + " must be at least 1 x 1");
    if (std::uint64_t(settings.width) * std::uint64_t(settings.height) > (std::uint64_t(1) << 28))
        throw InputError("render: image size " + std::to_string(settings.width) + " x " +
                         std::to_string(settings.height) + " is over 2^28 pixels");
    if (settings.samples_per_pixel < 1)
        throw InputError("render: samples per pixel " + std::to_string(settings.samples_per_pixel) +
                         " must be at least 1");
    if (settings.tile_size < 1) throw InputError("render: tile size must be at least 1");

    RenderResult result;
    result.width = settings.width;
    result.height = settings.height;
    const std::size_t pixels = std::size_t(settings.width) * std::size_t(settings.height);
    result.rgb.resize(pixels * 3);
    result.primary_hits.resize(pixels);
    const ViewFrame view(settings.camera, settings.width, settings.height);
    const glm::vec3 extent = bvh.bounds().upper - bvh.bounds().lower;
    const float offset = 1e-4f * std::max({extent.x, extent.y, extent.z, 1e-3f});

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
                        const std::uint64_t bits =
                            SplitMix64::mix(SplitMix64::increment * (pixel + 1) + std::uint64_t(s));
                        const float jx = SplitMix64::unit_float(bits), jy = SplitMix64::unit_float(bits << 24);
                        const Ray ray{view.eye, view.direction((float(x) + jx) / float(settings.width),
                                                               (float(y) + jy) / float(settings.height))};
                        const RayHit hit = bvh.closest_hit(ray, eye_counters[t]);
                        if (s == 0) result.primary_hits[pixel] = hit;
                        sum += shade(bvh, ray, hit, settings.light, offset, shadow_counters[t]);
                    }
                    const glm::vec3 colour = sum / float(settings.samples_per_pixel);
                    for (int c = 0; c < 3; ++c) result.rgb[pixel * 3 + std::size_t(c)] = to_byte(colour[c]);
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
