// The SAOH light tree: valid trees whose annotated bounds and cones hold their lights, the same
// bits for every thread count, refused input, degenerate sets, and its SAOH cost against the
// middle splits'.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/light.hpp>
#include <agglo/dissimilarity/light_cluster.hpp>
#include <agglo/divisive/middle_split.hpp>
#include <agglo/lightcuts/light_tree.hpp>
#include <agglo/lightcuts/saoh_builder.hpp>
#include <agglo/runtime/light_tree.hpp>

#include "builders.hpp"
#include "generators.hpp"

#include <doctest/doctest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <span>
#include <string>
#include <vector>

using namespace agglo;

namespace {

constexpr double pi = std::numbers::pi;

/// The lights below each node, from the leaves up.
std::vector<std::vector<std::uint32_t>> members_of(const ClusterTree& tree) {
    const std::size_t n = tree.element_count();
    std::vector<std::vector<std::uint32_t>> members(tree.nodes.size());
    for (std::size_t i = 0; i < n; ++i) members[i] = {std::uint32_t(i)};
    for (std::size_t i = n; i < tree.nodes.size(); ++i) {
        members[i] = members[tree.nodes[i].left];
        const auto& right = members[tree.nodes[i].right];
        members[i].insert(members[i].end(), right.begin(), right.end());
    }
    return members;
}

double angle_between(const glm::vec3& a, const glm::vec3& b) {
    const glm::dvec3 x = glm::normalize(glm::dvec3(a)), y = glm::normalize(glm::dvec3(b));
    return std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y));
}

/// Checks that `tree` is a valid tree over `lights` holding each light once, and that its
/// LightTree's boxes and cones hold the lights below each node.
template <class Light>
void check_tree(const ClusterTree& tree, const std::vector<Light>& lights) {
    REQUIRE(validate(tree, lights.size(), true).problem == "");
    const auto members = members_of(tree);
    std::vector<std::uint32_t> all = members[tree.root()];
    std::sort(all.begin(), all.end());
    std::vector<std::uint32_t> expected(lights.size());
    std::iota(expected.begin(), expected.end(), 0u);
    CHECK(all == expected);
    const LightTree<Light> light_tree = make_light_tree(tree, std::span<const Light>(lights));
    int outside = 0;
    for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
        const auto& node = light_tree.nodes[i];
        for (const std::uint32_t e : members[i]) {
            const glm::vec3 p = lights[e].position;
            outside += !(glm::all(glm::lessThanEqual(node.position.lower, p)) &&
                         glm::all(glm::lessThanEqual(p, node.position.upper)));
            if constexpr (LightTree<Light>::oriented)
                outside += angle_between(lights[e].direction, node.cone.axis) > node.cone.half_angle + 1e-4;
        }
    }
    CHECK(outside == 0);
}

/// The SAOH cost of a light tree: power x M_Omega x surface area summed over the internal nodes
/// (the quantity each split minimises locally, without pbrt-v4's axis regularisation).
template <class Light>
double saoh_cost(const LightTree<Light>& tree) {
    double total = 0;
    for (const auto& node : tree.nodes) {
        if (node.is_leaf()) continue;
        double power = 0;
        for (const float c : node.intensity) power += double(c);
        double measure = 4 * pi;
        if constexpr (LightTree<Light>::oriented) measure = orientation_measure(double(node.cone.half_angle), pi / 2);
        total += power * measure * surface_area(node.position);
    }
    return total;
}

template <class Light>
double saoh_cost(const ClusterTree& tree, const std::vector<Light>& lights) {
    return saoh_cost(make_light_tree(tree, std::span<const Light>(lights)));
}

template <class Light>
ClusterTree saoh(const std::vector<Light>& lights, std::size_t grain = 4096) {
    SaohLightBuilder::Config config;
    config.grain = grain;
    return SaohLightBuilder::build(std::span<const Light>(lights), config);
}

