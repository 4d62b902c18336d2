#include <agglo/frontend/raycast.hpp>

#include <agglo/core/error.hpp>
#include <agglo/core/hash.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/core/random.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <mutex>
#include <string>
#include <utility>

namespace agglo {

namespace {

constexpr float infinity = std::numeric_limits<float>::infinity();

/// Relative widening of every box interval (see RayBvh): 2^-16, about 500 float ulps.
constexpr float box_slack = 0x1.0p-16f;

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
float watertight_hit(const Ray& ray, const ShearedRay& s, const Triangle& tri) {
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

/// The per-ray constants of the slab test. A zero direction component has no slab crossing:
/// the ray is inside that slab for every t or for none.
struct SlabRay {
    glm::vec3 origin, inverse;
    std::array<bool, 3> parallel;

    explicit SlabRay(const Ray& ray) : origin(ray.origin) {
        for (int k = 0; k < 3; ++k) {
            parallel[std::size_t(k)] = ray.direction[k] == 0.0f;
            inverse[k] = parallel[std::size_t(k)] ? 0.0f : 1.0f / ray.direction[k];
        }
    }

    /// Entry t of the box clipped to [t_min, t_max], widened by box_slack; +infinity on a miss.
    [[nodiscard]] float entry(const Box& box, float t_min, float t_max) const {
        float near = -infinity, far = infinity;
        for (int k = 0; k < 3; ++k) {
            if (parallel[std::size_t(k)]) {
                if (origin[k] < box.lower[k] || origin[k] > box.upper[k]) return infinity;
                continue;
            }
            float t0 = (box.lower[k] - origin[k]) * inverse[k], t1 = (box.upper[k] - origin[k]) * inverse[k];
            if (t0 > t1) std::swap(t0, t1);
            near = std::max(near, t0);
            far = std::min(far, t1);
        }
        near -= box_slack * std::abs(near);
        far += box_slack * std::abs(far);
        near = std::max(near, t_min);
        far = std::min(far, t_max);
        return near <= far ? near : infinity;
    }
};

/// Is (t, triangle) a better hit than `best`? Smaller t, then smaller index: a total order.
bool improves(float t, std::uint32_t triangle, const RayHit& best) {
    return t < best.t || (t == best.t && triangle < best.triangle);
}

} // namespace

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

RayBvh::RayBvh(const ClusterTree& tree, std::span<const Triangle> triangles)
    : triangles_(triangles.begin(), triangles.end()) {
    const std::size_t n = triangles.size();
    if (n == 0) throw InputError("ray caster: the scene has no triangles");
    if (n >= no_triangle) throw InputError("ray caster: too many triangles (" + std::to_string(n) + ")");
    if (const Validation check = validate(tree, n, false); !check)
        throw InputError("ray caster: not a cluster tree over " + std::to_string(n) + " triangles: " + check.problem);
    for (std::size_t i = 0; i < n; ++i)
        for (const glm::vec3& p : {triangles[i].a, triangles[i].b, triangles[i].c})
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                throw element_error(i, "triangle has a non-finite vertex");

    // Pre-order flattening with an explicit stack (trees may be as deep as N): the left child is
    // emitted right after its parent, the right child's index is patched in when it is emitted.
    nodes_.reserve(tree.nodes.size());
    struct Pending {
        NodeIndex cluster_node;
        std::uint32_t parent; ///< flat index whose right child this is, or no_triangle
        std::size_t depth;
    };
    std::vector<Pending> pending{{tree.root(), no_triangle, 0}};
    while (!pending.empty()) {
        const Pending p = pending.back();
        pending.pop_back();
        const auto index = std::uint32_t(nodes_.size());
        if (p.parent != no_triangle) nodes_[p.parent].right_or_triangle = index;
        max_depth_ = std::max(max_depth_, p.depth);
        if (p.cluster_node < n) { // node i < N is the leaf of element i
            const Triangle& t = triangles_[p.cluster_node];
            nodes_.push_back({agglo::bounds(t), p.cluster_node, 1});
            continue;
        }
        nodes_.push_back({});
        const ClusterNode& node = tree.nodes[p.cluster_node];
        pending.push_back({node.right, index, p.depth + 1});
        pending.push_back({node.left, no_triangle, p.depth + 1});
    }
    // Children follow their parent, so one backward sweep forms every box bottom-up.
    for (std::size_t i = nodes_.size(); i-- > 0;)
        if (!nodes_[i].is_leaf) nodes_[i].box = box_union(nodes_[i + 1].box, nodes_[nodes_[i].right_or_triangle].box);
}

template <bool AnyHit, class Stack>
RayHit RayBvh::traverse(const Ray& ray, TraversalCounters& counters, Stack& stack) const {
    ++counters.rays;
    const SlabRay slab(ray);
    const ShearedRay sheared(ray.direction);
    RayHit best;
    best.t = ray.t_max;
    Ray clipped = ray;
    std::size_t top = 0; // stack entries: (node, box entry t)
    ++counters.nodes_visited;
    if (slab.entry(nodes_[0].box, ray.t_min, ray.t_max) == infinity) return {};
    std::uint32_t node = 0;
    for (;;) {
        const Node& current = nodes_[node];
        bool descended = false;
        if (current.is_leaf) {
            ++counters.triangle_tests;
            // Once a hit is known, admit an equal t too: the smaller index wins the tie.
            clipped.t_max = best.found() ? std::nextafter(best.t, infinity) : ray.t_max;
            const float t = watertight_hit(clipped, sheared, triangles_[current.right_or_triangle]);
            if (t != infinity && improves(t, current.right_or_triangle, best)) {
                best = {current.right_or_triangle, t};
                if constexpr (AnyHit) return best;
            }
        } else {
            const std::uint32_t left = node + 1, right = current.right_or_triangle;
            counters.nodes_visited += 2;
            const float left_entry = slab.entry(nodes_[left].box, ray.t_min, best.t);
            const float right_entry = slab.entry(nodes_[right].box, ray.t_min, best.t);
            if (left_entry != infinity && right_entry != infinity) {
                const bool left_first = left_entry <= right_entry;
                stack[top++] = {left_first ? right : left, left_first ? right_entry : left_entry};
                node = left_first ? left : right;
                descended = true;
            } else if (left_entry != infinity || right_entry != infinity) {
                node = left_entry != infinity ? left : right;
                descended = true;
            }
        }
        if (descended) continue;
        // Pop the next subtree that can still hold a hit no worse than the best.
        for (;;) {
            if (top == 0) return best.found() ? best : RayHit{};
            const auto [candidate, entry] = stack[--top];
            if (entry <= best.t) {
                node = candidate;
                break;
            }
        }
    }
}

template <bool AnyHit>
RayHit RayBvh::traverse(const Ray& ray, TraversalCounters& counters) const {
    using Entry = std::pair<std::uint32_t, float>;
    // A stack of max_depth entries suffices (one far child per level); shallow trees keep it
    // on the call stack, deep (chain-like) ones on the heap.
    if (max_depth_ < 64) {
        std::array<Entry, 64> stack;
        return traverse<AnyHit>(ray, counters, stack);
    }
    std::vector<Entry> stack(max_depth_ + 1);
    return traverse<AnyHit>(ray, counters, stack);
}

RayHit RayBvh::closest_hit(const Ray& ray, TraversalCounters& counters) const {
    return traverse<false>(ray, counters);
}

bool RayBvh::any_hit(const Ray& ray, TraversalCounters& counters) const {
    return traverse<true>(ray, counters).found();
}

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

Camera parse_camera(std::string_view text) {
    const std::string quoted = "camera '" + std::string(text) + "': ";
    std::array<float, 7> values{};
    std::size_t count = 0;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = text.find(',', start);
        const std::string_view part = text.substr(start, comma == std::string_view::npos ? comma : comma - start);
        if (count == values.size())
            throw InputError(quoted + "expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found more");
        float value = 0;
        const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), value);
        if (part.empty() || error != std::errc{} || end != part.data() + part.size() || !std::isfinite(value))
            throw InputError(quoted + "'" + std::string(part) + "' is not a finite number");
        values[count++] = value;
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
    if (count != values.size())
        throw InputError(quoted + "expected 7 numbers ex,ey,ez,tx,ty,tz,fov, found " + std::to_string(count));
    Camera camera;
    camera.eye = {values[0], values[1], values[2]};
    camera.target = {values[3], values[4], values[5]};
    camera.vertical_fov_degrees = values[6];
    if (camera.eye == camera.target) throw InputError(quoted + "the eye and the target are the same point");
    if (!(camera.vertical_fov_degrees > 0 && camera.vertical_fov_degrees < 180))
        throw InputError(quoted + "the field of view must be between 0 and 180 degrees");
    return camera;
}

