// Golden hashes: the exact output, bit for bit, of every builder x dissimilarity pair the library
// accepts, both divisive builders, the apps' front end, a few renders and SciPy linkage exports,
// over a fixed list of seeded inputs. A refactoring or a speed-up leaves every line of
// tests/golden/hashes.txt as it is; only a change that asks for different trees may change it.
// Regenerate (then review the diff line by line):
//   rm -f /tmp/golden && AGGLO_GOLDEN_OUT=/tmp/golden build/tests/agglo_tests -tc='golden*' &&
//   sort /tmp/golden > tests/golden/hashes.txt

#include "builders.hpp"

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/core/hash.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/convex_hull_volume.hpp>
#include <agglo/dissimilarity/diameter.hpp>
#include <agglo/dissimilarity/light_cluster.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/divisive/binned_sah.hpp>
#include <agglo/divisive/median_split.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/render/render.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>

#include <doctest/doctest.h>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

using namespace agglo;
using agglo::test::SetKind;

namespace {

using P3 = std::array<double, 3>;
using P8 = std::array<double, 8>;

/// Two 64-bit values per golden line: what they are depends on the group (see each TEST_CASE).
struct Golden {
    std::uint64_t first = 0, second = 0;
};
using GoldenLines = std::map<std::string, Golden>;

std::string hex(std::uint64_t v) {
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
    return text;
}

const GoldenLines& recorded() {
    static const GoldenLines lines = [] {
        GoldenLines out;
        std::ifstream in(AGGLO_GOLDEN_FILE);
        REQUIRE_MESSAGE(in, "cannot open " AGGLO_GOLDEN_FILE);
        std::string name, first, second;
        while (in >> name >> first >> second)
            out[name] = {std::stoull(first, nullptr, 16), std::stoull(second, nullptr, 16)};
        return out;
    }();
    return lines;
}

/// Compares the lines a TEST_CASE computed, all named `prefix...`, with the recorded ones of that
/// prefix: same names, same values. With AGGLO_GOLDEN_OUT set, appends them to that file instead.
void check_golden(const std::string& prefix, const GoldenLines& actual) {
    if (const char* out = std::getenv("AGGLO_GOLDEN_OUT")) {
        std::ofstream file(out, std::ios::app);
        for (const auto& [name, g] : actual) file << name << ' ' << hex(g.first) << ' ' << hex(g.second) << '\n';
        return;
    }
    std::size_t recorded_here = 0;
    for (const auto& entry : recorded()) {
        const std::string& name = entry.first;
        if (name.rfind(prefix, 0) != 0) continue;
        ++recorded_here;
        CHECK_MESSAGE(actual.count(name) == 1, "recorded but no longer computed: " << name);
    }
    CHECK(recorded_here == actual.size());
    for (const auto& entry : actual) {
        const std::string& name = entry.first;
        const auto& g = entry.second;
        const auto it = recorded().find(name);
        if (it == recorded().end()) {
            FAIL_CHECK("not recorded: " << name << ' ' << hex(g.first) << ' ' << hex(g.second));
            continue;
        }
        CHECK_MESSAGE(it->second.first == g.first,
                      name << ": " << hex(g.first) << " != recorded " << hex(it->second.first));
        CHECK_MESSAGE(it->second.second == g.second,
                      name << ": " << hex(g.second) << " != recorded " << hex(it->second.second));
    }
}

/// The node arrays bit for bit: numbering, child order and every height's bit pattern.
std::uint64_t array_hash(const ClusterTree& tree) {
    Fnv1a64 h;
    for (const ClusterNode& n : tree.nodes) h.add(n.left).add(n.right).add(n.height);
    return h.value();
}

/// First: the clusters (tree_hash); second: the arrays.
Golden tree_golden(const ClusterTree& tree) { return {tree_hash(tree), array_hash(tree)}; }

/// Every agglomerative builder that accepts D, on every set kind: naive where n is small.
template <class D>
void add_agglomerative(GoldenLines& lines, const std::string& group, const std::string& policy, std::size_t n,
                       std::uint64_t seed) {
    const tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 4);
    for (const SetKind kind : test::all_set_kinds) {
        const auto elements = test::make_set<D>(kind, n, seed);
        const std::string base = group + policy + "/" + test::name(kind) + "/" + std::to_string(n) + "/";
        if (n <= 160) lines[base + "naive"] = tree_golden(NaiveBuilder::build<D>(elements));
        lines[base + "heap"] = tree_golden(HeapBuilder::build<D>(elements));
        if constexpr (ReducibleDissimilarity<D>) {
            lines[base + "local"] = tree_golden(LocallyOrderedBuilder::build<D>(elements));
            lines[base + "parallel:1"] = tree_golden(test::parallel_build<D>(elements, 1, 0, 3));
            lines[base + "parallel:4"] = tree_golden(test::parallel_build<D>(elements, 4, 0, 6));
        }
    }
}