template <class Light>
ClusterTree middle_split(const std::vector<Light>& lights, std::size_t key_axes) {
    MiddleSplitBuilder::Config config;
    config.key_axes = key_axes;
    return MiddleSplitBuilder::build<LightCluster<Light>>(lights, {}, config);
}

} // namespace

TEST_CASE("saoh light tree: the orientation measure of the paper's cases") {
    CHECK(orientation_measure(0, pi / 2) == doctest::Approx(pi));      // one cosine lobe
    CHECK(orientation_measure(pi, pi / 2) == doctest::Approx(4 * pi)); // every direction
    // Normals over a hemisphere: the lobe's half about the axis, 2 pi, and the band beyond.
    CHECK(orientation_measure(pi / 2, pi / 2) == doctest::Approx(2 * pi + pi * pi / 2));
    // Wider cones measure more.
    for (double theta = 0; theta + 0.1 <= pi; theta += 0.1)
        CHECK(orientation_measure(theta, pi / 2) <= orientation_measure(theta + 0.1, pi / 2) + 1e-12);
}

TEST_CASE("saoh light tree: valid trees of every light once, whose bounds and cones hold their lights") {
    for (const test::LightSet kind : test::all_light_sets) {
        CAPTURE(test::name(kind));
        for (const std::size_t grain : {std::size_t(16), std::size_t(4096)}) {
            CAPTURE(grain);
            const auto oriented = test::make_lights<OrientedLight<3>>(kind, 500, 41);
            check_tree(saoh(oriented, grain), oriented);
            const auto omni = test::make_lights<OmniLight<3>>(kind, 500, 42);
            check_tree(saoh(omni, grain), omni);
            const auto mono = test::make_lights<OmniLight<1>>(kind, 300, 43);
            check_tree(saoh(mono, grain), mono);
        }
    }
}

TEST_CASE("saoh light tree: the root splits two distant clumps apart, and the directions where they part") {
    std::vector<OmniLight<3>> clumps = test::make_lights<OmniLight<3>>(test::LightSet::uniform, 200, 44);
    for (std::size_t i = 0; i < clumps.size(); ++i)
        clumps[i].position = 0.01f * clumps[i].position + glm::vec3(i % 2 ? 5.0f : 0.0f, 0, 0);
    const ClusterTree tree = saoh(clumps);
    const auto members = members_of(tree);
    for (const NodeIndex child : {tree.nodes[tree.root()].left, tree.nodes[tree.root()].right}) {
        const auto& side = members[child];
        CHECK(side.size() == 100);
        CHECK(std::all_of(side.begin(), side.end(), [&](std::uint32_t e) { return e % 2 == side[0] % 2; }));
    }
    // Lights facing up below y = 0.24 and down above y = 0.36, the box longest along x: a middle
    // split cuts x, SAOH the narrower y, where the cones close (Kr = 1 / 0.6 does not outweigh
    // that).
    auto facing = test::make_lights<OrientedLight<3>>(test::LightSet::uniform, 400, 45);
    for (auto& light : facing) {
        const bool up = light.position.y < 0.5f;
        light.position.y = up ? 0.48f * light.position.y : 0.6f - 0.48f * (1.0f - light.position.y);
        light.direction = {0, 0, up ? 1.0f : -1.0f};
    }
    const ClusterTree by_direction = saoh(facing);
    const auto facing_members = members_of(by_direction);
    for (const NodeIndex child :
         {by_direction.nodes[by_direction.root()].left, by_direction.nodes[by_direction.root()].right}) {
        const auto& side = facing_members[child];
        CHECK(std::all_of(side.begin(), side.end(),
                          [&](std::uint32_t e) { return facing[e].direction == facing[side[0]].direction; }));
    }
    CHECK(saoh_cost(by_direction, facing) < saoh_cost(middle_split(facing, 3), facing));
}

