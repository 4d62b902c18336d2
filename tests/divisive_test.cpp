// The divisive baselines: well-formed trees, heights, determinism across thread counts and
// grains, the tree shapes the heuristics promise, and their SAH cost against each other and
// against the greedy tree.

#include <agglo/core/cluster_tree.hpp>
#include <agglo/divisive/binned_sah.hpp>
#include <agglo/divisive/median_split.hpp>
#include <agglo/render/sah_cost.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>

#include "generators.hpp"

#include <doctest/doctest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using agglo::Box;
using agglo::ClusterTree;

std::vector<Box> random_boxes(std::size_t n, std::uint64_t seed) {
    return agglo::triangle_boxes(agglo::random_triangles(n, seed).triangles);
}

double area(const Box& b) {
    const double x = double(b.upper.x) - b.lower.x, y = double(b.upper.y) - b.lower.y,
                 z = double(b.upper.z) - b.lower.z;
    return 2 * (x * y + y * z + z * x);
}

template <class Builder>
ClusterTree build_with_grain(std::span<const Box> boxes, std::size_t grain) {
    typename Builder::Config config;
    config.grain = grain;
    return Builder::build(boxes, config);
}

/// Every internal node's height is the surface area of the union of its two children's boxes.
void check_heights(const ClusterTree& tree, std::span<const Box> boxes) {
    std::vector<Box> node_box(tree.nodes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i) node_box[i] = boxes[i];
    for (std::size_t i = boxes.size(); i < tree.nodes.size(); ++i) {
        const agglo::ClusterNode& node = tree.nodes[i];
        REQUIRE(node.left < i); // post-order numbering: children first
        REQUIRE(node.right < i);
        node_box[i] = agglo::box_union(node_box[node.left], node_box[node.right]);
        CHECK(node.height == area(node_box[i]));
    }
}

} // namespace

TEST_CASE("divisive: hand-checked tree over four cubes on a line") {
    // Cubes at x = 0, 2, 4, 6. Both heuristics split {0, 1} | {2, 3}: the median by count, binned
    // SAH because that plane costs 14 * 2 + 14 * 2 = 56 against 6 + 22 * 3 = 72 for the others.
    // Nodes: 4 = {0, 1} (3 x 1 x 1, SA 14), 5 = {2, 3} (SA 14), root 6 (7 x 1 x 1, SA 30).
    // SAH cost = (0.5 * (14 + 14 + 30) + 4 * 6) / 30 = 53 / 30.
    std::vector<Box> boxes;
    for (float x : {0.0f, 2.0f, 4.0f, 6.0f}) boxes.push_back({{x, 0, 0}, {x + 1, 1, 1}});
    for (const ClusterTree& tree : {agglo::MedianSplitBuilder::build(boxes), agglo::BinnedSahBuilder::build(boxes)}) {
        REQUIRE(tree.nodes.size() == 7);
        const std::vector<agglo::ClusterNode> internal(tree.nodes.begin() + 4, tree.nodes.end());
        CHECK(internal == std::vector<agglo::ClusterNode>{{0, 1, 14.0}, {2, 3, 14.0}, {4, 5, 30.0}});
        CHECK(agglo::sah_cost(tree, boxes) == doctest::Approx(53.0 / 30.0).epsilon(1e-15));
    }
}

TEST_CASE("divisive: binned SAH picks the cheaper plane, not the median") {
    // Three unit cubes clumped at x = 0, 1.5, 3 and one far away at x = 100: the median splits
    // 2 | 2, SAH isolates the outlier (3 * SA(4 x 1 x 1) + 1 * 6 = 60 against 2 * 12 + 2 * 394).
    std::vector<Box> boxes;
    for (float x : {0.0f, 1.5f, 3.0f, 100.0f}) boxes.push_back({{x, 0, 0}, {x + 1, 1, 1}});
    const ClusterTree sah = agglo::BinnedSahBuilder::build(boxes);
    const ClusterTree median = agglo::MedianSplitBuilder::build(boxes);
    CHECK(sah.nodes[6].right == 3); // the root's right child is the outlier leaf
    CHECK(median.nodes[6].right == 5);
    CHECK(agglo::sah_cost(sah, boxes) < agglo::sah_cost(median, boxes));
}

TEST_CASE("divisive: valid trees, heights = box surface areas, on every kind of input") {
    std::vector<std::vector<Box>> inputs;
    for (std::size_t n : {1u, 2u, 3u, 17u, 1000u}) inputs.push_back(random_boxes(n, 5 + n));
    inputs.push_back(agglo::triangle_boxes(agglo::grid_triangles(700).triangles)); // many equal centroids per axis
    inputs.push_back(std::vector<Box>(300, Box{{1, 2, 3}, {2, 3, 4}}));            // all centroids coincide
    std::vector<Box> flat; // every centroid on one line, boxes of zero volume
    for (int i = 0; i < 257; ++i) flat.push_back({{float(i % 7), 0, 0}, {float(i % 7), 0, 1}});
    inputs.push_back(flat);
    for (const std::vector<Box>& boxes : inputs) {
        CAPTURE(boxes.size());
        for (const ClusterTree& tree : {agglo::BinnedSahBuilder::build(boxes), agglo::MedianSplitBuilder::build(boxes),
                                        build_with_grain<agglo::BinnedSahBuilder>(boxes, 8),
                                        build_with_grain<agglo::MedianSplitBuilder>(boxes, 8)}) {
            const agglo::Validation check = agglo::validate(tree, boxes.size(), true);
            CHECK_MESSAGE(check, check.problem);
            check_heights(tree, boxes);
        }
    }
}

