// collapse_leaves: the SAH-optimal cut of a tree into leaves, against enumeration of every cut,
// sah_cost when nothing may collapse, and bad settings refused by name.

#include "builders.hpp"

#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/divisive/binned_sah.hpp>
#include <agglo/render/leaf_collapse.hpp>
#include <agglo/render/sah_cost.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

using namespace agglo;

namespace {

DBox box_below(const ClusterTree& tree, std::span<const Box> boxes, NodeIndex i) {
    if (tree.nodes[i].is_leaf()) return {glm::dvec3(boxes[i].lower), glm::dvec3(boxes[i].upper)};
    return box_union(box_below(tree, boxes, tree.nodes[i].left), box_below(tree, boxes, tree.nodes[i].right));
}

std::uint32_t size_below(const ClusterTree& tree, NodeIndex i) {
    return tree.nodes[i].is_leaf() ? 1 : size_below(tree, tree.nodes[i].left) + size_below(tree, tree.nodes[i].right);
}

/// The cost (unnormalised) of every way to cut the subtree at i into leaves of at most `most`
/// elements, listed one by one: the oracle the dynamic programme must match.
std::vector<double> every_cut(const ClusterTree& tree, std::span<const Box> boxes, NodeIndex i,
                              const LeafCollapseConfig& c) {
    const double area = surface_area(box_below(tree, boxes, i));
    const std::uint32_t size = size_below(tree, i);
    std::vector<double> costs;
    if (size <= c.max_leaf_size) costs.push_back(c.intersection_cost * double(size) * area);
    if (!tree.nodes[i].is_leaf())
        for (double l : every_cut(tree, boxes, tree.nodes[i].left, c))
            for (double r : every_cut(tree, boxes, tree.nodes[i].right, c))
                costs.push_back(c.traversal_cost * area + l + r);
    return costs;
}

/// The collapse's cost recomputed from its flags alone, and every element under exactly one
/// flag, in a leaf of at most max_leaf_size elements.
double cost_of_flags(const ClusterTree& tree, std::span<const Box> boxes, const LeafCollapse& leaves,
                     const LeafCollapseConfig& c) {
    std::vector<int> covered(boxes.size(), 0);
    double total = 0;
    std::size_t leaf_count = 0;
    struct Step {
        NodeIndex node;
        bool inside;
    };
    std::vector<Step> pending{{tree.root(), false}};
    while (!pending.empty()) {
        const Step s = pending.back();
        pending.pop_back();
        const bool flagged = leaves.leaf_root[s.node] != 0;
        REQUIRE_FALSE((flagged && s.inside)); // no leaf inside another
        const double area = surface_area(box_below(tree, boxes, s.node));
        if (flagged) {
            ++leaf_count;
            const std::uint32_t size = size_below(tree, s.node);
            CHECK(size <= c.max_leaf_size);
            total += c.intersection_cost * double(size) * area;
        } else if (!s.inside) {
            REQUIRE_FALSE(tree.nodes[s.node].is_leaf()); // an element outside every leaf
            total += c.traversal_cost * area;
        }
        if (tree.nodes[s.node].is_leaf()) ++covered[s.node];
        else
            for (NodeIndex child : {tree.nodes[s.node].left, tree.nodes[s.node].right})
                pending.push_back({child, s.inside || flagged});
    }
    CHECK(std::all_of(covered.begin(), covered.end(), [](int k) { return k == 1; }));
    CHECK(leaf_count == leaves.leaf_count);
    return total;
}

ClusterTree greedy(std::span<const Box> boxes) { return LocallyOrderedBuilder::build<SurfaceArea<>>(boxes); }

} // namespace

