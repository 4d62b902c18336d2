#include <agglo/render/light_sets.hpp>

#include "shading.hpp"

#include <agglo/core/error.hpp>
#include <agglo/core/random.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace agglo {

namespace {

constexpr float pi = float(std::numbers::pi);

glm::vec3 light_normal(const AreaLight& light) {
    const glm::vec3 n = glm::cross(light.edge_u, light.edge_v);
    const float length = glm::length(n);
    if (!(length > 0) || !std::isfinite(length)) throw InputError("area light: its edges span no area");
    return n / length;
}

/// A direction about unit `normal` with density cos / pi (Malley's method).
glm::vec3 cosine_direction(const glm::vec3& normal, SplitMix64& rng) {
    const float u1 = rng.uniform_float(), u2 = rng.uniform_float();
    const float r = std::sqrt(u1), phi = 2.0f * pi * u2;
    const detail::Frame frame(normal);
    return r * std::cos(phi) * frame.x + r * std::sin(phi) * frame.y + std::sqrt(std::max(0.0f, 1.0f - u1)) * normal;
}

} // namespace

AreaLight area_light_facing(const Box& bounds, const glm::vec3& centre) {
    const glm::vec3 diagonal = bounds.upper - bounds.lower;
    const float size = glm::length(diagonal);
    if (!(size > 0)) throw InputError("area light: the scene bounds are a point");
    glm::vec3 facing = 0.5f * (bounds.lower + bounds.upper) - centre;
    if (!(glm::length(facing) > 0)) facing = glm::vec3(0, -1, 0);
    facing = glm::normalize(facing);
    const glm::vec3 helper = std::abs(facing.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    // cross(u, v) = facing: u and v span the square.
    const glm::vec3 v = glm::normalize(glm::cross(facing, helper)), u = glm::cross(v, facing);
    const float side = size / 8.0f;
    AreaLight light;
    light.edge_u = side * u;
    light.edge_v = side * v;
    light.corner = centre - 0.5f * light.edge_u - 0.5f * light.edge_v;
    light.power = glm::vec3(size * size);
    return light;
}

std::vector<OrientedLight<3>> area_light_samples(const AreaLight& light, std::size_t count, std::uint64_t seed) {
    const glm::vec3 normal = light_normal(light);
    std::vector<OrientedLight<3>> out(count);
    if (count == 0) return out;
    const std::size_t columns = std::max<std::size_t>(1, std::size_t(std::sqrt(double(count))));
    const std::size_t rows = (count + columns - 1) / columns;
    const glm::vec3 intensity = light.power / (pi * float(count));
    SplitMix64 rng(seed);
    for (std::size_t i = 0; i < count; ++i) {
        const float s = (float(i % columns) + rng.uniform_float()) / float(columns);
        const float t = (float(i / columns) + rng.uniform_float()) / float(rows);
        out[i].position = light.corner + s * light.edge_u + t * light.edge_v;
        out[i].direction = normal;
        out[i].intensity = {intensity.x, intensity.y, intensity.z};
    }
    return out;
}

std::vector<OrientedLight<3>> instant_radiosity(const RayBvh& bvh, const AreaLight& light, std::size_t count,
                                                std::uint64_t seed, int max_bounces) {
    const glm::vec3 normal = light_normal(light);
    const float offset = detail::shadow_offset(bvh);
    std::vector<OrientedLight<3>> out;
    out.reserve(count);
    std::uint64_t paths = 0;
    TraversalCounters unused;
    // A scene that catches no path (every ray escapes) must not loop forever: after 64 misses
    // per VPL asked for, give up.
    const std::uint64_t max_paths = 64 * std::uint64_t(std::max<std::size_t>(count, 1));
    while (out.size() < count && paths < max_paths) {
        SplitMix64 rng(SplitMix64::mix(seed + SplitMix64::increment * ++paths));
        const float s = rng.uniform_float(), t = rng.uniform_float();
        Ray ray{light.corner + s * light.edge_u + t * light.edge_v + offset * normal, cosine_direction(normal, rng)};
        glm::vec3 flux = light.power; // divided by the path count at the end
        for (int bounce = 0; bounce < max_bounces && out.size() < count; ++bounce) {
            const RayHit hit = bvh.closest_hit(ray, unused);
            detail::SurfacePoint surface;
            if (!hit.found() || !detail::surface_at(bvh, ray, hit, surface)) break;
            OrientedLight<3> vpl;
            vpl.position = surface.point + offset * surface.normal;
            vpl.direction = surface.normal;
            const glm::vec3 reflected = flux * surface.albedo;
            vpl.intensity = {reflected.x / pi, reflected.y / pi, reflected.z / pi};
            out.push_back(vpl);
            const float survive = (surface.albedo.x + surface.albedo.y + surface.albedo.z) / 3.0f;
            if (rng.uniform_float() >= survive) break;
            flux = reflected / survive;
            ray = Ray{vpl.position, cosine_direction(surface.normal, rng)};
        }
    }
    if (paths == 0) return out;
    const float share = 1.0f / float(paths);
    for (OrientedLight<3>& vpl : out)
        for (float& c : vpl.intensity) c *= share;
    return out;
}

std::vector<OmniLight<3>> random_omni_lights(const Box& bounds, std::size_t count, float intensity_scale,
                                             std::uint64_t seed) {
    std::vector<OmniLight<3>> out(count);
    SplitMix64 rng(seed);
    for (OmniLight<3>& light : out) {
        for (int k = 0; k < 3; ++k)
            light.position[k] = bounds.lower[k] + rng.uniform_float() * (bounds.upper[k] - bounds.lower[k]);
        for (float& c : light.intensity) c = intensity_scale * (0.5f + 0.5f * rng.uniform_float());
    }
    return out;
}

} // namespace agglo
