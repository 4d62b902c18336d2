#pragma once
// Internal to the renderers (render.cpp, lightcuts.cpp): eye rays, the surface a ray hits and
// the image encoding, so that both draw the same pixels from the same scene.

#include <agglo/core/error.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/core/random.hpp>
#include <agglo/core/triangle.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/ray.hpp>
#include <agglo/render/ray_bvh.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

namespace agglo::detail {

/// Throws InputError, naming the renderer `what`, for an image below 1 x 1 or over 2^28 pixels,
/// or a sample count or tile size below 1.
inline void check_image(const char* what, int width, int height, int samples_per_pixel, int tile_size) {
    const std::string name(what);
    if (width < 1 || height < 1)
        throw InputError(name + ": image size " + std::to_string(width) + " x " + std::to_string(height) +
                         " must be at least 1 x 1");
    if (std::uint64_t(width) * std::uint64_t(height) > (std::uint64_t(1) << 28))
        throw InputError(name + ": image size " + std::to_string(width) + " x " + std::to_string(height) +
                         " is over 2^28 pixels");
    if (samples_per_pixel < 1)
        throw InputError(name + ": samples per pixel " + std::to_string(samples_per_pixel) + " must be at least 1");
    if (tile_size < 1) throw InputError(name + ": tile size must be at least 1");
}

/// The camera as ray generator: forward, right and up vectors scaled by the field of view.
struct ViewFrame {
    glm::vec3 eye, forward, right, up;
    int width, height;

    ViewFrame(const Camera& camera, int image_width, int image_height)
            : eye(camera.eye), width(image_width), height(image_height) {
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

    /// Eye ray `sample` of pixel (x, y): jittered inside the pixel by a hash of (pixel, sample).
    [[nodiscard]] Ray eye_ray(int x, int y, int sample) const {
        const std::size_t pixel = std::size_t(y) * std::size_t(width) + std::size_t(x);
        const std::uint64_t bits = SplitMix64::mix(SplitMix64::increment * (pixel + 1) + std::uint64_t(sample));
        const float jx = SplitMix64::unit_float(bits), jy = SplitMix64::unit_float(bits << 24);
        return {eye, direction((float(x) + jx) / float(width), (float(y) + jy) / float(height))};
    }
};

/// An orthonormal frame whose z is the unit `axis`: x = normalize(axis x helper), y = z x x,
/// the helper the coordinate axis least parallel to it (x unless |axis.x| >= 0.9, then y).
struct Frame {
    glm::vec3 x, y, z;

    explicit Frame(const glm::vec3& axis) : z(axis) {
        const glm::vec3 helper = std::abs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        x = glm::normalize(glm::cross(axis, helper));
        y = glm::cross(axis, x);
    }
};

/// Where an eye ray met a surface: the point, the unit normal turned towards the viewer
/// (surfaces are two-sided) and the diffuse albedo.
struct SurfacePoint {
    glm::vec3 point{0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};
    glm::vec3 albedo{0.0f};
};

/// The surface `hit` of `ray` found, or false for a degenerate triangle. The albedo is tinted
/// by the normal's orientation, so walls facing different ways are told apart.
inline bool surface_at(const RayBvh& bvh, const Ray& ray, const RayHit& hit, SurfacePoint& surface) {
    const Triangle& tri = bvh.triangles()[hit.triangle];
    glm::vec3 normal = glm::cross(tri.b - tri.a, tri.c - tri.a);
    const float length = glm::length(normal);
    if (!(length > 0)) return false;
    normal /= length;
    if (glm::dot(normal, ray.direction) > 0) normal = -normal;
    surface.normal = normal;
    surface.albedo = 0.45f + 0.4f * glm::abs(normal);
    surface.point = ray.origin + hit.t * ray.direction;
    return true;
}

/// How far shadow rays start off a surface, along its normal, so that they cannot hit their
/// own triangle: 10^-4 of the scene's largest extent.
inline float shadow_offset(const RayBvh& bvh) {
    const glm::vec3 extent = bvh.bounds().upper - bvh.bounds().lower;
    return 1e-4f * std::max({extent.x, extent.y, extent.z, 1e-3f});
}

/// The background of eye rays that hit nothing.
inline constexpr glm::vec3 background{0.08f, 0.09f, 0.13f};

/// Linear [0, 1] to an 8-bit value, gamma 2.
inline std::uint8_t to_byte(float linear) {
    const float encoded = std::sqrt(std::clamp(linear, 0.0f, 1.0f));
    return static_cast<std::uint8_t>(encoded * 255.0f + 0.5f);
}

/// The square tiles of `tile` pixels a side of a width x height image, numbered row by row: the
/// unit of the renderers' parallel work, whose counters are summed in tile order.
struct TileGrid {
    int width, height, tile;
    std::size_t across = std::size_t((width + tile - 1) / tile);
    std::size_t count = across * std::size_t((height + tile - 1) / tile);

    /// pixel(t, x, y, index) for every pixel of every tile t, the tiles in parallel in the
    /// caller's arena; progress(tiles done, count) after each tile, one call at a time.
    template <class Pixel>
    void for_each_pixel(const std::function<void(std::size_t, std::size_t)>& progress, Pixel&& pixel) const {
        std::atomic<std::size_t> tiles_done{0};
        std::mutex progress_mutex;
        parallel::for_chunks(0, count, {1, 0}, [&](std::size_t first, std::size_t last) {
            for (std::size_t t = first; t < last; ++t) {
                const int x0 = int(t % across) * tile, y0 = int(t / across) * tile;
                const int x1 = std::min(width, x0 + tile), y1 = std::min(height, y0 + tile);
                for (int y = y0; y < y1; ++y)
                    for (int x = x0; x < x1; ++x) pixel(t, x, y, std::size_t(y) * std::size_t(width) + std::size_t(x));
                const std::size_t done = ++tiles_done;
                if (progress) {
                    const std::lock_guard lock(progress_mutex);
                    progress(done, count);
                }
            }
        });
    }
};

} // namespace agglo::detail
