// Light trees and Lightcuts: the divisive middle-split trees, cone unions, the annotated light
// tree, and Lightcuts images against the reference that sums every light.

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/dissimilarity/light_cluster.hpp>
#include <agglo/divisive/binned_sah.hpp>
#include <agglo/divisive/middle_split.hpp>
#include <agglo/lightcuts/light_sets.hpp>
#include <agglo/lightcuts/light_tree.hpp>
#include <agglo/lightcuts/lightcuts.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/runtime/light_tree.hpp>
#include <agglo/scene/scene.hpp>

#include "generators.hpp"

#include <doctest/doctest.h>
#include <tbb/task_arena.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <vector>

using namespace agglo;

namespace {

using Oriented = LightCluster<OrientedLight<3>>;

/// A closed unit room (floor y = 0) with a box standing on the floor, each face two triangles.
std::vector<Triangle> room_with_box() {
    std::vector<Triangle> triangles;
    const auto quad = [&](glm::vec3 o, glm::vec3 u, glm::vec3 v) {
        triangles.push_back({o, o + u, o + u + v});
        triangles.push_back({o, o + u + v, o + v});
    };
    const auto cuboid = [&](glm::vec3 lo, glm::vec3 hi) {
        const glm::vec3 e = hi - lo;
        quad(lo, {e.x, 0, 0}, {0, 0, e.z});
        quad({lo.x, hi.y, lo.z}, {e.x, 0, 0}, {0, 0, e.z});
        quad(lo, {0, e.y, 0}, {0, 0, e.z});
        quad({hi.x, lo.y, lo.z}, {0, e.y, 0}, {0, 0, e.z});
        quad(lo, {e.x, 0, 0}, {0, e.y, 0});
        quad({lo.x, lo.y, hi.z}, {e.x, 0, 0}, {0, e.y, 0});
    };
    cuboid({0, 0, 0}, {1, 1, 1});
    cuboid({0.35f, 0, 0.35f}, {0.6f, 0.4f, 0.6f});
    return triangles;
}

struct Room {
    std::vector<Triangle> triangles = room_with_box();
    RayBvh bvh{BinnedSahBuilder::build(triangle_boxes(triangles)), triangles};
    AreaLight light = area_light_facing(bvh.bounds(), {0.5f, 0.9f, 0.5f});
    LightcutsSettings settings = [] {
        LightcutsSettings s;
        s.width = 24;
        s.height = 18;
        s.camera = Camera{{0.9f, 0.8f, 0.95f}, {0.3f, 0.1f, 0.3f}, 60.0f, {0, 1, 0}};
        s.min_distance = 0.02f;
        return s;
    }();

    /// The area light's samples and instant-radiosity VPLs: the lights of a VPL render.
    [[nodiscard]] std::vector<OrientedLight<3>> lights(std::size_t direct, std::size_t indirect) const {
        std::vector<OrientedLight<3>> all = area_light_samples(light, direct, 5);
        const auto vpls = instant_radiosity(bvh, light, indirect, 7);
        all.insert(all.end(), vpls.begin(), vpls.end());
        return all;
    }
};

template <class Light>
LightTree<Light> agglomerative_tree(const std::vector<Light>& lights) {
    return make_light_tree(LocallyOrderedBuilder::build<LightCluster<Light>>(lights), std::span<const Light>(lights));
}

double mean(const std::vector<double>& values) {
    return values.empty() ? 0.0 : std::accumulate(values.begin(), values.end(), 0.0) / double(values.size());
}

std::vector<std::uint32_t> every_pixel(const LightcutsSettings& s) {
    std::vector<std::uint32_t> pixels(std::size_t(s.width * s.height));
    std::iota(pixels.begin(), pixels.end(), 0u);
    return pixels;
}

double angle_between(const glm::vec3& a, const glm::vec3& b) {
    const glm::dvec3 x = glm::normalize(glm::dvec3(a)), y = glm::normalize(glm::dvec3(b));
    return std::atan2(glm::length(glm::cross(x, y)), glm::dot(x, y));
}

} // namespace

