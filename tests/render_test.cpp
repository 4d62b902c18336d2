// The ray caster: the watertight triangle test, BVH traversal against brute force for trees
// from every builder (and a degenerate chain), images identical for every BVH and thread count.

#include <agglo/core/cluster_tree.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/leaf_collapse.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/render/render.hpp>
#include <agglo/render/triangle_test.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>

#include "generators.hpp"

#include <doctest/doctest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using agglo::BuilderKind;
using agglo::Ray;
using agglo::RayHit;

constexpr BuilderKind all_builders[] = {BuilderKind::naive,    BuilderKind::heap,       BuilderKind::local,
                                        BuilderKind::parallel, BuilderKind::binned_sah, BuilderKind::median};

agglo::ClusterTree tree_of(BuilderKind builder, const agglo::Scene& scene) {
    return agglo::build_boxes(builder, agglo::BoxMetric::area, agglo::triangle_boxes(scene.triangles));
}

glm::vec3 random_point(agglo::test::Rng& rng, float low, float high) {
    const float x = low + (high - low) * float(rng.uniform());
    const float y = low + (high - low) * float(rng.uniform());
    const float z = low + (high - low) * float(rng.uniform());
    return {x, y, z};
}

/// `count` random triangles in the unit cube standing on a floor (y = 0) and before a back wall
/// (x = 0), both tessellated into grids of cells with shared edges and vertices, so eye rays
/// mostly hit something and many hit edges shared by two triangles.
agglo::Scene test_scene(std::size_t count, std::uint64_t seed) {
    agglo::Scene scene = agglo::random_triangles(count, seed);
    const int cells = 8;
    auto add_grid = [&](glm::vec3 origin, glm::vec3 u, glm::vec3 v) {
        for (int i = 0; i < cells; ++i)
            for (int j = 0; j < cells; ++j) {
                const glm::vec3 p00 = origin + (float(i) / cells) * u + (float(j) / cells) * v;
                const glm::vec3 p10 = origin + (float(i + 1) / cells) * u + (float(j) / cells) * v;
                const glm::vec3 p01 = origin + (float(i) / cells) * u + (float(j + 1) / cells) * v;
                const glm::vec3 p11 = origin + (float(i + 1) / cells) * u + (float(j + 1) / cells) * v;
                scene.triangles.push_back({p00, p10, p11});
                scene.triangles.push_back({p00, p11, p01});
            }
    };
    add_grid({0, 0, 0}, {1, 0, 0}, {0, 0, 1}); // floor
    add_grid({0, 0, 0}, {0, 1, 0}, {0, 0, 1}); // back wall
    return scene;
}

/// Rays from around the unit cube through it, half of them aimed at a random triangle's
/// centroid, a third of them with a finite t_max.
std::vector<Ray> random_rays(std::size_t count, std::uint64_t seed, const agglo::Scene& scene) {
    agglo::test::Rng rng(seed);
    std::vector<Ray> rays;
    while (rays.size() < count) {
        Ray ray{random_point(rng, -0.5f, 1.5f), {}, 0.0f, std::numeric_limits<float>::infinity()};
        const agglo::Triangle& aim = scene.triangles[rng.below(scene.triangles.size())];
        const glm::vec3 target = rays.size() % 2 == 0 ? (aim.a + aim.b + aim.c) / 3.0f : random_point(rng, 0.1f, 0.9f);
        ray.direction = target - ray.origin;
        if (rays.size() % 3 == 0) ray.t_max = 0.3f + float(rng.uniform());
        rays.push_back(ray);
    }
    return rays;
}

bool same_hit(const RayHit& a, const RayHit& b) {
    return a.triangle == b.triangle && std::bit_cast<std::uint32_t>(a.t) == std::bit_cast<std::uint32_t>(b.t);
}

} // namespace

