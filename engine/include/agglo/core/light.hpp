#pragma once
// Point lights, the elements of a light tree (Lightcuts).

#include <glm/vec3.hpp>

#include <array>
#include <cstddef>

namespace agglo {

/// An omni point light: it emits `intensity` (Channels = 1 for a monochrome set, 3 for RGB)
/// equally in every direction. No direction is stored.
template <std::size_t Channels = 3>
struct OmniLight {
    static constexpr std::size_t channels = Channels;
    glm::vec3 position{0.0f};
    std::array<float, Channels> intensity{};
};

/// An oriented point light: cosine-weighted and one-sided about `direction` (a virtual point
/// light on a diffuse surface, its normal), emitting `intensity` per channel. The direction
/// need not be unit length; it must not be zero.
template <std::size_t Channels = 3>
struct OrientedLight {
    static constexpr std::size_t channels = Channels;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, 1.0f};
    std::array<float, Channels> intensity{};
};

/// Whether a light type carries a direction (OrientedLight) or not (OmniLight).
template <class Light>
inline constexpr bool is_oriented = requires(const Light& light) {
    light.direction;
};

namespace detail {
/// What the light metric and the light tree keep of an omni light's directions: nothing.
struct NoDirections {};
} // namespace detail

} // namespace agglo
