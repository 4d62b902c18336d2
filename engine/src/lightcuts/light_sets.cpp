#include <agglo/lightcuts/light_sets.hpp>

#include "../render/shading.hpp"

#include <agglo/core/error.hpp>
#include <agglo/core/random.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>
#include <utility>

namespace agglo {

namespace {

constexpr float pi = float(std::numbers::pi);

std::string light_name(std::size_t index) { return "area light " + std::to_string(index); }

glm::vec3 light_normal(const AreaLight& light, std::size_t index) {
    const glm::vec3 n = glm::cross(light.edge_u, light.edge_v);
    const float length = glm::length(n);
    if (!(length > 0) || !std::isfinite(length)) throw InputError(light_name(index) + ": its edges span no area");
    return n / length;
}

/// The lights' powers (the sum of the channels), checked: the weights of the light choice.
std::vector<double> light_weights(std::span<const AreaLight> lights) {
    if (lights.empty()) throw InputError("area lights: none given");
    std::vector<double> weights;
    for (std::size_t k = 0; k < lights.size(); ++k) {
        const glm::vec3 p = lights[k].power;
        const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
        if (!finite || p.x < 0 || p.y < 0 || p.z < 0 || !(p.x + p.y + p.z > 0))
            throw InputError(light_name(k) + ": power (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " +
                             std::to_string(p.z) + ") must be finite, not negative and not all zero");
        (void)light_normal(lights[k], k);
        weights.push_back(double(p.x) + double(p.y) + double(p.z));
    }
    return weights;
}

/// `count` samples over the lights: one each, the rest in proportion to the weights (largest
/// remainder, ties to the lower index).
std::vector<std::size_t> sample_counts(const std::vector<double>& weights, std::size_t count) {
    const std::size_t n = weights.size();
    if (count < n)
        throw InputError("area lights: " + std::to_string(count) + " samples cannot cover " + std::to_string(n) +
                         " lights (at least one each)");
    const double total = std::accumulate(weights.begin(), weights.end(), 0.0);
    std::vector<std::size_t> counts(n, 1);
    std::vector<std::pair<double, std::size_t>> remainders;
    std::size_t given = n;
    for (std::size_t k = 0; k < n; ++k) {
        const double quota = double(count - n) * weights[k] / total;
        const auto whole = std::size_t(quota);
        counts[k] += whole;
        given += whole;
        remainders.emplace_back(-(quota - double(whole)), k);
    }
    std::sort(remainders.begin(), remainders.end());
    for (std::size_t i = 0; given < count; ++i, ++given) ++counts[remainders[i % n].second];
    return counts;
}

/// A direction about unit `normal` with density cos / pi (Malley's method).
glm::vec3 cosine_direction(const glm::vec3& normal, SplitMix64& rng) {
    const float u1 = rng.uniform_float(), u2 = rng.uniform_float();
    const float r = std::sqrt(u1), phi = 2.0f * pi * u2;
    const detail::Frame frame(normal);
    return r * std::cos(phi) * frame.x + r * std::sin(phi) * frame.y + std::sqrt(std::max(0.0f, 1.0f - u1)) * normal;
}

} // namespace

AreaLight square_area_light(const glm::vec3& centre, const glm::vec3& normal, float side, const glm::vec3& power) {
    const float length = glm::length(normal);
    if (!(length > 0) || !std::isfinite(length)) throw InputError("area light: its normal is zero or not finite");
    if (!(side > 0) || !std::isfinite(side)) throw InputError("area light: its side must be positive and finite");
    const glm::vec3 facing = normal / length;
    const glm::vec3 helper = std::abs(facing.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    // cross(u, v) = facing: u and v span the square.
    const glm::vec3 v = glm::normalize(glm::cross(facing, helper)), u = glm::cross(v, facing);
    AreaLight light;
    light.edge_u = side * u;
    light.edge_v = side * v;
    light.corner = centre - 0.5f * light.edge_u - 0.5f * light.edge_v;
    light.power = power;
    return light;
}

AreaLight area_light_facing(const Box& bounds, const glm::vec3& centre) {
    const glm::vec3 diagonal = bounds.upper - bounds.lower;
    const float size = glm::length(diagonal);
    if (!(size > 0)) throw InputError("area light: the scene bounds are a point");
    glm::vec3 facing = 0.5f * (bounds.lower + bounds.upper) - centre;
    if (!(glm::length(facing) > 0)) facing = glm::vec3(0, -1, 0);
    return square_area_light(centre, glm::normalize(facing), size / 8.0f, glm::vec3(size * size));
}

std::vector<OrientedLight<3>> area_light_samples(std::span<const AreaLight> lights, std::size_t count,
                                                 std::uint64_t seed) {
    const std::vector<double> weights = light_weights(lights);
    std::vector<OrientedLight<3>> out;
    if (count == 0) return out;
    out.reserve(count);
    SplitMix64 rng(seed);
    const std::vector<std::size_t> counts = sample_counts(weights, count);
    for (std::size_t k = 0; k < lights.size(); ++k) {
        const AreaLight& light = lights[k];
        const glm::vec3 normal = light_normal(light, k);
        const std::size_t samples = counts[k];
        const std::size_t columns = std::max<std::size_t>(1, std::size_t(std::sqrt(double(samples))));
        const std::size_t rows = (samples + columns - 1) / columns;
        const glm::vec3 intensity = light.power / (pi * float(samples));
        for (std::size_t i = 0; i < samples; ++i) {
            const float s = (float(i % columns) + rng.uniform_float()) / float(columns);
            const float t = (float(i / columns) + rng.uniform_float()) / float(rows);
            OrientedLight<3>& sample = out.emplace_back();
            sample.position = light.corner + s * light.edge_u + t * light.edge_v;
            sample.direction = normal;
            sample.intensity = {intensity.x, intensity.y, intensity.z};
        }
    }
    return out;
}

std::vector<OrientedLight<3>> instant_radiosity(const RayBvh& bvh, std::span<const AreaLight> lights, std::size_t count,
                                                std::uint64_t seed, int max_bounces) {
    const std::vector<double> weights = light_weights(lights);
    std::vector<glm::vec3> normals;
    for (std::size_t k = 0; k < lights.size(); ++k) normals.push_back(light_normal(lights[k], k));
    std::vector<double> cumulative(weights.size());
    std::partial_sum(weights.begin(), weights.end(), cumulative.begin());
    const double total = cumulative.back();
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
        // One light draws nothing, so that its paths are those of a single-light call.
        std::size_t k = 0;
        if (lights.size() > 1) {
            const double u = rng.uniform() * total;
            k = std::size_t(std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin());
            k = std::min(k, lights.size() - 1);
        }
        const AreaLight& light = lights[k];
        const glm::vec3& normal = normals[k];
        const float s = rng.uniform_float(), t = rng.uniform_float();
        Ray ray{light.corner + s * light.edge_u + t * light.edge_v + offset * normal, cosine_direction(normal, rng)};
        // The power over the probability of the pick; divided by the path count at the end.
        glm::vec3 flux = lights.size() > 1 ? light.power * float(total / weights[k]) : light.power;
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