TEST_CASE("middle split: valid trees split at the middle of the widest key axis, any thread count") {
    for (const test::LightSet kind : test::all_light_sets) {
        CAPTURE(test::name(kind));
        const auto lights = test::make_lights<OrientedLight<3>>(kind, 500, 11);
        for (const std::size_t axes : {std::size_t(3), std::size_t(6)}) {
            CAPTURE(axes);
            MiddleSplitBuilder::Config config;
            config.key_axes = axes;
            config.grain = 16;
            const ClusterTree tree = MiddleSplitBuilder::build<Oriented>(lights, {}, config);
            REQUIRE(validate(tree, lights.size(), true).problem == "");
            // Every split separates its children on some key axis, unless all keys coincide.
            std::vector<Oriented::Summary> summary(tree.nodes.size());
            std::vector<std::vector<std::uint32_t>> members(tree.nodes.size());
            for (std::size_t i = 0; i < lights.size(); ++i) {
                summary[i] = Oriented::leaf(lights[i]);
                members[i] = {std::uint32_t(i)};
            }
            int separated = 0, internal = 0;
            for (std::size_t i = lights.size(); i < tree.nodes.size(); ++i) {
                const ClusterNode& node = tree.nodes[i];
                members[i] = members[node.left];
                members[i].insert(members[i].end(), members[node.right].begin(), members[node.right].end());
                ++internal;
                for (std::size_t k = 0; k < axes; ++k) {
                    double left_max = -INFINITY, right_min = INFINITY;
                    for (const auto e : members[node.left])
                        left_max = std::max(left_max, Oriented::split_key(summary[e], k));
                    for (const auto e : members[node.right])
                        right_min = std::min(right_min, Oriented::key(summary[e], k));
                    if (left_max < right_min) {
                        ++separated;
                        break;
                    }
                }
            }
            if (kind != test::LightSet::coincident) CHECK(separated > internal / 2);
            for (const int threads : {2, 4}) {
                tbb::task_arena arena(threads);
                const ClusterTree again =
                    arena.execute([&] { return MiddleSplitBuilder::build<Oriented>(lights, {}, config); });
                CHECK(bitwise_equal(again, tree));
            }
        }
    }
}

TEST_CASE("middle split: 3D ignores directions, 6D does not, and bad input is named") {
    auto lights = test::make_lights<OrientedLight<3>>(test::LightSet::uniform, 400, 12);
    MiddleSplitBuilder::Config three;
    three.key_axes = 3;
    const ClusterTree by_position = MiddleSplitBuilder::build<Oriented>(lights, {}, three);
    const ClusterTree six = MiddleSplitBuilder::build<Oriented>(lights);
    auto turned = lights;
    for (auto& light : turned) light.direction = -light.direction + glm::vec3(0.3f, 0.0f, 0.0f);
    CHECK(identical(MiddleSplitBuilder::build<Oriented>(turned, {}, three), by_position));
    CHECK_FALSE(identical(MiddleSplitBuilder::build<Oriented>(turned), six));
    CHECK_FALSE(identical(six, by_position));

    MiddleSplitBuilder::Config seven;
    seven.key_axes = 7;
    CHECK_THROWS_WITH_AS((void)MiddleSplitBuilder::build<Oriented>(lights, {}, seven),
                         doctest::Contains("key_axes 7 is above the 6 axes"), InputError);
    lights[17].intensity[1] = -1.0f;
    CHECK_THROWS_WITH_AS((void)MiddleSplitBuilder::build<Oriented>(lights), doctest::Contains("element 17"),
                         InputError);
}

