// The SAH cost of a tree and its node boxes: by hand on a small tree, and on a chain too deep for
// recursion.

#include <agglo/core/cluster_tree.hpp>
#include <agglo/render/node_boxes.hpp>
#include <agglo/render/sah_cost.hpp>

#include <doctest/doctest.h>

#include <cstddef>
#include <vector>

namespace {

agglo::ClusterNode internal(agglo::NodeIndex left, agglo::NodeIndex right, double height) {
    return {left, right, height};
}

agglo::ClusterNode leaf() { return {}; }

} // namespace

TEST_CASE("sah_cost: a hand-built tree") {
    // Three unit cubes; node 3 joins 0 and 1 (box 3 x 1 x 1, SA 14), the root adds 2 (box
    // 3 x 1 x 3, SA 30). Cost = (0.5 * (14 + 30) + 3 * 6) / 30 = 4/3.
    const std::vector<agglo::Box> boxes{{{0, 0, 0}, {1, 1, 1}}, {{2, 0, 0}, {3, 1, 1}}, {{0, 0, 2}, {1, 1, 3}}};
    agglo::ClusterTree tree;
    tree.nodes = {leaf(), leaf(), leaf(), internal(0, 1, 14), internal(3, 2, 30)};
    CHECK(agglo::sah_cost(tree, boxes) == doctest::Approx(4.0 / 3.0).epsilon(1e-15));

    // The same clusters with the children swapped cost bit-for-bit the same.
    agglo::ClusterTree swapped;
    swapped.nodes = {leaf(), leaf(), leaf(), internal(1, 0, 14), internal(2, 3, 30)};
    CHECK(agglo::sah_cost(swapped, boxes) == agglo::sah_cost(tree, boxes));

    // Zero root area: every term is zero, reported as 0.
    const std::vector<agglo::Box> points{{{1, 1, 1}, {1, 1, 1}}, {{1, 1, 1}, {1, 1, 1}}};
    agglo::ClusterTree pair;
    pair.nodes = {leaf(), leaf(), internal(0, 1, 0)};
    CHECK(agglo::sah_cost(pair, points) == 0.0);

    CHECK_THROWS_AS((void)agglo::sah_cost(tree, std::span(boxes).first(2)), agglo::InputError);
    CHECK_THROWS_AS((void)agglo::sah_cost(agglo::ClusterTree{}, {}), agglo::InputError);
}

TEST_CASE("sah_cost: a very deep chain, walked without recursion") {
    // A caterpillar tree of 300k elements: depth N - 1, which would overflow a recursive walk.
    const std::size_t n = 300'000;
    std::vector<agglo::Box> boxes(n, agglo::Box{{0, 0, 0}, {1, 1, 1}});
    agglo::ClusterTree tree;
    for (std::size_t i = 0; i < n; ++i) tree.nodes.push_back(leaf());
    tree.nodes.push_back(internal(0, 1, 1));
    for (std::size_t i = 2; i < n; ++i)
        tree.nodes.push_back(internal(agglo::NodeIndex(n + i - 2), agglo::NodeIndex(i), 1));
    // All boxes equal: (0.5 * (n - 1) * 6 + n * 6) / 6.
    CHECK(agglo::sah_cost(tree, boxes) == doctest::Approx(0.5 * double(n - 1) + double(n)));
}

TEST_CASE("node_boxes: the union of the element boxes below every node") {
    const std::vector<agglo::Box> boxes{{{0, 0, 0}, {1, 1, 1}}, {{2, -1, 0}, {3, 1, 1}}, {{0, 0, 2}, {1.5f, 1, 3}}};
    // Node 3 joins 0 and 2, the root adds 1.
    agglo::ClusterTree tree;
    tree.nodes = {leaf(), leaf(), leaf(), internal(0, 2, 14), internal(3, 1, 30)};
    const std::vector<agglo::Box> node = agglo::node_boxes(tree, boxes);
    REQUIRE(node.size() == 5);
    for (std::size_t i = 0; i < 3; ++i) CHECK(node[i] == boxes[i]);
    CHECK(node[3] == agglo::Box{{0, 0, 0}, {1.5f, 1, 3}});
    CHECK(node[4] == agglo::Box{{0, -1, 0}, {3, 1, 3}});

    CHECK_THROWS_AS((void)agglo::node_boxes(tree, std::span(boxes).first(2)), agglo::InputError);
    agglo::ClusterTree cycle;
    cycle.nodes = {leaf(), leaf(), leaf(), internal(4, 2, 30), internal(3, 1, 14)};
    CHECK_THROWS_AS((void)agglo::node_boxes(cycle, boxes), agglo::InputError);
}
