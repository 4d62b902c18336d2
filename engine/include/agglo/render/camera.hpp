#pragma once
// The camera and light a scene is rendered with, and the default view of a scene.

#include <agglo/core/box.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/scene/scene.hpp>

#include <glm/vec3.hpp>

#include <optional>

namespace agglo {

/// A pinhole camera: eye, the point it looks at, vertical field of view in degrees, y up.
struct Camera {
    glm::vec3 eye{0, 0, 1};
    glm::vec3 target{0, 0, 0};
    float vertical_fov_degrees = 60;
    glm::vec3 up{0, 1, 0}; ///< the direction that is up in the image (need not be unit length)
};

/// A camera that sees a scene with bounds `bounds`: just inside a top corner of the bounds,
/// looking at the centre, 60 degree field of view. (Inside rather than outside, because a
/// closed room seen from outside is only its outer walls.)
[[nodiscard]] Camera default_camera(const Box& bounds);

/// A point light for `bounds`: below the centre of the top face, a tenth of the height down.
[[nodiscard]] glm::vec3 default_light(const Box& bounds);

/// A camera with the point light that lights what it sees.
struct View {
    Camera camera{};
    glm::vec3 light{0, 0, 0};
};

/// The view `agglo render` starts from: inside for a closed scene (a room, a level), outside for
/// an object. A scene's own viewpoint wins: the camera stands there, with its up, looking level
/// towards the centre of the bounds, the light a little above the eye. Otherwise 26 probe rays
/// leave default_camera(bounds)'s eye (towards the faces, edges and corners of a cube); when at
/// least 20 hit a triangle the scene encloses that point and the view is default_camera /
/// default_light. Otherwise the camera backs out along the same diagonal to 2.2 bounding-sphere
/// radii from the centre (the sphere fills most of a 60 degree view) and the light sits one
/// radius above the eye. Deterministic; O(26 queries).
[[nodiscard]] View default_view(const RayBvh& bvh, const std::optional<Viewpoint>& viewpoint = std::nullopt);

} // namespace agglo