TEST_CASE("divisive: the median split is balanced") {
    for (std::size_t n : {2u, 5u, 64u, 1000u, 4097u}) {
        const std::vector<Box> boxes = random_boxes(n, n);
        const ClusterTree tree = agglo::MedianSplitBuilder::build(boxes);
        CHECK(agglo::max_depth(tree) == std::size_t(std::ceil(std::log2(double(n)))));
        const std::vector<std::uint32_t> size = agglo::cluster_sizes(tree);
        for (std::size_t i = n; i < tree.nodes.size(); ++i) // left gets floor(n / 2)
            REQUIRE(size[tree.nodes[i].left] == size[i] / 2);
    }
}

TEST_CASE("divisive: same node arrays bit for bit for 1, 2 and 3 threads and any grain") {
    const std::vector<Box> boxes = random_boxes(30'000, 77);
    const ClusterTree sah = agglo::BinnedSahBuilder::build(boxes);
    const ClusterTree median = agglo::MedianSplitBuilder::build(boxes);
    // Raise TBB's default worker limit (cores - 1), so three threads are three even on two cores.
    const tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 3);
    for (int threads : {1, 2, 3}) {
        CAPTURE(threads);
        tbb::task_arena arena(threads);
        for (std::size_t grain : {std::size_t(64), std::size_t(1000), std::size_t(1) << 30}) {
            CAPTURE(grain);
            ClusterTree sah_again, median_again;
            arena.execute([&] {
                sah_again = build_with_grain<agglo::BinnedSahBuilder>(boxes, grain);
                median_again = build_with_grain<agglo::MedianSplitBuilder>(boxes, grain);
            });
            CHECK(agglo::bitwise_equal(sah, sah_again));
            CHECK(agglo::bitwise_equal(median, median_again));
        }
    }
}

TEST_CASE("divisive: bad input is an InputError naming the element") {
    std::vector<Box> boxes = random_boxes(10, 3);
    CHECK_THROWS_WITH_AS((void)agglo::BinnedSahBuilder::build({}), "empty input: N = 0, at least one element is needed",
                         agglo::InputError);
    CHECK_THROWS_AS((void)agglo::MedianSplitBuilder::build({}), agglo::InputError);
    boxes[4].lower.y = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_WITH_AS((void)agglo::BinnedSahBuilder::build(boxes), "element 4: lower.y is NaN", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::MedianSplitBuilder::build(boxes), "element 4: lower.y is NaN", agglo::InputError);
    boxes[4] = {{0, 0, 2}, {1, 1, 1}};
    CHECK_THROWS_WITH_AS((void)agglo::BinnedSahBuilder::build(boxes), doctest::Contains("element 4: inverted box"),
                         agglo::InputError);
}

TEST_CASE("divisive: SAH cost, binned SAH below the median split") {
    // Wald (RT 2007): SAH splits beat object-median splits. On random soups every seed shows it
    // with a margin of about 8% (measured 22.4 against 24.6 at N = 4000), far above seed noise;
    // on the furnished room, where big walls and small objects mix, by 28%.
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
        CAPTURE(seed);
        const std::vector<Box> boxes = random_boxes(4000, seed);
        const double binned = agglo::sah_cost(agglo::BinnedSahBuilder::build(boxes), boxes);
        const double median = agglo::sah_cost(agglo::MedianSplitBuilder::build(boxes), boxes);
        CHECK(binned < 0.97 * median);
    }
    const std::vector<Box> room = agglo::triangle_boxes(agglo::default_scene().triangles);
    agglo::BuildStats stats;
    const ClusterTree binned = agglo::build_boxes(agglo::BuilderKind::binned_sah, agglo::BoxMetric::area, room, &stats);
    const ClusterTree median = agglo::build_boxes(agglo::BuilderKind::median, agglo::BoxMetric::volume, room);
    CHECK(stats.merges == room.size() - 1);
    CHECK(agglo::sah_cost(binned, room) < 0.9 * agglo::sah_cost(median, room));
}

TEST_CASE("divisive: names in the front end") {
    CHECK(agglo::parse_bvh_builder("binned-sah") == agglo::BuilderKind::binned_sah);
    CHECK(agglo::parse_bvh_builder("median") == agglo::BuilderKind::median);
    CHECK(agglo::parse_bvh_builder("heap") == agglo::BuilderKind::heap);
    CHECK(agglo::name_of(agglo::BuilderKind::binned_sah) == "binned-sah");
    CHECK(agglo::name_of(agglo::BuilderKind::median) == "median");
    CHECK(agglo::is_divisive(agglo::BuilderKind::median));
    CHECK_FALSE(agglo::is_divisive(agglo::BuilderKind::parallel));
    CHECK_THROWS_WITH_AS((void)agglo::parse_bvh_builder("sweep"),
                         "unknown builder 'sweep' (expected naive, heap, local or parallel, an approximate one: ploc "
                         "or aac, or a divisive baseline: binned-sah or median)",
                         agglo::InputError);
    // Points are clustered by the agglomerative builders only.
    CHECK_THROWS_AS((void)agglo::parse_builder("median"), agglo::InputError);
    const agglo::PointTable points{2, {0, 0, 1, 1, 3, 3}};
    CHECK_THROWS_WITH_AS((void)agglo::cluster_points(agglo::BuilderKind::binned_sah, agglo::Linkage::ward, points),
                         doctest::Contains("binned-sah builder is divisive"), agglo::InputError);
}