TEST_CASE("light trees by name: each kind and builder is its builder's tree, omni sets named") {
    const auto lights = in_scene_units(test::make_lights<OrientedLight<3>>(test::LightSet::clumps, 300, 5), 1.0);
    const std::span<const OrientedLight<3>> span(lights);
    MiddleSplitBuilder::Config three;
    three.key_axes = 3;
    CHECK(identical(build_light_tree({LightTreeKind::divisive3d}, span),
                    MiddleSplitBuilder::build<Oriented>(lights, {}, three)));
    CHECK(identical(build_light_tree({LightTreeKind::divisive6d}, span), MiddleSplitBuilder::build<Oriented>(lights)));
    const ClusterTree greedy = HeapBuilder::build<Oriented>(lights);
    for (const BuilderKind builder :
         {BuilderKind::naive, BuilderKind::heap, BuilderKind::local, BuilderKind::parallel}) {
        CHECK(identical(build_light_tree({LightTreeKind::agglomerative, builder}, span), greedy));
        // The work counters reach the chosen builder: every builder merges n - 1 times, and
        // all but the naive loop search a k-d tree.
        BuildStats stats;
        (void)build_light_tree({LightTreeKind::agglomerative, builder, false, &stats}, span);
        CHECK(stats.merges == lights.size() - 1);
        CHECK((stats.nodes_visited > 0) == (builder != BuilderKind::naive));
    }
    for (const LightTreeKind divisive : {LightTreeKind::divisive3d, LightTreeKind::divisive6d, LightTreeKind::saoh}) {
        BuildStats stats;
        (void)build_light_tree({divisive, BuilderKind::local, false, &stats}, span);
        CHECK(stats.merges == lights.size() - 1);
    }
    CHECK_THROWS_WITH_AS((void)build_light_tree({LightTreeKind::agglomerative, BuilderKind::ploc}, span),
                         doctest::Contains("the ploc builder does not build light trees"), InputError);

    std::vector<OmniLight<3>> omni(lights.size());
    for (std::size_t i = 0; i < lights.size(); ++i) {
        omni[i].position = lights[i].position;
        omni[i].intensity = lights[i].intensity;
    }
    const std::span<const OmniLight<3>> omni_span(omni);
    CHECK(identical(build_light_tree({LightTreeKind::agglomerative, BuilderKind::local, true}, omni_span),
                    build_light_tree({LightTreeKind::agglomerative}, omni_span)));
    CHECK_THROWS_WITH_AS((void)build_light_tree({LightTreeKind::divisive6d}, omni_span),
                         doctest::Contains("omni lights have none"), InputError);
    CHECK(parse_light_tree("divisive6d") == LightTreeKind::divisive6d);
    CHECK(name_of(LightTreeKind::divisive3d) == "divisive3d");
    CHECK_THROWS_WITH_AS((void)parse_light_tree("kd"), doctest::Contains("unknown tree 'kd'"), InputError);
}

TEST_CASE("cone union: holds both cones, the whole sphere for opposite directions") {
    test::Rng rng(21);
    const auto random_unit = [&] {
        glm::vec3 v;
        do v = {float(rng.uniform()) * 2 - 1, float(rng.uniform()) * 2 - 1, float(rng.uniform()) * 2 - 1};
        while (glm::dot(v, v) > 1 || glm::dot(v, v) < 1e-4f);
        return glm::normalize(v);
    };
    for (int trial = 0; trial < 2000; ++trial) {
        const DirectionCone a{random_unit(), float(rng.uniform() * (trial % 3 == 0 ? 0.01 : 1.5))};
        const DirectionCone b{random_unit(), float(rng.uniform() * 1.5)};
        const DirectionCone u = cone_union(a, b);
        CHECK(u.half_angle <= float(std::numbers::pi));
        // Each cone's axis and its edge farthest from the union's axis lie inside.
        for (const DirectionCone& c : {a, b})
            CHECK(angle_between(c.axis, u.axis) + c.half_angle <= u.half_angle + 1e-5);
        CHECK(u.half_angle <= std::max(a.half_angle, b.half_angle) + angle_between(a.axis, b.axis) + 1e-4);
    }
    const DirectionCone up{{0, 0, 1}, 0}, down{{0, 0, -1}, 0};
    CHECK(cone_union(up, down).half_angle == doctest::Approx(std::numbers::pi / 2).epsilon(1e-4));
    const DirectionCone hemisphere = cone_union(up, down);
    CHECK(std::abs(glm::dot(hemisphere.axis, up.axis)) < 1e-6f);
    CHECK(cone_union(DirectionCone{{0, 0, 1}, 2.0f}, DirectionCone{{0, 0, -1}, 1.2f}).half_angle ==
          float(std::numbers::pi));
}