TEST_CASE("saoh light tree: the same bits at 1, 2, 3 and 8 threads") {
    for (const test::LightSet kind : {test::LightSet::uniform, test::LightSet::clumps, test::LightSet::opposite}) {
        CAPTURE(test::name(kind));
        const auto oriented = test::make_lights<OrientedLight<3>>(kind, 6000, 51);
        const auto omni = test::make_lights<OmniLight<1>>(kind, 6000, 52);
        for (const std::size_t grain : {std::size_t(64), std::size_t(4096)}) {
            CAPTURE(grain);
            const ClusterTree first = test::in_arena(1, [&] { return saoh(oriented, grain); });
            const ClusterTree first_omni = test::in_arena(1, [&] { return saoh(omni, grain); });
            for (const int threads : {2, 3, 8}) {
                CAPTURE(threads);
                CHECK(bitwise_equal(test::in_arena(threads, [&] { return saoh(oriented, grain); }), first));
                CHECK(bitwise_equal(test::in_arena(threads, [&] { return saoh(omni, grain); }), first_omni));
            }
        }
    }
}

TEST_CASE("saoh light tree: bad input is refused, naming the light and the field") {
    auto lights = test::make_lights<OrientedLight<3>>(test::LightSet::uniform, 50, 61);
    const auto refused = [](const std::vector<OrientedLight<3>>& set) {
        return SaohLightBuilder::build(std::span<const OrientedLight<3>>(set));
    };
    auto bad = lights;
    bad[7].position.y = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_WITH_AS((void)refused(bad), "element 7: position.y is NaN", InputError);
    bad = lights;
    bad[3].intensity[2] = std::numeric_limits<float>::infinity();
    CHECK_THROWS_WITH_AS((void)refused(bad), "element 3: intensity.b is infinite", InputError);
    bad = lights;
    bad[11].intensity[0] = -1.0f;
    CHECK_THROWS_WITH_AS((void)refused(bad), doctest::Contains("element 11: intensity.r = -1"), InputError);
    bad = lights;
    bad[19].direction = glm::vec3(0.0f);
    CHECK_THROWS_WITH_AS((void)refused(bad), "element 19: direction is the zero vector", InputError);
    bad = lights;
    bad[23].direction.z = std::numeric_limits<float>::infinity();
    CHECK_THROWS_WITH_AS((void)refused(bad), "element 23: direction.z is infinite", InputError);
    CHECK_THROWS_WITH_AS((void)refused({}), doctest::Contains("empty input"), InputError);
    std::vector<OmniLight<1>> omni(5);
    omni[4].position.x = -std::numeric_limits<float>::infinity();
    CHECK_THROWS_WITH_AS((void)SaohLightBuilder::build(std::span<const OmniLight<1>>(omni)),
                         "element 4: position.x is infinite", InputError);
    for (const std::size_t buckets : {std::size_t(0), std::size_t(1), std::size_t(1025)}) {
        SaohLightBuilder::Config config;
        config.buckets = buckets;
        CHECK_THROWS_WITH_AS((void)SaohLightBuilder::build(std::span<const OrientedLight<3>>(lights), config),
                             doctest::Contains("is not from 2 to 1024"), InputError);
    }
}

TEST_CASE("saoh light tree: degenerate sets terminate with valid trees") {
    for (const std::size_t n : {std::size_t(1), std::size_t(2), std::size_t(3), std::size_t(200)}) {
        CAPTURE(n);
        auto lights = test::make_lights<OrientedLight<3>>(test::LightSet::uniform, n, 71);
        check_tree(saoh(lights), lights);
        auto one_point = lights; // every light at one point, directions apart
        for (auto& light : one_point) light.position = {0.5f, -2.0f, 3.0f};
        check_tree(saoh(one_point), one_point);
        for (auto& light : one_point) light.direction = {0.0f, -3.0f, 0.0f}; // and one direction too
        check_tree(saoh(one_point), one_point);
        auto one_direction = lights;
        for (auto& light : one_direction) light.direction = {1.0f, 1.0f, 0.0f};
        check_tree(saoh(one_direction), one_direction);
        auto dark = lights; // zero power: every cost 0, the imbalance decides
        for (auto& light : dark) light.intensity = {0, 0, 0};
        check_tree(saoh(dark), dark);
        auto line = lights; // zero area: likewise
        for (auto& light : line) light.position = {light.position.x, 0.0f, 0.0f};
        const ClusterTree on_line = saoh(line);
        check_tree(on_line, line);
        if (n == 200) CHECK(max_depth(on_line) < 40);
        std::vector<OmniLight<1>> omni(n);
        check_tree(saoh(omni), omni);
    }
    std::vector<OrientedLight<3>> huge(64);
    for (std::size_t i = 0; i < huge.size(); ++i) // centroid extents that overflow a float
        huge[i].position = glm::vec3(i % 2 ? 3e38f : -3e38f, float(i), 0.0f);
    check_tree(saoh(huge), huge);
}