TEST_CASE("leaf collapse: the least cost of every cut, on 200 small sets of every kind") {
    for (const std::uint32_t most : {2u, 3u, 8u}) {
        for (const double traversal : {0.5, 1.0}) {
            const LeafCollapseConfig config{most, traversal, 1.0};
            CAPTURE(most);
            CAPTURE(traversal);
            test::for_each_small_case<SurfaceArea<>>(200 / 6, 10, 77, [&](std::span<const Box> boxes) {
                for (const ClusterTree& tree : {greedy(boxes), BinnedSahBuilder::build(boxes)}) {
                    const LeafCollapse leaves = collapse_leaves(tree, boxes, config);
                    REQUIRE(leaves.leaf_root.size() == tree.nodes.size());
                    const std::vector<double> cuts = every_cut(tree, boxes, tree.root(), config);
                    const double root_area = surface_area(box_below(tree, boxes, tree.root()));
                    const double least = root_area == 0 ? 0 : *std::min_element(cuts.begin(), cuts.end()) / root_area;
                    CHECK(leaves.cost == doctest::Approx(least).epsilon(1e-12));
                    const double flags = root_area == 0 ? 0 : cost_of_flags(tree, boxes, leaves, config) / root_area;
                    CHECK(leaves.cost == doctest::Approx(flags).epsilon(1e-12));
                }
            });
        }
    }
}

TEST_CASE("leaf collapse: one element per leaf is sah_cost, and a collapse never costs more") {
    test::for_each_small_case<SurfaceArea<>>(40, 400, 78, [&](std::span<const Box> boxes) {
        const ClusterTree tree = greedy(boxes);
        const LeafCollapse single = collapse_leaves(tree, boxes, {1, 0.5, 1.0});
        CHECK(single.leaf_count == boxes.size());
        CHECK(single.cost == doctest::Approx(sah_cost(tree, boxes)).epsilon(1e-12));
        const LeafCollapse collapsed = collapse_leaves(tree, boxes);
        CHECK(collapsed.cost <= single.cost);
        CHECK(collapsed.leaf_count <= single.leaf_count);
    });
}

TEST_CASE("leaf collapse: coincident boxes make one leaf, up to the most it may hold") {
    const std::vector<Box> same(8, Box{{0, 0, 0}, {1, 2, 3}});
    const ClusterTree tree = greedy(same);
    const LeafCollapse all = collapse_leaves(tree, same);
    CHECK(all.leaf_count == 1);
    CHECK(all.leaf_root[tree.root()] == 1);
    CHECK(all.cost == doctest::Approx(8.0)); // eight tests of the root's area
    // At most 4 per leaf: the root stays a split over leaves of 4 or fewer.
    const LeafCollapse four = collapse_leaves(tree, same, {4, 0.5, 1.0});
    CHECK(four.leaf_root[tree.root()] == 0);
    CHECK(four.leaf_count >= 2);
    // Far apart, two boxes stay apart: 2 * SA(union) exceeds 0.5 SA(union) + their own areas.
    const std::vector<Box> apart{{{0, 0, 0}, {1, 1, 1}}, {{10, 0, 0}, {11, 1, 1}}};
    CHECK(collapse_leaves(greedy(apart), apart).leaf_count == 2);
}

TEST_CASE("leaf collapse: bad settings and trees are an InputError naming what is wrong") {
    const std::vector<Box> boxes{{{0, 0, 0}, {1, 1, 1}}, {{2, 0, 0}, {3, 1, 1}}, {{0, 0, 2}, {1, 1, 3}}};
    const ClusterTree tree = greedy(boxes);
    CHECK_THROWS_WITH_AS((void)collapse_leaves(tree, boxes, {0, 0.5, 1.0}),
                         "LeafCollapseConfig::max_leaf_size must be at least 1", InputError);
    CHECK_THROWS_WITH_AS((void)collapse_leaves(tree, boxes, {8, -1.0, 1.0}),
                         doctest::Contains("LeafCollapseConfig::traversal_cost must be finite"), InputError);
    CHECK_THROWS_WITH_AS((void)collapse_leaves(tree, boxes, {8, 0.5, std::numeric_limits<double>::quiet_NaN()}),
                         doctest::Contains("LeafCollapseConfig::intersection_cost must be finite"), InputError);
    CHECK_THROWS_WITH_AS((void)collapse_leaves(tree, std::span(boxes).first(2)),
                         doctest::Contains("collapse_leaves: not a cluster tree over 2 elements"), InputError);
}