TEST_CASE("light tree: boxes, cones and intensities hold their lights, representatives follow intensity") {
    for (const test::LightSet kind : test::all_light_sets) {
        CAPTURE(test::name(kind));
        const auto lights = test::make_lights<OrientedLight<3>>(kind, 300, 31);
        const ClusterTree tree = LocallyOrderedBuilder::build<Oriented>(lights);
        const LightTree<OrientedLight<3>> light_tree = make_light_tree(tree, std::span<const OrientedLight<3>>(lights));
        std::vector<std::vector<std::uint32_t>> members(tree.nodes.size());
        for (std::size_t i = 0; i < lights.size(); ++i) members[i] = {std::uint32_t(i)};
        for (std::size_t i = lights.size(); i < tree.nodes.size(); ++i) {
            members[i] = members[tree.nodes[i].left];
            members[i].insert(members[i].end(), members[tree.nodes[i].right].begin(),
                              members[tree.nodes[i].right].end());
        }
        int failures = 0;
        for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
            const auto& node = light_tree.nodes[i];
            double intensity = 0;
            for (const auto e : members[i]) {
                const glm::vec3 p = lights[e].position;
                failures += !(glm::all(glm::lessThanEqual(node.position.lower, p)) &&
                              glm::all(glm::lessThanEqual(p, node.position.upper)));
                failures += angle_between(lights[e].direction, node.cone.axis) > node.cone.half_angle + 1e-4;
                intensity += lights[e].intensity[0];
            }
            failures += std::find(members[i].begin(), members[i].end(), node.representative) == members[i].end();
            CHECK(double(node.intensity[0]) == doctest::Approx(intensity).epsilon(1e-5));
        }
        CHECK(failures == 0);
    }
    // The same clusters numbered otherwise (the heap builder merges in greedy order, the
    // locally-ordered one in chain order) or with every node's children swapped keep their
    // representatives: the draws follow the clusters, not the node ids.
    const auto lights = test::make_lights<OrientedLight<3>>(test::LightSet::clumps, 400, 32);
    const std::span<const OrientedLight<3>> span(lights);
    const ClusterTree sequential = LocallyOrderedBuilder::build<Oriented>(lights);
    const ClusterTree heap = HeapBuilder::build<Oriented>(lights);
    ClusterTree swapped = sequential;
    for (ClusterNode& node : swapped.nodes) std::swap(node.left, node.right);
    REQUIRE(identical(sequential, heap));
    REQUIRE_FALSE(bitwise_equal(sequential, heap)); // otherwise the checks below prove less
    const auto representatives = [&](const ClusterTree& tree) {
        const LightTree<OrientedLight<3>> annotated = make_light_tree(tree, span, 5);
        std::vector<std::uint32_t> smallest(tree.nodes.size()), size(tree.nodes.size(), 1);
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> by_cluster;
        for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
            smallest[i] = std::uint32_t(i);
            if (i >= lights.size()) {
                smallest[i] = std::min(smallest[tree.nodes[i].left], smallest[tree.nodes[i].right]);
                size[i] = size[tree.nodes[i].left] + size[tree.nodes[i].right];
            }
            by_cluster[{smallest[i], size[i]}] = annotated.nodes[i].representative;
        }
        return by_cluster;
    };
    CHECK(representatives(sequential) == representatives(heap));
    CHECK(representatives(sequential) == representatives(swapped));

    // Two lights of intensity 1 and 3: over many seeds the brighter one stands for the pair
    // about three times in four.
    std::vector<OmniLight<1>> pair(2);
    pair[0].intensity = {1.0f};
    pair[1] = {{1, 0, 0}, {3.0f}};
    const ClusterTree tree = LocallyOrderedBuilder::build<LightCluster<OmniLight<1>>>(pair);
    int brighter = 0;
    for (std::uint64_t seed = 0; seed < 4000; ++seed)
        brighter += make_light_tree(tree, std::span<const OmniLight<1>>(pair), seed).nodes[2].representative == 1;
    CHECK(brighter / 4000.0 == doctest::Approx(0.75).epsilon(0.04));
}

TEST_CASE("lightcuts: error ratio 0 sums every light, the reference's image") {
    const Room room;
    const auto lights = room.lights(16, 200);
    REQUIRE(lights.size() == 216);
    LightcutsSettings settings = room.settings;
    settings.error_ratio = 0;
    settings.max_cut = lights.size();
    const auto pixels = every_pixel(settings);
    const auto reference = reference_radiance(room.bvh, std::span<const OrientedLight<3>>(lights), settings, pixels);
    for (const auto& tree : {agglomerative_tree(lights), make_light_tree(MiddleSplitBuilder::build<Oriented>(lights),
                                                                         std::span<const OrientedLight<3>>(lights))}) {
        const LightcutsResult exact = render_lightcuts(room.bvh, tree, settings);
        const auto errors = relative_errors(exact.radiance, reference);
        CHECK(errors.size() > pixels.size() / 2);
        CHECK(*std::max_element(errors.begin(), errors.end()) < 1e-4);
        CHECK(exact.cuts_at_maximum == 0);
    }
}

