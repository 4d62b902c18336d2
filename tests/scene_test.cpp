// The scene generators: deterministic, pinned bit for bit, errors naming the bad part of a
// spec; and the boxes of a scene's triangles.

#include "input_error.hpp"

#include <agglo/core/hash.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>

#include <doctest/doctest.h>
#include <glm/geometric.hpp>

#include <cstdint>
#include <string>

namespace {

std::string scene_error(const std::string& spec) {
    return agglo::test::input_error([&] { return agglo::make_scene(spec); });
}

/// FNV-1a over the bit patterns of every vertex coordinate: pins a generator's exact output.
std::uint64_t triangle_bits_hash(const agglo::Scene& scene) {
    agglo::Fnv1a64 hash;
    for (const agglo::Triangle& t : scene.triangles)
        for (const glm::vec3& v : {t.a, t.b, t.c}) hash.add(v.x).add(v.y).add(v.z);
    return hash.value();
}

bool same_triangles(const agglo::Scene& x, const agglo::Scene& y) {
    return triangle_bits_hash(x) == triangle_bits_hash(y) && x.triangles.size() == y.triangles.size();
}

} // namespace

TEST_CASE("scene: make_scene errors name the bad part") {
    agglo::test::check_errors(
        {
            {"random:abc", "scene 'random:abc': N 'abc' is not a positive integer"},
            {"random:0", "scene 'random:0': N '0' is not a positive integer"},
            {"random:-5", "scene 'random:-5': N '-5' is not a positive integer"},
            {"random:10:x", "scene 'random:10:x': SEED 'x' is not an unsigned 64-bit integer"},
            {"random:10:1:2", "scene 'random:10:1:2': unexpected extra field '2'"},
            {"random", "scene 'random': missing N (expected random:N[:SEED])"},
            {"grid:", "scene 'grid:': N '' is not a positive integer"},
            {"grid:4:4", "scene 'grid:4:4': unexpected extra field '4' (expected grid:N)"},
            {"grid:200000000", "scene 'grid:200000000': N 200000000 exceeds the limit of 100000000 triangles"},
            {"default:1", "scene 'default:1': 'default' takes no parameters"},
            {"", "scene '': unknown scene '' (expected default, random:N[:SEED] or grid:N)"},
            {"cornell", "scene 'cornell': unknown scene 'cornell' (expected default, random:N[:SEED] or grid:N)"},
        },
        scene_error);
}

TEST_CASE("scene: generators are deterministic and pinned") {
    const agglo::Scene random = agglo::make_scene("random:1000:5");
    CHECK(random.triangles.size() == 1000);
    CHECK(same_triangles(random, agglo::random_triangles(1000, 5)));
    CHECK(!same_triangles(random, agglo::random_triangles(1000, 6)));
    CHECK(same_triangles(agglo::make_scene("random:1000"), agglo::random_triangles(1000, 1)));
    // Bit patterns pinned: a change of generator or float mapping shows up here on any platform.
    CHECK(triangle_bits_hash(random) == 0xd05eeda137e05db7ull);
    CHECK(triangle_bits_hash(agglo::make_scene("grid:1000")) == 0x78b6b691b5331535ull);

    for (const agglo::Triangle& t : random.triangles)
        for (const glm::vec3& v : {t.a, t.b, t.c})
            for (int k = 0; k < 3; ++k) REQUIRE((v[k] >= 0.0f && v[k] <= 1.0f));
    // Edges shrink with the count so a million triangles stay about as sparse as ten thousand.
    const std::vector<agglo::Box> small = agglo::triangle_boxes(agglo::random_triangles(100, 3).triangles);
    const std::vector<agglo::Box> large = agglo::triangle_boxes(agglo::random_triangles(1'000'000, 3).triangles);
    auto widest = [](const std::vector<agglo::Box>& boxes) {
        float w = 0;
        for (const agglo::Box& b : boxes)
            w = std::max({w, b.upper.x - b.lower.x, b.upper.y - b.lower.y, b.upper.z - b.lower.z});
        return w;
    };
    CHECK(widest(small) <= 0.06f);
    CHECK(widest(large) <= 0.06f * 0.22f);

    const agglo::Scene grid = agglo::make_scene("grid:1000");
    REQUIRE(grid.triangles.size() == 1000);
    for (const agglo::Box& box : agglo::triangle_boxes(grid.triangles)) {
        const glm::vec3 extent = box.upper - box.lower;
        CHECK(extent.x + extent.y + extent.z == 2.0f); // unit legs along two axes
        CHECK(box.lower == glm::floor(box.lower));     // integer coordinates
    }

    const agglo::Scene room = agglo::default_scene();
    CHECK(room.triangles.size() >= 30'000);
    CHECK(room.triangles.size() <= 60'000);
    CHECK(same_triangles(room, agglo::make_scene("default")));
    for (const agglo::Triangle& t : room.triangles) {
        const glm::vec3 normal = glm::cross(t.b - t.a, t.c - t.a);
        REQUIRE(glm::dot(normal, normal) > 0.0f); // no degenerate triangle
    }
}

TEST_CASE("scene: triangle_boxes bounds each triangle") {
    const agglo::Triangle t{{1, 5, -2}, {3, 0, 4}, {2, 2, 2}};
    const std::vector<agglo::Box> boxes = agglo::triangle_boxes(std::span(&t, 1));
    REQUIRE(boxes.size() == 1);
    CHECK(boxes[0] == agglo::Box{{1, 0, -2}, {3, 5, 4}});
}