TEST_CASE("render: the triangle test finds t, respects (t_min, t_max) and misses outside") {
    const agglo::Triangle tri{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    CHECK(agglo::intersect_triangle({{0.25f, 0.25f, 2}, {0, 0, -1}}, tri) == 2.0f);
    CHECK(agglo::intersect_triangle({{0.25f, 0.25f, -2}, {0, 0, 0.5f}}, tri) == 4.0f);  // two-sided, unnormalised
    CHECK(std::isinf(agglo::intersect_triangle({{0.75f, 0.75f, 2}, {0, 0, -1}}, tri))); // beyond the hypotenuse
    CHECK(std::isinf(agglo::intersect_triangle({{0.25f, 0.25f, 2}, {0, 0, 1}}, tri)));  // pointing away
    CHECK(std::isinf(agglo::intersect_triangle({{0.25f, 0.25f, 2}, {0, 0, -1}, 0, 1.5f}, tri)));
    CHECK(std::isinf(agglo::intersect_triangle({{0.25f, 0.25f, 2}, {0, 0, -1}, 2.5f}, tri)));
    CHECK(std::isinf(agglo::intersect_triangle({{-1, 0.25f, 0}, {1, 0, 0}}, tri))); // edge-on, in the plane
}

TEST_CASE("render: watertight, rays through the shared edge of a quad hit one of its triangles") {
    // A planar parallelogram in general orientation (d = a + c - b exactly), split along its
    // diagonal a-c; rays from random origins aimed at points of the diagonal (rounded: a hair off
    // it on either side). A test with per-triangle epsilons or inconsistent edge functions lets
    // some of them through the crack. (A non-planar quad would be a different matter: seen near
    // its fold, the diagonal is a silhouette edge and rays just beside it rightly miss both.)
    const glm::vec3 a{0, 0, 0}, b{4, 1, 1}, c{5, 5, 2}, d = a + c - b;
    const std::vector<agglo::Triangle> quad{{a, b, c}, {a, c, d}};
    agglo::test::Rng rng(2013);
    int hits = 0;
    const int rays = 20'000;
    for (int i = 0; i < rays; ++i) {
        const float s = 0.01f + 0.98f * float(rng.uniform());
        const glm::vec3 target = a + s * (c - a);
        Ray ray{random_point(rng, -2.0f, 3.0f), {}};
        ray.direction = target - ray.origin;
        const RayHit hit = agglo::closest_hit_brute_force(quad, ray);
        hits += hit.found() ? 1 : 0;
        if (!hit.found()) {
            CAPTURE(i);
            CAPTURE(s);
            FAIL_CHECK("a ray through the shared edge slipped between the two triangles");
        }
    }
    CHECK(hits == rays);
}

TEST_CASE("render: every BVH finds brute force's closest hit, bit for bit") {
    // The naive O(N^3) builder gets a small scene of its own.
    const agglo::Scene small = test_scene(150, 20), large = test_scene(1500, 21);
    for (const BuilderKind builder : all_builders) {
        CAPTURE(std::string(agglo::name_of(builder)));
        const agglo::Scene& scene = builder == BuilderKind::naive ? small : large;
        const std::vector<Ray> rays = random_rays(1500, 4, scene);
        const agglo::RayBvh bvh(tree_of(builder, scene), scene.triangles);
        agglo::TraversalCounters counters;
        std::size_t found = 0;
        for (std::size_t r = 0; r < rays.size(); ++r) {
            CAPTURE(r);
            const RayHit expected = agglo::closest_hit_brute_force(scene.triangles, rays[r]);
            found += expected.found() ? 1 : 0;
            REQUIRE(same_hit(bvh.closest_hit(rays[r], counters), expected));
            REQUIRE(bvh.any_hit(rays[r], counters) == expected.found());
        }
        CHECK(found > rays.size() / 2); // the rays do hit things
        CHECK(counters.rays == 2 * rays.size());
        // Culling works: a good tree tests a small fraction of the triangles per ray.
        CHECK(double(counters.triangle_tests) < 0.1 * double(counters.rays) * double(scene.triangles.size()));
    }
}

TEST_CASE("render: a chain-shaped tree deeper than the traversal's inline stack") {
    const agglo::Scene scene = agglo::random_triangles(300, 8);
    const std::size_t n = scene.triangles.size();
    agglo::ClusterTree chain; // ((((0 1) 2) 3) ...): depth N - 1; nodes 0..N-1 are the leaves
    chain.nodes.resize(2 * n - 1);
    chain.nodes[n].left = 0;
    chain.nodes[n].right = 1;
    for (std::size_t i = 2; i < n; ++i) {
        chain.nodes[n + i - 1].left = agglo::NodeIndex(n + i - 2);
        chain.nodes[n + i - 1].right = agglo::NodeIndex(i);
    }
    const agglo::RayBvh bvh(chain, scene.triangles);
    agglo::TraversalCounters counters;
    for (const Ray& ray : random_rays(300, 9, scene))
        REQUIRE(same_hit(bvh.closest_hit(ray, counters), agglo::closest_hit_brute_force(scene.triangles, ray)));
}

TEST_CASE("render: leaves of several triangles find brute force's closest hit and the same image") {
    const agglo::Scene scene = test_scene(1500, 22);
    const std::vector<agglo::Box> boxes = agglo::triangle_boxes(scene.triangles);
    const std::vector<Ray> rays = random_rays(1000, 5, scene);
    agglo::RenderSettings settings;
    settings.width = 32;
    settings.height = 24;
    for (const BuilderKind builder : {BuilderKind::local, BuilderKind::binned_sah}) {
        CAPTURE(std::string(agglo::name_of(builder)));
        const agglo::ClusterTree tree = tree_of(builder, scene);
        const agglo::RayBvh single(tree, scene.triangles);
        settings.camera = agglo::default_camera(single.bounds());
        settings.light = agglo::default_light(single.bounds());
        const agglo::RenderResult reference = agglo::render(single, settings);
        // sah_cost's constants, and a costlier traversal that collapses more.
        for (const double traversal : {0.5, 2.0}) {
            CAPTURE(traversal);
            const agglo::LeafCollapse leaves = agglo::collapse_leaves(tree, boxes, {8, traversal, 1.0});
            REQUIRE(leaves.leaf_count < scene.triangles.size()); // some leaf holds several
            const agglo::RayBvh bvh(tree, scene.triangles, leaves);
            CHECK(bvh.node_count() == 2 * leaves.leaf_count - 1);
            agglo::TraversalCounters counters;
            for (std::size_t r = 0; r < rays.size(); ++r) {
                CAPTURE(r);
                const RayHit expected = agglo::closest_hit_brute_force(scene.triangles, rays[r]);
                REQUIRE(same_hit(bvh.closest_hit(rays[r], counters), expected));
                REQUIRE(bvh.any_hit(rays[r], counters) == expected.found());
            }
            const agglo::RenderResult image = agglo::render(bvh, settings);
            CHECK(agglo::image_hash(image) == agglo::image_hash(reference));
            REQUIRE(image.primary_hits.size() == reference.primary_hits.size());
            for (std::size_t p = 0; p < image.primary_hits.size(); ++p)
                REQUIRE(same_hit(image.primary_hits[p], reference.primary_hits[p]));
            // Fewer nodes to visit, more triangles tested per visit.
            CHECK(image.eye.nodes_visited < reference.eye.nodes_visited);
            CHECK(image.eye.triangle_tests >= reference.eye.triangle_tests);
        }
    }
    agglo::LeafCollapse wrong = agglo::collapse_leaves(tree_of(BuilderKind::local, scene), boxes);
    wrong.leaf_root.pop_back();
    CHECK_THROWS_WITH_AS(agglo::RayBvh(tree_of(BuilderKind::local, scene), scene.triangles, wrong),
                         doctest::Contains("the leaf collapse has"), agglo::InputError);
}

TEST_CASE("render: split_bounds holds each side's part of the triangle, and no more than its box") {
    agglo::test::Rng rng(31);
    for (int trial = 0; trial < 2000; ++trial) {
        const agglo::Triangle t{random_point(rng, -2, 2), random_point(rng, -2, 2), random_point(rng, -2, 2)};
        const agglo::Box whole = agglo::bounds(t);
        const int axis = int(rng.below(3));
        const float position = whole.lower[axis] + float(rng.uniform()) * (whole.upper[axis] - whole.lower[axis]);
        const auto [left, right] = agglo::split_bounds(t, whole, axis, position);
        CAPTURE(trial);
        for (const agglo::Box& side : {left, right}) {
            if (side.lower.x > side.upper.x) continue; // empty
            CHECK(glm::all(glm::greaterThanEqual(side.lower, whole.lower)));
            CHECK(glm::all(glm::lessThanEqual(side.upper, whole.upper)));
        }
        CHECK(left.upper[axis] <= position);
        CHECK(right.lower[axis] >= position);
        // Points of the triangle, and its vertices: each in the box of its side.
        for (int k = 0; k < 40; ++k) {
            double u = rng.uniform(), v = rng.uniform();
            if (u + v > 1) u = 1 - u, v = 1 - v;
            const glm::dvec3 exact = k < 3 ? glm::dvec3(k == 0   ? t.a
                                                        : k == 1 ? t.b
                                                                 : t.c)
                                           : glm::dvec3(t.a) + u * (glm::dvec3(t.b) - glm::dvec3(t.a)) +
                                                 v * (glm::dvec3(t.c) - glm::dvec3(t.a));
            // Rounding is monotone: a point inside a box of floats rounds to one inside it.
            const glm::vec3 p(exact);
            auto inside = [&p](const agglo::Box& box) {
                return glm::all(glm::lessThanEqual(box.lower, p)) && glm::all(glm::lessThanEqual(p, box.upper));
            };
            if (exact[axis] <= double(position)) CHECK(inside(left));
            if (exact[axis] >= double(position)) CHECK(inside(right));
        }
    }
    // A plane beside the triangle: one side is empty.
    const agglo::Triangle t{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const auto [left, right] = agglo::split_bounds(t, agglo::bounds(t), 0, 2.0f);
    CHECK(left.lower == agglo::bounds(t).lower);
    CHECK(right.lower.x > right.upper.x);
}

TEST_CASE("render: a BVH over split references finds brute force's closest hit and the same image") {
    const agglo::Scene scene = test_scene(800, 23);
    // Each triangle split once at the middle of its box's longest axis, as a spatial-split
    // builder would: the copies keep the triangles' order.
    std::vector<agglo::Triangle> copies;
    std::vector<agglo::Box> pieces;
    std::vector<std::uint32_t> source;
    for (std::uint32_t i = 0; i < scene.triangles.size(); ++i) {
        const agglo::Box whole = agglo::bounds(scene.triangles[i]);
        const int axis = int(agglo::longest_axis(whole));
        const float middle = 0.5f * (whole.lower[axis] + whole.upper[axis]);
        const auto [left, right] = agglo::split_bounds(scene.triangles[i], whole, axis, middle);
        for (const agglo::Box& piece : {left, right}) {
            if (piece.lower.x > piece.upper.x) continue;
            copies.push_back(scene.triangles[i]);
            pieces.push_back(piece);
            source.push_back(i);
        }
    }
    REQUIRE(copies.size() > scene.triangles.size());
    const agglo::ClusterTree tree = agglo::build_boxes(BuilderKind::local, agglo::BoxMetric::area, pieces);
    const agglo::RayBvh bvh(tree, copies, pieces);
    agglo::TraversalCounters counters;
    for (const Ray& ray : random_rays(1000, 6, scene)) {
        const RayHit expected = agglo::closest_hit_brute_force(scene.triangles, ray);
        RayHit got = bvh.closest_hit(ray, counters);
        if (got.found()) got.triangle = source[got.triangle];
        REQUIRE(same_hit(got, expected));
        REQUIRE(bvh.any_hit(ray, counters) == expected.found());
    }
    agglo::RenderSettings settings;
    settings.width = 32;
    settings.height = 24;
    const agglo::RayBvh single(tree_of(BuilderKind::local, scene), scene.triangles);
    settings.camera = agglo::default_camera(single.bounds());
    settings.light = agglo::default_light(single.bounds());
    CHECK(agglo::image_hash(agglo::render(bvh, settings)) == agglo::image_hash(agglo::render(single, settings)));
    // Boxes that do not fit.
    std::vector<agglo::Box> outside = pieces;
    outside[5].upper.x += 1.0f;
    CHECK_THROWS_WITH_AS(agglo::RayBvh(tree, copies, outside), "element 5: leaf box reaches outside its triangle's box",
                         agglo::InputError);
    CHECK_THROWS_WITH_AS(agglo::RayBvh(tree, copies, std::span(pieces).first(3)), doctest::Contains("3 leaf boxes for"),
                         agglo::InputError);
}

TEST_CASE("render: every BVH and every thread count give the same image") {
    const agglo::Scene scene = test_scene(250, 3);
    agglo::RenderSettings settings;
    settings.width = 48;
    settings.height = 36;
    settings.samples_per_pixel = 2;
    settings.tile_size = 8;
    const agglo::RayBvh reference_bvh(tree_of(BuilderKind::heap, scene), scene.triangles);
    settings.camera = agglo::default_camera(reference_bvh.bounds());
    settings.light = agglo::default_light(reference_bvh.bounds());
    const agglo::RenderResult reference = agglo::render(reference_bvh, settings);
    REQUIRE(reference.rgb.size() == 48u * 36u * 3u);
    CHECK(reference.eye.rays == 48u * 36u * 2u);
    CHECK(reference.shadow.rays > 0);
    std::size_t primary_hits = 0;
    for (const RayHit& hit : reference.primary_hits) primary_hits += hit.found() ? 1 : 0;
    CHECK(primary_hits > reference.primary_hits.size() / 2);

    for (const BuilderKind builder : all_builders) {
        CAPTURE(std::string(agglo::name_of(builder)));
        const agglo::RayBvh bvh(tree_of(builder, scene), scene.triangles);
        // Raise TBB's default worker limit (cores - 1), so three threads are three even on two cores.
        const tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 3);
        for (int threads : {1, 2, 3}) {
            CAPTURE(threads);
            tbb::task_arena arena(threads);
            std::size_t progress_calls = 0, last_done = 0;
            agglo::RenderSettings with_progress = settings;
            with_progress.progress = [&](std::size_t done, std::size_t total) {
                ++progress_calls;
                last_done = std::max(last_done, done);
                CHECK(total == 6u * 5u);
            };
            agglo::RenderResult image;
            arena.execute([&] { image = agglo::render(bvh, with_progress); });
            CHECK(image.rgb == reference.rgb);
            CHECK(agglo::image_hash(image) == agglo::image_hash(reference));
            REQUIRE(image.primary_hits.size() == reference.primary_hits.size());
            for (std::size_t p = 0; p < image.primary_hits.size(); ++p)
                REQUIRE(same_hit(image.primary_hits[p], reference.primary_hits[p]));
            CHECK(image.shadow.rays == reference.shadow.rays); // same hits, same lit points
            CHECK(progress_calls == 30u);
            CHECK(last_done == 30u);
        }
    }
}

TEST_CASE("render: counters do not depend on the thread count") {
    const agglo::Scene scene = agglo::random_triangles(2000, 5);
    const agglo::RayBvh bvh(tree_of(BuilderKind::binned_sah, scene), scene.triangles);
    agglo::RenderSettings settings;
    settings.width = 40;
    settings.height = 30;
    settings.camera = agglo::default_camera(bvh.bounds());
    settings.light = agglo::default_light(bvh.bounds());
    const agglo::RenderResult one = agglo::render(bvh, settings);
    tbb::task_arena arena(3);
    agglo::RenderResult three;
    arena.execute([&] { three = agglo::render(bvh, settings); });
    CHECK(one.eye.nodes_visited == three.eye.nodes_visited);
    CHECK(one.eye.triangle_tests == three.eye.triangle_tests);
    CHECK(one.shadow.nodes_visited == three.shadow.nodes_visited);
    CHECK(one.shadow.triangle_tests == three.shadow.triangle_tests);
}

TEST_CASE("render: bad input is an InputError saying what is wrong") {
    const agglo::Scene scene = agglo::random_triangles(10, 1);
    const agglo::ClusterTree tree = tree_of(BuilderKind::heap, scene);
    CHECK_THROWS_WITH_AS(agglo::RayBvh(tree, std::span(scene.triangles).first(9)),
                         doctest::Contains("not a cluster tree over 9 triangles"), agglo::InputError);
    CHECK_THROWS_AS(agglo::RayBvh(agglo::ClusterTree{}, {}), agglo::InputError);
    std::vector<agglo::Triangle> bad = scene.triangles;
    bad[7].b.z = std::numeric_limits<float>::infinity();
    CHECK_THROWS_WITH_AS(agglo::RayBvh(tree, bad), "element 7: triangle has a non-finite vertex", agglo::InputError);

    const agglo::RayBvh bvh(tree, scene.triangles);
    agglo::RenderSettings settings;
    settings.width = 0;
    CHECK_THROWS_WITH_AS((void)agglo::render(bvh, settings), doctest::Contains("must be at least 1 x 1"),
                         agglo::InputError);
    settings.width = 4;
    settings.samples_per_pixel = 0;
    CHECK_THROWS_AS((void)agglo::render(bvh, settings), agglo::InputError);
}

TEST_CASE("render: the default view is inside a closed scene and outside an object") {
    const auto inside = [](const glm::vec3& p, const agglo::Box& b) {
        return p.x >= b.lower.x && p.x <= b.upper.x && p.y >= b.lower.y && p.y <= b.upper.y && p.z >= b.lower.z &&
               p.z <= b.upper.z;
    };
    const agglo::Scene room = agglo::default_scene(); // a closed room
    const agglo::RayBvh room_bvh(tree_of(BuilderKind::local, room), room.triangles);
    const agglo::View room_view = agglo::default_view(room_bvh);
    CHECK(inside(room_view.camera.eye, room_bvh.bounds()));
    CHECK(room_view.camera.eye == agglo::default_camera(room_bvh.bounds()).eye);

    // One open tetrahedron-like cluster of triangles: an object, seen from outside its bounds.
    agglo::Scene object;
    object.triangles = {
        {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}}};
    const agglo::RayBvh object_bvh(tree_of(BuilderKind::local, object), object.triangles);
    const agglo::View object_view = agglo::default_view(object_bvh);
    CHECK_FALSE(inside(object_view.camera.eye, object_bvh.bounds()));
    CHECK_FALSE(inside(object_view.light, object_bvh.bounds()));
    // It looks at the object: the centre ray hits it.
    agglo::Ray centre_ray;
    centre_ray.origin = object_view.camera.eye;
    centre_ray.direction = object_view.camera.target - object_view.camera.eye;
    agglo::TraversalCounters counters;
    CHECK(object_bvh.closest_hit(centre_ray, counters).found());
}