/// Every agglomerative builder under the light metric, on every light set kind.
template <class Light>
void add_lights(GoldenLines& lines, const std::string& policy, std::size_t n, std::uint64_t seed) {
    using D = LightCluster<Light>;
    const tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 4);
    for (const test::LightSet kind : test::all_light_sets) {
        const auto lights = test::make_lights<Light>(kind, n, seed);
        const std::string base = "lights/" + policy + "/" + test::name(kind) + "/" + std::to_string(n) + "/";
        if (n <= 160) lines[base + "naive"] = tree_golden(NaiveBuilder::build<D>(lights));
        lines[base + "heap"] = tree_golden(HeapBuilder::build<D>(lights));
        lines[base + "local"] = tree_golden(LocallyOrderedBuilder::build<D>(lights));
        lines[base + "parallel:4"] = tree_golden(test::parallel_build<D>(std::span<const Light>(lights), 4, 0, 6));
    }
}

template <class Builder>
ClusterTree divisive_tree(std::span<const Box> boxes, int threads, std::size_t grain) {
    typename Builder::Config config;
    config.grain = grain;
    tbb::task_arena arena(threads);
    ClusterTree tree;
    arena.execute([&] { tree = Builder::build(boxes, config); });
    return tree;
}

/// Each triangle's three vertices from a box set: the lower corner, and the corner moved by the
/// box's x and y extents (a scene whose triangle boxes are the given boxes' xy faces).
Scene scene_of(std::string name, std::span<const Box> boxes) {
    Scene scene{std::move(name), {}};
    for (const Box& b : boxes)
        scene.triangles.push_back({b.lower, {b.upper.x, b.lower.y, b.upper.z}, {b.lower.x, b.upper.y, b.upper.z}});
    return scene;
}

} // namespace

// Lines: boxes/POLICY/SET/N/BUILDER tree_hash array_hash.
TEST_CASE("golden: every agglomerative builder x box dissimilarity") {
    GoldenLines lines;
    for (std::size_t n : {std::size_t(120), std::size_t(4000)}) {
        add_agglomerative<SurfaceArea<float>>(lines, "boxes/", "area<float>", n, 1701);
        add_agglomerative<SurfaceArea<double>>(lines, "boxes/", "area<double>", n, 1702);
        add_agglomerative<Volume<float>>(lines, "boxes/", "volume<float>", n, 1703);
        add_agglomerative<Volume<double>>(lines, "boxes/", "volume<double>", n, 1704);
    }
    check_golden("boxes/", lines);
}

// Lines: points/POLICY/SET/N/BUILDER tree_hash array_hash.
TEST_CASE("golden: every agglomerative builder x point dissimilarity") {
    GoldenLines lines;
    for (std::size_t n : {std::size_t(120), std::size_t(4000)}) {
        add_agglomerative<Ward<P3>>(lines, "points/", "ward<double3>", n, 1711);
        add_agglomerative<Ward<glm::vec3>>(lines, "points/", "ward<float3>", n, 1712);
        add_agglomerative<Ward<P8>>(lines, "points/", "ward<double8>", n, 1713);
        add_agglomerative<Centroid<P3>>(lines, "points/", "centroid<double3>", n, 1714);
        add_agglomerative<Centroid<glm::vec2>>(lines, "points/", "centroid<float2>", n, 1715);
    }
    add_agglomerative<Diameter<P3>>(lines, "points/", "diameter<double3>", 40, 1716);
    add_agglomerative<ConvexHullVolume<glm::vec3>>(lines, "points/", "hull<float3>", 30, 1717);
    check_golden("points/", lines);
}

// Lines: lights/POLICY/SET/N/BUILDER tree_hash array_hash.
TEST_CASE("golden: every agglomerative builder x light metric") {
    GoldenLines lines;
    for (std::size_t n : {std::size_t(120), std::size_t(3000)}) {
        add_lights<OmniLight<1>>(lines, "omni<1>", n, 1731);
        add_lights<OrientedLight<3>>(lines, "oriented<3>", n, 1732);
    }
    check_golden("lights/", lines);
}

// Lines: divisive/BUILDER/SET/THREADS tree_hash array_hash, at the default grain on one
// thread and a grain of 64 on three (parallel binning and subtrees).
TEST_CASE("golden: the divisive builders") {
    GoldenLines lines;
    const tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 3);
    std::vector<std::pair<std::string, std::vector<Box>>> sets;
    for (const SetKind kind : test::all_set_kinds)
        sets.emplace_back(test::name(kind), test::make_boxes(kind, 6000, 1721));
    sets.emplace_back("default_scene", triangle_boxes(default_scene().triangles));
    for (const auto& [set, boxes] : sets) {
        const std::string base = "divisive/";
        lines[base + "binned-sah/" + set + "/1"] = tree_golden(divisive_tree<BinnedSahBuilder>(boxes, 1, 4096));
        lines[base + "binned-sah/" + set + "/3"] = tree_golden(divisive_tree<BinnedSahBuilder>(boxes, 3, 64));
        lines[base + "median/" + set + "/1"] = tree_golden(divisive_tree<MedianSplitBuilder>(boxes, 1, 4096));
        lines[base + "median/" + set + "/3"] = tree_golden(divisive_tree<MedianSplitBuilder>(boxes, 3, 64));
    }
    check_golden("divisive/", lines);
}