TEST_CASE("lightcuts: within the error ratio of the reference, smaller cuts for looser ratios") {
    const Room room;
    const auto lights = room.lights(64, 2000);
    const auto pixels = every_pixel(room.settings);
    const auto reference =
        reference_radiance(room.bvh, std::span<const OrientedLight<3>>(lights), room.settings, pixels);
    const auto tree = agglomerative_tree(lights);
    double previous_cut = 0;
    for (const float ratio : {0.08f, 0.02f, 0.005f}) {
        CAPTURE(ratio);
        LightcutsSettings settings = room.settings;
        settings.error_ratio = ratio;
        const LightcutsResult image = render_lightcuts(room.bvh, tree, settings);
        const auto errors = relative_errors(image.radiance, reference);
        CHECK(mean(errors) <= ratio);
        CHECK(image.average_cut_size() > previous_cut);
        CHECK(image.average_cut_size() < double(lights.size()) / 4);
        previous_cut = image.average_cut_size();
    }
}

TEST_CASE("lightcuts: the same image for every thread count, max_cut honoured, bad settings refused") {
    const Room room;
    const auto lights = monochrome<OrientedLight>(room.lights(16, 500));
    const auto tree = agglomerative_tree(lights);
    const LightcutsResult one = render_lightcuts(room.bvh, tree, room.settings);
    for (const int threads : {2, 3}) {
        tbb::task_arena arena(threads);
        const LightcutsResult many = arena.execute([&] { return render_lightcuts(room.bvh, tree, room.settings); });
        CHECK(many.rgb == one.rgb);
        CHECK(many.cut_nodes == one.cut_nodes);
        CHECK(std::equal(many.radiance.begin(), many.radiance.end(), one.radiance.begin()));
    }
    LightcutsSettings capped = room.settings;
    capped.error_ratio = 0;
    capped.max_cut = 10;
    const LightcutsResult small = render_lightcuts(room.bvh, tree, capped);
    CHECK(small.cut_nodes <= 10 * small.eye_samples);
    CHECK(small.cuts_at_maximum > 0);

    LightcutsSettings bad = room.settings;
    bad.error_ratio = -0.1f;
    CHECK_THROWS_WITH_AS((void)render_lightcuts(room.bvh, tree, bad), doctest::Contains("error ratio"), InputError);
    bad = room.settings;
    bad.max_cut = 0;
    CHECK_THROWS_WITH_AS((void)render_lightcuts(room.bvh, tree, bad), doctest::Contains("maximum cut"), InputError);
}

TEST_CASE("lightcuts: omni lights, one and three channels, agree with the reference") {
    const Room room;
    const auto lights = random_omni_lights(Box{{0.05f, 0.5f, 0.05f}, {0.95f, 0.95f, 0.95f}}, 800, 0.01f, 41);
    const auto pixels = sample_pixels(room.settings.width, room.settings.height, 100, 3);
    CHECK(pixels.size() == 100);
    CHECK(std::set<std::uint32_t>(pixels.begin(), pixels.end()).size() == 100);
    const auto reference = reference_radiance(room.bvh, std::span<const OmniLight<3>>(lights), room.settings, pixels);
    const LightcutsResult image = render_lightcuts(room.bvh, agglomerative_tree(lights), room.settings);
    std::vector<glm::vec3> at_pixels;
    for (const auto p : pixels) at_pixels.push_back(image.radiance[p]);
    CHECK(mean(relative_errors(at_pixels, reference)) <= 0.02);

    const auto grey = monochrome<OmniLight>(lights);
    const auto grey_reference =
        reference_radiance(room.bvh, std::span<const OmniLight<1>>(grey), room.settings, pixels);
    const LightcutsResult grey_image = render_lightcuts(room.bvh, agglomerative_tree(grey), room.settings);
    std::vector<glm::vec3> grey_at_pixels;
    for (const auto p : pixels) grey_at_pixels.push_back(grey_image.radiance[p]);
    CHECK(mean(relative_errors(grey_at_pixels, grey_reference)) <= 0.02);
    CHECK(sizeof(LightTree<OmniLight<1>>::Node) < sizeof(LightTree<OrientedLight<3>>::Node));
}