namespace {

/// The camera as ray generator: forward, right and up vectors scaled by the field of view.
struct ViewFrame {
    glm::vec3 eye, forward, right, up;

    ViewFrame(const Camera& camera, int width, int height) : eye(camera.eye) {
        forward = glm::normalize(camera.target - camera.eye);
        glm::vec3 side = glm::cross(forward, camera.up);
        if (glm::dot(side, side) < 1e-12f) side = glm::cross(forward, glm::vec3(0, 0, 1)); // looking along up
        if (glm::dot(side, side) < 1e-12f) side = glm::cross(forward, glm::vec3(0, 1, 0));
        right = glm::normalize(side);
        up = glm::cross(right, forward);
        const float half_height = std::tan(0.5f * camera.vertical_fov_degrees * 3.14159265358979f / 180.0f);
        up *= half_height;
        right *= half_height * float(width) / float(height);
    }

    /// Direction through the image point (sx, sy) in [0, 1]^2, (0, 0) the top-left corner.
    [[nodiscard]] glm::vec3 direction(float sx, float sy) const {
        return forward + (2.0f * sx - 1.0f) * right + (1.0f - 2.0f * sy) * up;
    }
};

/// Radiance of one eye ray: Lambert-shaded albedo (tinted by the normal's orientation, so
/// walls facing different ways are told apart) with the light's visibility from a shadow ray.
glm::vec3 shade(const RayBvh& bvh, const Ray& eye_ray, const RayHit& hit, const glm::vec3& light, float offset,
                TraversalCounters& shadow) {
    if (!hit.found()) return {0.08f, 0.09f, 0.13f};
    const Triangle& tri = bvh.triangles()[hit.triangle];
    glm::vec3 normal = glm::cross(tri.b - tri.a, tri.c - tri.a);
    const float length = glm::length(normal);
    if (!(length > 0)) return {0, 0, 0};
    normal /= length;
    if (glm::dot(normal, eye_ray.direction) > 0) normal = -normal; // two-sided: face the viewer
    const glm::vec3 albedo = 0.45f + 0.4f * glm::abs(normal);
    const glm::vec3 point = eye_ray.origin + hit.t * eye_ray.direction;
    const glm::vec3 to_light = light - point;
    const float distance = glm::length(to_light);
    float lambert = distance > 0 ? glm::dot(normal, to_light) / distance : 0.0f;
    if (lambert > 0) {
        // Start off the surface along the normal so the shadow ray cannot hit its own triangle.
        Ray shadow_ray{point + offset * normal, {}, 0.0f, 1.0f};
        shadow_ray.direction = light - shadow_ray.origin;
        if (bvh.any_hit(shadow_ray, shadow)) lambert = 0;
    }
    return albedo * (0.12f + 0.88f * std::max(lambert, 0.0f));
}

std::uint8_t to_byte(float linear) {
    const float encoded = std::sqrt(std::clamp(linear, 0.0f, 1.0f)); // gamma 2
    return static_cast<std::uint8_t>(encoded * 255.0f + 0.5f);
}

} // namespace

