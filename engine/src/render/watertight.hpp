#pragma once
// The watertight triangle test's internals, shared by the brute-force oracle and the BVH
// traversal (inline: it runs once per leaf a ray reaches). Internal to agglo_engine.

#include <agglo/core/box.hpp>
#include <agglo/core/triangle.hpp>
#include <agglo/render/ray.hpp>

#include <glm/common.hpp>

#include <cstdint>
#include <limits>
#include <utility>

namespace agglo::detail {

inline constexpr float infinity = std::numeric_limits<float>::infinity();

/// The per-ray constants of the watertight test: the axis the direction is largest along (kz),
/// the two others (kx, ky, swapped when d[kz] < 0 to keep the winding), and the shear.
struct ShearedRay {
    int kx, ky, kz;
    float sx, sy, sz;

    explicit ShearedRay(const glm::vec3& d) {
        kz = int(largest_axis(glm::abs(d)));
        kx = (kz + 1) % 3;
        ky = (kx + 1) % 3;
        if (d[kz] < 0) std::swap(kx, ky);
        sx = d[kx] / d[kz];
        sy = d[ky] / d[kz];
        sz = 1.0f / d[kz];
    }
};

/// Woop, Benthin, Wald (JCGT 2013), Fig. 1, with the division done at the end: returns t in
/// (t_min, t_max) or +infinity. Each edge function has the form p.x q.y - p.y q.x, so a shared
/// edge evaluates to exactly opposite values in the two triangles (products commute exactly).
inline float watertight_hit(const Ray& ray, const ShearedRay& s, const Triangle& tri) {
    const glm::vec3 a = tri.a - ray.origin, b = tri.b - ray.origin, c = tri.c - ray.origin;
    const float ax = a[s.kx] - s.sx * a[s.kz], ay = a[s.ky] - s.sy * a[s.kz];
    const float bx = b[s.kx] - s.sx * b[s.kz], by = b[s.ky] - s.sy * b[s.kz];
    const float cx = c[s.kx] - s.sx * c[s.kz], cy = c[s.ky] - s.sy * c[s.kz];
    float u = cx * by - cy * bx, v = ax * cy - ay * cx, w = bx * ay - by * ax;
    if (u == 0.0f || v == 0.0f || w == 0.0f) { // on an edge in float: decide it in double
        u = float(double(cx) * double(by) - double(cy) * double(bx));
        v = float(double(ax) * double(cy) - double(ay) * double(cx));
        w = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return infinity;
    const float det = u + v + w;
    if (det == 0.0f) return infinity; // ray in the triangle's plane: edge-on, no area seen
    const float t = (u * (s.sz * a[s.kz]) + v * (s.sz * b[s.kz]) + w * (s.sz * c[s.kz])) / det;
    return t > ray.t_min && t < ray.t_max ? t : infinity;
}

/// Is (t, triangle) a better hit than `best`? Smaller t, then smaller index: a total order.
inline bool improves(float t, std::uint32_t triangle, const RayHit& best) {
    return t < best.t || (t == best.t && triangle < best.triangle);
}

} // namespace agglo::detail
