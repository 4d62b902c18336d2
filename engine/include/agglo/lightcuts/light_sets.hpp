#pragma once
// The light sets Lightcuts renders with: an area light's samples, virtual point lights from
// instant radiosity, and omni lights.

#include <agglo/core/box.hpp>
#include <agglo/core/light.hpp>
#include <agglo/render/ray_bvh.hpp>

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace agglo {

/// A one-sided rectangular area light: corner + s edge_u + t edge_v for s, t in [0, 1],
/// emitting `power` (radiant flux per channel) to the side of cross(edge_u, edge_v).
struct AreaLight {
    glm::vec3 corner{0.0f};
    glm::vec3 edge_u{1.0f, 0.0f, 0.0f};
    glm::vec3 edge_v{0.0f, 1.0f, 0.0f};
    glm::vec3 power{1.0f};
};

/// A square area light of side `side` centred on `centre`, emitting to the side of `normal`
/// (any non-zero length). Throws InputError for a zero or non-finite normal or side.
[[nodiscard]] AreaLight square_area_light(const glm::vec3& centre, const glm::vec3& normal, float side,
                                          const glm::vec3& power);

/// A square area light of side 1/8 of the scene's diagonal centred on `centre`, facing the
/// centre of `bounds` (the default light of a scene: put `centre` where default_view's point
/// light is), with a flux of 1 per channel per squared unit of the diagonal.
[[nodiscard]] AreaLight area_light_facing(const Box& bounds, const glm::vec3& centre);

/// The area lights as `count` oriented point lights (Walter et al. 2005 sample area lights so):
/// each light gets a share of `count` in proportion to its power (the sum of its channels; at
/// least one sample each), one per cell of a near-square stratified grid, jittered by the seed,
/// each a cosine emitter along the light's normal with its share of that light's flux
/// (intensity = flux / (pi samples)). Throws InputError naming the light for a zero-area light
/// or a power that is negative, non-finite or zero, and for 0 < count < lights.size().
[[nodiscard]] std::vector<OrientedLight<3>> area_light_samples(std::span<const AreaLight> lights, std::size_t count,
                                                               std::uint64_t seed = 1);
[[nodiscard]] inline std::vector<OrientedLight<3>> area_light_samples(const AreaLight& light, std::size_t count,
                                                                      std::uint64_t seed = 1) {
    return area_light_samples(std::span(&light, 1), count, seed);
}

/// Instant radiosity (Keller, SIGGRAPH 1997): light paths leave uniform points of an area light
/// (picked with probability proportional to its power) in cosine-distributed directions and are
/// traced through `bvh`; each diffuse hit (render()'s albedo) deposits a virtual point light:
/// an oriented light along the surface normal on the side the path came from, just off the
/// surface, with intensity flux x albedo / pi. Paths go on with the albedo's mean as survival
/// probability (Russian roulette), up to `max_bounces` hits, until `count` VPLs are placed; the
/// flux is the lights' power over the number of paths started. Deterministic (one seeded stream
/// per path); sequential, O(count x query cost). Throws InputError as area_light_samples does.
[[nodiscard]] std::vector<OrientedLight<3>> instant_radiosity(const RayBvh& bvh, std::span<const AreaLight> lights,
                                                              std::size_t count, std::uint64_t seed = 1,
                                                              int max_bounces = 3);
[[nodiscard]] inline std::vector<OrientedLight<3>> instant_radiosity(const RayBvh& bvh, const AreaLight& light,
                                                                     std::size_t count, std::uint64_t seed = 1,
                                                                     int max_bounces = 3) {
    return instant_radiosity(bvh, std::span(&light, 1), count, seed, max_bounces);
}

/// `count` omni lights uniform in `bounds`, intensities uniform in [0.5, 1] per channel times
/// `intensity_scale`. Seeded, deterministic.
[[nodiscard]] std::vector<OmniLight<3>> random_omni_lights(const Box& bounds, std::size_t count,
                                                           float intensity_scale = 1.0f, std::uint64_t seed = 1);

/// The same lights with one channel, the mean of the three: a monochrome set.
template <template <std::size_t> class Light>
[[nodiscard]] std::vector<Light<1>> monochrome(const std::vector<Light<3>>& lights) {
    std::vector<Light<1>> out(lights.size());
    for (std::size_t i = 0; i < lights.size(); ++i) {
        out[i].position = lights[i].position;
        if constexpr (requires { out[i].direction; }) out[i].direction = lights[i].direction;
        out[i].intensity[0] = (lights[i].intensity[0] + lights[i].intensity[1] + lights[i].intensity[2]) / 3.0f;
    }
    return out;
}

} // namespace agglo