// Lines: frontend/BUILDER/METRIC tree_hash array_hash: build_boxes, the apps' entry, on the
// embedded default scene (the parallel builders in an arena of two threads; PLOC and AAC at
// their default knobs).
TEST_CASE("golden: the apps' build_boxes on the default scene") {
    GoldenLines lines;
    const std::vector<Box> boxes = triangle_boxes(default_scene().triangles);
    for (const BuilderKind builder : {BuilderKind::heap, BuilderKind::local, BuilderKind::parallel, BuilderKind::ploc,
                                      BuilderKind::aac, BuilderKind::binned_sah, BuilderKind::median})
        for (const BoxMetric metric : {BoxMetric::area, BoxMetric::volume}) {
            if (is_divisive(builder) && metric != BoxMetric::area) continue;
            tbb::task_arena arena(2);
            ClusterTree tree;
            arena.execute([&] { tree = build_boxes(builder, metric, boxes); });
            lines["frontend/" + std::string(name_of(builder)) + "/" + std::string(name_of(metric))] = tree_golden(tree);
        }
    check_golden("frontend/", lines);
}

// Lines: render/SCENE/BUILDER image_hash counters_hash (eye and shadow rays, nodes visited,
// triangle tests): 64 x 48 pixels, 2 samples, the default view.
TEST_CASE("golden: renders through every BVH builder") {
    GoldenLines lines;
    const std::vector<Box> random = test::make_boxes(SetKind::random, 1500, 1731);
    for (const Scene& scene : {default_scene(), scene_of("random_boxes", random), random_triangles(3000, 1732)}) {
        const std::vector<Box> boxes = triangle_boxes(scene.triangles);
        for (const BuilderKind builder : {BuilderKind::heap, BuilderKind::local, BuilderKind::parallel,
                                          BuilderKind::binned_sah, BuilderKind::median}) {
            const RayBvh bvh(build_boxes(builder, BoxMetric::area, boxes), scene.triangles);
            const View view = default_view(bvh, scene.viewpoint);
            RenderSettings settings;
            settings.width = 64;
            settings.height = 48;
            settings.samples_per_pixel = 2;
            settings.camera = view.camera;
            settings.light = view.light;
            const RenderResult image = render(bvh, settings);
            Fnv1a64 counters;
            for (const TraversalCounters& c : {image.eye, image.shadow})
                counters.add(c.rays).add(c.nodes_visited).add(c.triangle_tests);
            lines["render/" + scene.name + "/" + std::string(name_of(builder))] = {image_hash(image), counters.value()};
        }
    }
    check_golden("render/", lines);
}

// Lines: linkage/LINKAGE/SET/DIMENSION/BUILDER tree_hash rows_hash: cluster_points and
// scipy_linkage, the rows `agglo cluster` writes (ids, height bits, sizes).
TEST_CASE("golden: SciPy linkage of point sets") {
    GoldenLines lines;
    for (const SetKind kind : test::all_set_kinds)
        for (const std::size_t dimension : {std::size_t(2), std::size_t(3), std::size_t(7)}) {
            PointTable table{dimension, {}};
            test::Rng rng(1741 + dimension);
            const std::size_t rows = 300;
            for (std::size_t i = 0; i < rows * dimension; ++i)
                table.values.push_back(kind == SetKind::integer_grid ? double(rng.integer(0, 5)) : rng.uniform());
            if (kind == SetKind::duplicates)
                for (std::size_t i = rows / 4; i < rows; ++i)
                    std::copy_n(table.values.begin() + std::ptrdiff_t(rng.below(rows / 4) * dimension), dimension,
                                table.values.begin() + std::ptrdiff_t(i * dimension));
            if (kind == SetKind::clumps)
                for (std::size_t i = 0; i < rows; ++i) table.values[i * dimension] += double(i % 3) * 1000.0;
            for (const Linkage linkage : {Linkage::ward, Linkage::centroid})
                for (const BuilderKind builder : {BuilderKind::naive, BuilderKind::heap, BuilderKind::local}) {
                    if (linkage == Linkage::centroid && builder == BuilderKind::local) continue;
                    const ClusterTree tree = cluster_points(builder, linkage, table);
                    Fnv1a64 rows_hash;
                    for (const LinkageRow& row : scipy_linkage(linkage, tree))
                        rows_hash.add(row.id1).add(row.id2).add(row.height).add(row.size);
                    lines["linkage/" + std::string(name_of(linkage)) + "/" + test::name(kind) + "/" +
                          std::to_string(dimension) + "/" + std::string(name_of(builder))] = {tree_hash(tree),
                                                                                              rows_hash.value()};
                }
        }
    check_golden("linkage/", lines);
}