TEST_CASE("light sets: VPLs lie in the room, face into it and carry the light's power") {
    const Room room;
    const auto vpls = instant_radiosity(room.bvh, room.light, 3000, 9);
    REQUIRE(vpls.size() == 3000);
    double power = 0;
    int outside = 0;
    for (const auto& vpl : vpls) {
        outside += !(glm::all(glm::greaterThanEqual(vpl.position, glm::vec3(0))) &&
                     glm::all(glm::lessThanEqual(vpl.position, glm::vec3(1))));
        CHECK(glm::length(vpl.direction) == doctest::Approx(1.0).epsilon(1e-5));
        power += double(vpl.intensity[0]) * std::numbers::pi;
    }
    CHECK(outside == 0);
    // A closed room reflects albedo (0.45 to 0.85) of the power at each of up to 3 bounces.
    CHECK(power > 0.45 * room.light.power.x);
    CHECK(power < 3.0 * room.light.power.x);
    CHECK(instant_radiosity(room.bvh, room.light, 3000, 9)[1234].position == vpls[1234].position);
    const auto direct = area_light_samples(room.light, 50);
    double direct_power = 0;
    for (const auto& l : direct) direct_power += double(l.intensity[2]) * std::numbers::pi;
    CHECK(direct_power == doctest::Approx(room.light.power.z).epsilon(1e-4));
}

TEST_CASE("light sets: several area lights share samples and paths by power, bad ones named") {
    const Room room;
    const AreaLight dim = square_area_light({0.3f, 0.95f, 0.5f}, {0, -1, 0}, 0.1f, glm::vec3(1.0f));
    const AreaLight bright = square_area_light({0.7f, 0.95f, 0.5f}, {0, -1, 0}, 0.2f, glm::vec3(3.0f));
    CHECK(glm::length(glm::cross(dim.edge_u, dim.edge_v)) == doctest::Approx(0.01));
    const std::vector<AreaLight> both{dim, bright};

    // Samples in proportion to power (1 : 3 of 41: one each, then 10 and 29), power conserved.
    const auto direct = area_light_samples(both, 41, 3);
    REQUIRE(direct.size() == 41);
    std::size_t on_dim = 0;
    double direct_power = 0;
    for (const auto& l : direct) {
        on_dim += l.position.x < 0.5f;
        CHECK(l.direction == glm::vec3(0, -1, 0));
        direct_power += double(l.intensity[0]) * std::numbers::pi;
    }
    CHECK(on_dim == 11);
    CHECK(direct_power == doctest::Approx(4.0).epsilon(1e-5));

    // One light in a span is the single-light call, bit for bit.
    CHECK(area_light_samples(std::span(&bright, 1), 20, 3)[7].position ==
          area_light_samples(bright, 20, 3)[7].position);
    CHECK(instant_radiosity(room.bvh, std::span(&dim, 1), 200, 4)[150].position ==
          instant_radiosity(room.bvh, dim, 200, 4)[150].position);

    // Paths leave each light in proportion to its power, each path carrying the total power.
    const auto vpls = instant_radiosity(room.bvh, both, 4000, 9);
    REQUIRE(vpls.size() == 4000);
    double power = 0;
    for (const auto& vpl : vpls) power += double(vpl.intensity[1]) * std::numbers::pi;
    CHECK(power > 0.45 * 4.0);
    CHECK(power < 3.0 * 4.0);

    AreaLight flat = dim;
    flat.edge_v = glm::vec3(0);
    CHECK_THROWS_WITH_AS((void)area_light_samples(std::vector<AreaLight>{dim, flat}, 10),
                         "area light 1: its edges span no area", InputError);
    AreaLight negative = bright;
    negative.power.y = -1;
    CHECK_THROWS_WITH_AS((void)instant_radiosity(room.bvh, std::vector<AreaLight>{negative}, 10),
                         doctest::Contains("area light 0: power (3.000000, -1.000000, 3.000000) must be finite"),
                         InputError);
    CHECK_THROWS_WITH_AS((void)area_light_samples(both, 1), doctest::Contains("1 samples cannot cover 2 lights"),
                         InputError);
    CHECK_THROWS_WITH_AS((void)area_light_samples(std::span<const AreaLight>{}, 4), "area lights: none given",
                         InputError);
    CHECK_THROWS_WITH_AS((void)square_area_light({0, 0, 0}, {0, 0, 0}, 1, glm::vec3(1)),
                         "area light: its normal is zero or not finite", InputError);
}
