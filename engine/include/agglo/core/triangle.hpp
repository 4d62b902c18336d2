#pragma once
// Triangles: what scenes hold and the ray caster intersects.

#include <agglo/core/box.hpp>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

namespace agglo {

/// A triangle by its three vertices. Plain data.
struct Triangle {
    glm::vec3 a, b, c;
};

/// The smallest box holding the triangle; exact (min and max only).
[[nodiscard]] inline Box bounds(const Triangle& t) {
    return {glm::min(glm::min(t.a, t.b), t.c), glm::max(glm::max(t.a, t.b), t.c)};
}

} // namespace agglo
