#pragma once
// The watertight ray-triangle test, and brute force over a triangle list (the BVH's oracle).

#include <agglo/core/triangle.hpp>
#include <agglo/render/ray.hpp>

#include <span>

namespace agglo {

/// The watertight ray-triangle test of Woop, Benthin and Wald, "Watertight ray/triangle
/// intersection" (JCGT 2013): the triangle is sheared into the ray's space and the three 2D
/// edge functions are evaluated edge by edge in single precision (recomputed in double when one
/// is exactly zero). A shared edge gives the two triangles edge functions of exactly opposite
/// sign, so a ray through a closed mesh can never slip between two triangles. Two-sided.
/// Returns t in (ray.t_min, ray.t_max), or +infinity for a miss. O(1); pure; thread-safe.
[[nodiscard]] float intersect_triangle(const Ray& ray, const Triangle& triangle);

/// Nearest hit by testing every triangle (the oracle of the BVH traversal). O(N) per ray.
[[nodiscard]] RayHit closest_hit_brute_force(std::span<const Triangle> triangles, const Ray& ray);

} // namespace agglo
