#include <agglo/scene/subdivide.hpp>

#include <agglo/core/error.hpp>

#include <string>
#include <vector>

namespace agglo {

namespace {

glm::vec3 midpoint(glm::vec3 p, glm::vec3 q) { return (p + q) * 0.5f; }

} // namespace

Scene subdivide(const Scene& scene, int levels) {
    if (levels < 0) throw InputError("subdivide: negative level count " + std::to_string(levels));
    std::size_t count = scene.triangles.size();
    for (int k = 0; k < levels; ++k) {
        count *= 4;
        if (count > max_scene_triangles)
            throw InputError("subdivide:" + std::to_string(levels) + ":" + scene.name + ": " +
                             std::to_string(scene.triangles.size()) + " triangles x 4^" + std::to_string(levels) +
                             " exceeds the limit of " + std::to_string(max_scene_triangles) + " triangles");
    }
    Scene result{"subdivide:" + std::to_string(levels) + ":" + scene.name, scene.triangles};
    std::vector<Triangle> next;
    for (int k = 0; k < levels; ++k) {
        next.clear();
        next.reserve(result.triangles.size() * 4);
        for (const Triangle& t : result.triangles) {
            // midpoint(p, q) == midpoint(q, p) bit for bit (+ is commutative), so a neighbour
            // sharing the edge gets the same new vertex.
            const glm::vec3 ab = midpoint(t.a, t.b), bc = midpoint(t.b, t.c), ca = midpoint(t.c, t.a);
            next.push_back({t.a, ab, ca});
            next.push_back({ab, t.b, bc});
            next.push_back({ca, bc, t.c});
            next.push_back({ab, bc, ca});
        }
        result.triangles.swap(next);
    }
    return result;
}

} // namespace agglo
