#pragma once
// A ray caster over any cluster tree of triangles: the end-to-end check that a BVH is useful
// (nodes visited and triangle tests per ray), and the images that show it.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/frontend/scene.hpp>

#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace agglo {

inline constexpr std::uint32_t no_triangle = std::numeric_limits<std::uint32_t>::max();

/// A ray origin + t * direction for t in the open interval (t_min, t_max). The direction need
/// not be normalised (t is then in units of its length) but must not be zero.
struct Ray {
    glm::vec3 origin{};
    glm::vec3 direction{0, 0, 1};
    float t_min = 0;
    float t_max = std::numeric_limits<float>::infinity();
};

/// The nearest hit of a ray: the triangle index (no_triangle when nothing was hit) and t.
/// Two triangles hit at the same t (a shared edge or vertex) resolve to the smaller index, so
/// the answer depends only on the triangles, never on the BVH or the traversal order.
struct RayHit {
    std::uint32_t triangle = no_triangle;
    float t = std::numeric_limits<float>::infinity();
    [[nodiscard]] bool found() const { return triangle != no_triangle; }
    friend bool operator==(const RayHit&, const RayHit&) = default;
};

/// Work a traversal did, added up over rays.
struct TraversalCounters {
    std::uint64_t rays = 0;           ///< rays traced
    std::uint64_t nodes_visited = 0;  ///< node boxes tested against a ray (leaves included)
    std::uint64_t triangle_tests = 0; ///< ray-triangle tests
    TraversalCounters& operator+=(const TraversalCounters& o) {
        rays += o.rays;
        nodes_visited += o.nodes_visited;
        triangle_tests += o.triangle_tests;
        return *this;
    }
};

/// The watertight ray-triangle test of Woop, Benthin and Wald, "Watertight ray/triangle
/// intersection" (JCGT 2013): the triangle is sheared into the ray's space and the three 2D
/// edge functions are evaluated edge by edge in single precision (recomputed in double when one
/// is exactly zero). A shared edge gives the two triangles edge functions of exactly opposite
/// sign, so a ray through a closed mesh can never slip between two triangles. Two-sided.
/// Returns t in (ray.t_min, ray.t_max), or +infinity for a miss. Pure; thread-safe.
[[nodiscard]] float intersect_triangle(const Ray& ray, const Triangle& triangle);

/// Nearest hit by testing every triangle (the oracle of the BVH traversal). O(N) per ray.
[[nodiscard]] RayHit closest_hit_brute_force(std::span<const Triangle> triangles, const Ray& ray);

/// A BVH laid out for traversal, built from any ClusterTree over triangles (leaf i is triangle
/// i): nodes in depth-first order, the left child right after its parent, each node's box the
/// union of its triangles' bounds (computed bottom-up in float, exact). 32 bytes per node.
///
/// closest_hit visits the nearer child first and skips a subtree whose box starts beyond the
/// best hit so far; any_hit (shadow rays) stops at the first hit. Box tests use the slab method
/// with the interval widened by a relative 2^-16 of t on both ends: far above the rounding
/// error of either the slab or the triangle test, so a box never hides a hit the triangle test
/// would find, and closest_hit always returns closest_hit_brute_force's answer, whatever the
/// tree. O(N) construction; a query costs what the tree's quality allows (O(log N) for good
/// trees). Immutable after construction: concurrent queries are safe.
class RayBvh {
public:
    /// Throws InputError when `tree` is not a valid cluster tree over `triangles` or a vertex
    /// is not finite (naming the triangle).
    RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles);

    [[nodiscard]] RayHit closest_hit(const Ray& ray, TraversalCounters& counters) const;
    /// True when some triangle is hit in (ray.t_min, ray.t_max).
    [[nodiscard]] bool any_hit(const Ray& ray, TraversalCounters& counters) const;

    [[nodiscard]] const Box& bounds() const { return nodes_.front().box; }
    [[nodiscard]] std::size_t node_count() const { return nodes_.size(); }
    [[nodiscard]] std::span<const Triangle> triangles() const { return triangles_; }

private:
    struct Node {
        Box box;
        std::uint32_t right_or_triangle = 0; ///< internal: index of the right child; leaf: triangle
        std::uint32_t is_leaf = 0;
    };
    template <bool AnyHit, class Stack>
    RayHit traverse(const Ray& ray, TraversalCounters& counters, Stack& stack) const;
    template <bool AnyHit>
    RayHit traverse(const Ray& ray, TraversalCounters& counters) const;

    std::vector<Node> nodes_;
    std::vector<Triangle> triangles_;
    std::size_t max_depth_ = 0;
};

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
/// an object. A scene's own viewpoint wins: the camera stands there, with its up, looking
/// level towards the centre of the bounds, the light a little above the eye. Otherwise 26 probe rays leave default_camera(bounds)'s eye (towards the faces, edges and
/// corners of a cube); when at least 20 hit a triangle the scene encloses that point and the
/// view is default_camera / default_light. Otherwise the camera backs out along the same
/// diagonal to 2.2 bounding-sphere radii from the centre (the sphere fills most of a 60 degree
/// view) and the light sits one radius above the eye. Deterministic; O(26 queries).
[[nodiscard]] View default_view(const RayBvh& bvh, const std::optional<Viewpoint>& viewpoint = std::nullopt);

/// Parses "ex,ey,ez,tx,ty,tz,fov" (seven finite numbers, eye != target, 0 < fov < 180).
/// Throws InputError naming the bad part.
[[nodiscard]] Camera parse_camera(std::string_view text);

/// What render() draws and how.
struct RenderSettings {
    int width = 320;            ///< image width in pixels
    int height = 240;           ///< image height in pixels
    int samples_per_pixel = 1;  ///< eye rays per pixel, each followed by one shadow ray when lit
    Camera camera{};            ///< the view
    glm::vec3 light{0, 0, 0};   ///< point light position
    int tile_size = 16;         ///< pixels per side of the square tiles that are the parallel tasks
    /// Called after each finished tile with (tiles done, tiles in all), one call at a time, from
    /// whichever thread finished it; empty to skip.
    std::function<void(std::size_t, std::size_t)> progress;
};

/// An image and the work it took.
struct RenderResult {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb;      ///< width * height * 3 bytes, rows top to bottom
    std::vector<RayHit> primary_hits;   ///< nearest hit of each pixel's first eye ray
    TraversalCounters eye;              ///< over all eye rays
    TraversalCounters shadow;           ///< over all shadow rays
};

/// Ray casts the scene of `bvh`: per pixel, `samples_per_pixel` eye rays jittered inside the
/// pixel by a hash of (pixel, sample) -- deterministic --, each hit shaded by a Lambert term
/// towards the point light, with one shadow ray (any_hit) when the surface faces it. Tiles run
/// as tasks in the caller's oneTBB arena; every pixel is a pure function of the triangles and
/// the settings, and counters are added in tile order, so the image and the counts are the same
/// for any thread count, and for any BVH over the same triangles. Throws InputError for a size
/// or sample count below 1, or a width * height over 2^28.
[[nodiscard]] RenderResult render(const RayBvh& bvh, const RenderSettings& settings);

/// 64-bit FNV-1a hash of an image's bytes (to compare renders in scripts).
[[nodiscard]] std::uint64_t image_hash(const RenderResult& image);

} // namespace agglo