RenderResult render(const RayBvh& bvh, const RenderSettings& settings) {
    if (settings.width < 1 || settings.height < 1)
        throw InputError("render: image size " + std::to_string(settings.width) + " x " +
                         std::to_string(settings.height) + " must be at least 1 x 1");
    if (std::uint64_t(settings.width) * std::uint64_t(settings.height) > (std::uint64_t(1) << 28))
        throw InputError("render: image size " + std::to_string(settings.width) + " x " +
                         std::to_string(settings.height) + " is over 2^28 pixels");
    if (settings.samples_per_pixel < 1)
        throw InputError("render: samples per pixel " + std::to_string(settings.samples_per_pixel) + " must be at least 1");
    if (settings.tile_size < 1) throw InputError("render: tile size must be at least 1");

    RenderResult result;
    result.width = settings.width;
    result.height = settings.height;
    const std::size_t pixels = std::size_t(settings.width) * std::size_t(settings.height);
    result.rgb.resize(pixels * 3);
    result.primary_hits.resize(pixels);
    const ViewFrame view(settings.camera, settings.width, settings.height);
    const glm::vec3 extent = bvh.bounds().upper - bvh.bounds().lower;
    const float offset = 1e-4f * std::max({extent.x, extent.y, extent.z, 1e-3f});

    const int tile = settings.tile_size;
    const std::size_t tiles_x = std::size_t((settings.width + tile - 1) / tile);
    const std::size_t tiles_y = std::size_t((settings.height + tile - 1) / tile);
    const std::size_t tile_count = tiles_x * tiles_y;
    std::vector<TraversalCounters> eye_counters(tile_count), shadow_counters(tile_count);
    std::atomic<std::size_t> tiles_done{0};
    std::mutex progress_mutex;

    parallel::for_chunks(0, tile_count, {1, 0}, [&](std::size_t first, std::size_t last) {
        for (std::size_t t = first; t < last; ++t) {
            const int x0 = int(t % tiles_x) * tile, y0 = int(t / tiles_x) * tile;
            const int x1 = std::min(settings.width, x0 + tile), y1 = std::min(settings.height, y0 + tile);
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x) {
                    const std::size_t pixel = std::size_t(y) * std::size_t(settings.width) + std::size_t(x);
                    glm::vec3 sum(0);
                    for (int s = 0; s < settings.samples_per_pixel; ++s) {
                        const std::uint64_t bits =
                            SplitMix64::mix(SplitMix64::increment * (pixel + 1) + std::uint64_t(s));
                        const float jx = SplitMix64::unit_float(bits), jy = SplitMix64::unit_float(bits << 24);
                        const Ray ray{view.eye,
                                      view.direction((float(x) + jx) / float(settings.width),
                                                     (float(y) + jy) / float(settings.height))};
                        const RayHit hit = bvh.closest_hit(ray, eye_counters[t]);
                        if (s == 0) result.primary_hits[pixel] = hit;
                        sum += shade(bvh, ray, hit, settings.light, offset, shadow_counters[t]);
                    }
                    const glm::vec3 colour = sum / float(settings.samples_per_pixel);
                    for (int c = 0; c < 3; ++c) result.rgb[pixel * 3 + std::size_t(c)] = to_byte(colour[c]);
                }
            const std::size_t done = ++tiles_done;
            if (settings.progress) {
                const std::lock_guard lock(progress_mutex);
                settings.progress(done, tile_count);
            }
        }
    });
    for (std::size_t t = 0; t < tile_count; ++t) {
        result.eye += eye_counters[t];
        result.shadow += shadow_counters[t];
    }
    return result;
}

std::uint64_t image_hash(const RenderResult& image) { return Fnv1a64().add_bytes(image.rgb).value(); }

} // namespace agglo
