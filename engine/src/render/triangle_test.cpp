#include <agglo/render/triangle_test.hpp>

#include "watertight.hpp"

namespace agglo {

using detail::improves;
using detail::infinity;
using detail::ShearedRay;
using detail::watertight_hit;

float intersect_triangle(const Ray& ray, const Triangle& triangle) {
    return watertight_hit(ray, ShearedRay(ray.direction), triangle);
}

RayHit closest_hit_brute_force(std::span<const Triangle> triangles, const Ray& ray) {
    const ShearedRay sheared(ray.direction);
    RayHit best;
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        const float t = watertight_hit(ray, sheared, triangles[i]);
        if (t != infinity && improves(t, std::uint32_t(i), best)) best = {std::uint32_t(i), t};
    }
    return best;
}

} // namespace agglo