TEST_CASE("saoh light tree: its SAOH cost is below the middle splits' on random sets") {
    // A greedy top-down heuristic promises nothing for the whole tree, but on these sets it
    // holds set by set: within 1e-6 of the cost, since on clumped sets both trees may split the
    // clumps alike and differ by 1e-7 only, which another libm's last bits could tip. The sum
    // over every set is the firmer claim. Not the `opposite` sets, whose directions alternate
    // light by light in space: SAOH buckets positions only, as pbrt-v4 does, so it cannot part
    // them, and the 6-D middle split can (DESIGN.md, "The SAOH light tree").
    double ratio_sum = 0;
    int sets = 0;
    const auto compare = [&](double saoh_cost, double middle_cost) {
        CHECK(saoh_cost <= middle_cost * (1 + 1e-6));
        ratio_sum += saoh_cost / middle_cost;
        ++sets;
    };
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
        for (const test::LightSet kind : {test::LightSet::uniform, test::LightSet::clumps,
                                          test::LightSet::extreme_intensity, test::LightSet::same_direction}) {
            CAPTURE(seed);
            CAPTURE(test::name(kind));
            const std::size_t n = 200 + 150 * seed;
            const auto oriented = test::make_lights<OrientedLight<3>>(kind, n, seed);
            const double oriented_saoh = saoh_cost(saoh(oriented), oriented);
            compare(oriented_saoh, saoh_cost(middle_split(oriented, 3), oriented));
            compare(oriented_saoh, saoh_cost(middle_split(oriented, 6), oriented));
            const auto omni = test::make_lights<OmniLight<3>>(kind, n, seed + 100);
            compare(saoh_cost(saoh(omni), omni), saoh_cost(middle_split(omni, 3), omni));
        }
    }
    MESSAGE("SAOH cost over the middle split's, mean of " << sets << " sets: " << ratio_sum / sets);
    CHECK(ratio_sum < 0.95 * sets);
}

TEST_CASE("light trees by name: saoh is SaohLightBuilder's tree over the scaled lights") {
    const auto lights = in_scene_units(test::make_lights<OrientedLight<3>>(test::LightSet::clumps, 300, 81), 1.0);
    const std::span<const OrientedLight<3>> span(lights);
    CHECK(bitwise_equal(build_light_tree({LightTreeKind::saoh}, span), SaohLightBuilder::build(span)));
    std::vector<OmniLight<3>> omni(lights.size());
    for (std::size_t i = 0; i < lights.size(); ++i) {
        omni[i].position = lights[i].position;
        omni[i].intensity = lights[i].intensity;
    }
    const std::span<const OmniLight<3>> omni_span(omni);
    CHECK(bitwise_equal(build_light_tree({LightTreeKind::saoh}, omni_span), SaohLightBuilder::build(omni_span)));
    CHECK(parse_light_tree("saoh") == LightTreeKind::saoh);
    CHECK(name_of(LightTreeKind::saoh) == "saoh");
    CHECK_THROWS_WITH_AS((void)parse_light_tree("sah"), doctest::Contains("divisive6d or saoh"), InputError);
}
