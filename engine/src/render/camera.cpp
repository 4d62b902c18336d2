#include <agglo/render/camera.hpp>

#include <glm/geometric.hpp>

#include <cmath>

namespace agglo {

Camera default_camera(const Box& bounds) {
    const glm::vec3 centre = 0.5f * (bounds.lower + bounds.upper);
    const glm::vec3 extent = bounds.upper - bounds.lower;
    Camera camera;
    camera.eye = centre + glm::vec3(0.45f, 0.3f, 0.45f) * extent;
    camera.target = centre;
    if (camera.eye == camera.target) camera.eye = centre + glm::vec3(0, 0, 1); // a point scene
    return camera;
}

glm::vec3 default_light(const Box& bounds) {
    const glm::vec3 centre = 0.5f * (bounds.lower + bounds.upper);
    return {centre.x, bounds.upper.y - 0.1f * (bounds.upper.y - bounds.lower.y), centre.z};
}

View default_view(const RayBvh& bvh, const std::optional<Viewpoint>& viewpoint) {
    const Box& bounds = bvh.bounds();
    View view{default_camera(bounds), default_light(bounds)};
    if (viewpoint && glm::dot(viewpoint->up, viewpoint->up) > 0) {
        const glm::vec3 up = glm::normalize(viewpoint->up);
        const glm::vec3 to_centre = 0.5f * (bounds.lower + bounds.upper) - viewpoint->eye;
        glm::vec3 level = to_centre - glm::dot(to_centre, up) * up; // look level, not down at the floor
        if (glm::dot(level, level) < 1e-12f * (glm::dot(to_centre, to_centre) + 1))
            level = glm::cross(up, std::abs(up.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0));
        view.camera.eye = viewpoint->eye;
        view.camera.target = viewpoint->eye + glm::normalize(level);
        view.camera.up = up;
        view.light = viewpoint->eye + 0.02f * glm::length(bounds.upper - bounds.lower) * up;
        return view;
    }
    int hits = 0;
    TraversalCounters ignored;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z) {
                if (x == 0 && y == 0 && z == 0) continue;
                Ray probe;
                probe.origin = view.camera.eye;
                probe.direction = glm::vec3(float(x), float(y), float(z));
                hits += bvh.any_hit(probe, ignored) ? 1 : 0;
            }
    constexpr int enclosed_hits = 20; // of 26: a room with a door or a window still counts
    if (hits >= enclosed_hits) return view;
    const glm::vec3 centre = 0.5f * (bounds.lower + bounds.upper);
    const float radius = 0.5f * glm::length(bounds.upper - bounds.lower);
    if (!(radius > 0)) return view; // a point scene: any view sees all of it
    const glm::vec3 diagonal = glm::normalize(glm::vec3(0.45f, 0.3f, 0.45f));
    view.camera.eye = centre + 2.2f * radius * diagonal;
    view.camera.target = centre;
    view.light = view.camera.eye + glm::vec3(0, radius, 0);
    return view;
}

} // namespace agglo
