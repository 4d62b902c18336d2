// A renderer's BVH: the exact greedy surface-area tree over a triangle mesh, built in the
// renderer's own thread pool, turned into a ray-castable BVH and checked against brute force.
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/triangle.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/render/node_boxes.hpp>
#include <agglo/render/ray.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/render/sah_cost.hpp>
#include <agglo/render/triangle_test.hpp>

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

namespace {

// A closed UV sphere of radius 1. Every vertex comes from one function of (stack, slice), so
// neighbouring triangles share bit-identical vertices: the watertight test then lets no ray
// through, which the rays from the centre below rely on.
std::vector<agglo::Triangle> uv_sphere(int stacks, int slices) {
    auto vertex = [&](int i, int j) {
        if (i == 0) return glm::vec3(0, 1, 0); // exact poles, or the fans there would leave slivers
        if (i == stacks) return glm::vec3(0, -1, 0);
        const double theta = std::numbers::pi * i / stacks, phi = 2 * std::numbers::pi * (j % slices) / slices;
        return glm::vec3(glm::dvec3(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi)));
    };
    std::vector<agglo::Triangle> triangles;
    for (int i = 0; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            const glm::vec3 a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i + 1, j + 1), d = vertex(i, j + 1);
            if (i != stacks - 1) triangles.push_back({a, b, c}); // at the poles one of each pair is degenerate
            if (i != 0) triangles.push_back({a, c, d});
        }
    return triangles;
}

} // namespace

int main() {
    const std::vector<agglo::Triangle> triangles = uv_sphere(40, 64);
    // The builders cluster boxes, not triangles: one box per triangle, in the same order, so
    // leaf i of the tree is triangle i.
    std::vector<agglo::Box> boxes(triangles.size());
    std::transform(triangles.begin(), triangles.end(), boxes.begin(), [](const auto& t) { return agglo::bounds(t); });

    // The builder starts no threads of its own: it runs in whatever arena calls it. A renderer
    // that keeps cores for other work gives it an arena of its own size (here half the machine).
    tbb::task_arena arena(std::max(1, tbb::info::default_concurrency() / 2));
    agglo::ClusterTree tree;
    arena.execute([&] { tree = agglo::ParallelLocallyOrderedBuilder::build<agglo::SurfaceArea<>>(boxes); });
    if (const agglo::Validation v = agglo::validate(tree, boxes.size()); !v) {
        std::fprintf(stderr, "invalid tree: %s\n", v.problem.c_str());
        return 1;
    }

    // A renderer with its own traversal (or a GPU) takes the tree's nodes and one box per node:
    // leaf i is triangle i, node n's children are tree.nodes[n].left and .right.
    const std::vector<agglo::Box> node_box = agglo::node_boxes(tree, boxes);
    int failures = 0;
    for (std::size_t n = boxes.size(); n < tree.nodes.size(); ++n) {
        const agglo::Box& box = node_box[n];
        for (const agglo::NodeIndex child : {tree.nodes[n].left, tree.nodes[n].right})
            if (agglo::box_union(box, node_box[child]) != box) ++failures; // a parent holds its children
    }

    // Or agglo's own ray caster: RayBvh computes the same boxes and lays the nodes out for
    // traversal; any ClusterTree over the triangles works, the greedy one just traverses fast.
    const agglo::RayBvh bvh(tree, triangles);
    const agglo::Box root = bvh.bounds();
    if (root != node_box[tree.root()]) ++failures;
    std::printf("%zu triangles, %zu BVH nodes, root box (%g %g %g)-(%g %g %g), SAH cost %.3f\n", triangles.size(),
                bvh.node_count(), root.lower.x, root.lower.y, root.lower.z, root.upper.x, root.upper.y, root.upper.z,
                agglo::sah_cost(tree, boxes));

    agglo::TraversalCounters counters, shadow; // work of closest_hit (reported) and any_hit
    constexpr int ray_count = 200;
    int outside_hits = 0;
    for (int k = 0; k < ray_count; ++k) {
        // Directions spread over the sphere by the golden angle; half the rays start at the
        // centre (inside a closed mesh every one must hit).
        const double z = 1 - (2 * k + 1.0) / ray_count, r = std::sqrt(1 - z * z), phi = 2.39996322972865332 * k;
        const glm::vec3 dir(glm::dvec3(r * std::cos(phi), r * std::sin(phi), z));
        agglo::Ray ray{glm::vec3(0), dir}; // from the centre
        if (k % 2 == 1) {
            // From outside, towards a point at radius 0 to 1.8 along dir: inside the sphere a
            // sure hit, beyond it a hit or a miss.
            const glm::vec3 origin(3 * dir.y, 3 * dir.z, 3 * dir.x);
            ray = {origin, 0.3f * float(k % 7) * dir - origin};
        }
        const agglo::RayHit hit = bvh.closest_hit(ray, counters);
        // The BVH's promise: exactly the brute-force answer, t and triangle, ties included.
        const agglo::RayHit expected = agglo::closest_hit_brute_force(triangles, ray);
        if (hit != expected || (k % 2 == 0 && !hit.found()) || bvh.any_hit(ray, shadow) != expected.found()) {
            std::fprintf(stderr, "ray %d: BVH hit %u at t=%g, brute force %u at t=%g\n", k, hit.triangle, double(hit.t),
                         expected.triangle, double(expected.t));
            ++failures;
        }
        // The same triangle test the BVH uses, for a renderer that intersects triangles itself.
        if (hit.found() && agglo::intersect_triangle(ray, triangles[hit.triangle]) != hit.t) ++failures;
        outside_hits += k % 2 == 1 && hit.found();
    }
    // The outside rays must both hit and miss, or they would test only half of the traversal.
    if (outside_hits == 0 || outside_hits == ray_count / 2) ++failures;
    // A useful tree tests a small share of the triangles per ray; a poor one approaches all.
    const double tests_per_ray = double(counters.triangle_tests) / double(counters.rays);
    std::printf("%d rays (%d of %d from outside hit): %.1f nodes and %.1f triangle tests per ray (brute force: %zu)\n",
                ray_count, outside_hits, ray_count / 2, double(counters.nodes_visited) / double(counters.rays),
                tests_per_ray, triangles.size());
    if (tests_per_ray > 0.05 * double(triangles.size())) {
        std::fprintf(stderr, "the BVH culls too little: %.1f triangle tests per ray\n", tests_per_ray);
        ++failures;
    }
    if (failures) std::fprintf(stderr, "%d failures\n", failures);
    return failures == 0 ? 0 : 1;
}
