// HybridTopBuilder: the input's maximal clusters of at most S elements come back unchanged, the
// output is a valid tree with box-area heights, the same bits for every thread count, the two
// ends (S >= N, S = 1) against independent builds, and bad input refused by name.

#include "builders.hpp"

#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/divisive/binned_sah.hpp>
#include <agglo/divisive/median_split.hpp>
#include <agglo/optimize/hybrid_top.hpp>
#include <agglo/optimize/reinsertion.hpp>

#include <doctest/doctest.h>
#include <oneapi/tbb/task_arena.h>

#include <cstdint>
#include <limits>
#include <vector>

using namespace agglo;
using agglo::test::SetKind;

namespace {

ClusterTree hybrid(const ClusterTree& tree, std::span<const Box> boxes, HybridTopConfig config, int threads = 1) {
    tbb::task_arena arena(threads);
    ClusterTree out;
    arena.execute([&] { out = HybridTopBuilder::build(tree, boxes, config); });
    return out;
}

std::vector<NodeIndex> parents(const ClusterTree& tree) {
    std::vector<NodeIndex> parent(tree.nodes.size(), no_node);
    for (NodeIndex v = 0; v < tree.nodes.size(); ++v)
        if (!tree.nodes[v].is_leaf()) parent[tree.nodes[v].left] = parent[tree.nodes[v].right] = v;
    return parent;
}

/// The subtree of v as canonical_form writes a whole tree: pre-order, the child holding the
/// smaller element first, leaves as their element, internal nodes as -1.
std::vector<std::int64_t> subtree_form(const ClusterTree& tree, NodeIndex v, const std::vector<NodeIndex>& smallest) {
    std::vector<std::int64_t> form;
    std::vector<NodeIndex> stack{v};
    while (!stack.empty()) {
        const NodeIndex u = stack.back();
        stack.pop_back();
        const ClusterNode& node = tree.nodes[u];
        if (node.is_leaf()) {
            form.push_back(std::int64_t(u));
            continue;
        }
        form.push_back(-1);
        const bool left_first = smallest[node.left] < smallest[node.right];
        stack.push_back(left_first ? node.right : node.left);
        stack.push_back(left_first ? node.left : node.right);
    }
    return form;
}

/// The maximal subtrees of `tree` with at most `s` elements: those whose parent has more.
std::vector<NodeIndex> maximal_clusters(const ClusterTree& tree, std::size_t s) {
    const std::vector<std::uint32_t> size = cluster_sizes(tree);
    const std::vector<NodeIndex> parent = parents(tree);
    std::vector<NodeIndex> roots;
    for (NodeIndex v = 0; v < tree.nodes.size(); ++v)
        if (size[v] <= s && (parent[v] == no_node || size[parent[v]] > s)) roots.push_back(v);
    return roots;
}

/// Checks that every maximal cluster of `input` with at most `s` elements is a subtree of `out`
/// with the same elements and the same shape, and that the output is a valid tree whose heights
/// are its boxes' surface areas.
void check_hybrid(const ClusterTree& input, const ClusterTree& out, std::span<const Box> boxes, std::size_t s) {
    REQUIRE(validate(out, boxes.size(), true).problem == "");
    std::vector<Box> box(out.nodes.size());
    std::copy(boxes.begin(), boxes.end(), box.begin());
    bool areas = true;
    for (NodeIndex v = NodeIndex(boxes.size()); v < out.nodes.size(); ++v) {
        REQUIRE(out.nodes[v].left < v); // post-order: children first
        REQUIRE(out.nodes[v].right < v);
        box[v] = box_union(box[out.nodes[v].left], box[out.nodes[v].right]);
        areas = areas && out.nodes[v].height == surface_area(box[v]);
    }
    CHECK(areas);
    const std::vector<NodeIndex> in_smallest = smallest_elements(input), out_smallest = smallest_elements(out);
    const std::vector<std::uint32_t> in_size = cluster_sizes(input), out_size = cluster_sizes(out);
    const std::vector<NodeIndex> out_parent = parents(out);
    std::size_t kept = 0, clusters = 0;
    for (const NodeIndex v : maximal_clusters(input, s)) {
        ++clusters;
        // The output's node holding the same elements, if any, is an ancestor of the smallest one.
        NodeIndex w = in_smallest[v];
        while (out_size[w] < in_size[v] && out_parent[w] != no_node) w = out_parent[w];
        kept += out_size[w] == in_size[v] && subtree_form(out, w, out_smallest) == subtree_form(input, v, in_smallest);
    }
    CHECK(kept == clusters);
}

/// The same tree with its internal nodes but the root numbered in reverse: parents before
/// children.
ClusterTree renumbered_backwards(const ClusterTree& tree) {
    const std::size_t n = tree.element_count(), root = tree.root();
    auto id = [&](NodeIndex v) { return v < n || v == root ? v : NodeIndex(n + root - 1 - v); };
    ClusterTree out = tree;
    for (std::size_t v = n; v < tree.nodes.size(); ++v) {
        const ClusterNode& node = tree.nodes[v];
        out.nodes[id(NodeIndex(v))] = {id(node.left), id(node.right), node.height};
    }
    return out;
}

} // namespace

TEST_CASE("hybrid top: the greedy clusters of at most S elements are kept, shape and all") {
    test::for_each_small_case<SurfaceArea<>>(24, 600, 181, [](std::span<const Box> boxes) {
        const ClusterTree greedy = LocallyOrderedBuilder::build<SurfaceArea<>>(boxes);
        for (const std::size_t s : {1, 2, 3, 8, 32, 100})
            for (const HybridTopWeight weight :
                 {HybridTopWeight::unit, HybridTopWeight::elements, HybridTopWeight::subtree_cost})
                for (const std::size_t bins : {16, 4, 0}) {
                    CAPTURE(s);
                    CAPTURE(int(weight));
                    CAPTURE(bins);
                    HybridTopConfig config;
                    config.cluster_size = s;
                    config.weight = weight;
                    config.bins = bins;
                    HybridTopStats stats;
                    config.stats = &stats;
                    const ClusterTree out = hybrid(greedy, boxes, config);
                    check_hybrid(greedy, out, boxes, s);
                    CHECK(stats.clusters == maximal_clusters(greedy, s).size());
                    CHECK(stats.largest <= s);
                }
    });
}

TEST_CASE("hybrid top: any builder's tree and numbering, the parallel greedy one included") {
    const auto boxes = test::make_boxes(SetKind::duplicates, 3000, 182);
    const ClusterTree greedy = test::parallel_build<SurfaceArea<>>(std::span<const Box>(boxes), 2);
    REQUIRE(identical(greedy, LocallyOrderedBuilder::build<SurfaceArea<>>(boxes)));
    for (const ClusterTree& tree : {greedy, MedianSplitBuilder::build(boxes), BinnedSahBuilder::build(boxes)}) {
        HybridTopConfig config;
        config.cluster_size = 16;
        const ClusterTree out = hybrid(tree, boxes, config);
        check_hybrid(tree, out, boxes, 16);
        // Parents before children: the same clusters, so the same output bit for bit.
        const ClusterTree backwards = renumbered_backwards(tree);
        REQUIRE(validate(backwards, boxes.size()).problem == "");
        REQUIRE(identical(backwards, tree));
        CHECK(bitwise_equal(hybrid(backwards, boxes, config), out));
    }
}

TEST_CASE("hybrid top: the same bits at 1, 2 and 4 threads, any grain") {
    const auto boxes = test::make_boxes(SetKind::clumps, 6000, 183);
    const ClusterTree greedy = LocallyOrderedBuilder::build<SurfaceArea<>>(boxes);
    for (const std::size_t bins : {16, 0})
        for (const HybridTopWeight weight :
             {HybridTopWeight::unit, HybridTopWeight::elements, HybridTopWeight::subtree_cost}) {
            CAPTURE(bins);
            CAPTURE(int(weight));
            HybridTopConfig config;
            config.cluster_size = 4;
            config.bins = bins;
            config.weight = weight;
            config.grain = 16;
            const ClusterTree reference = hybrid(greedy, boxes, config);
            CHECK_FALSE(identical(reference, greedy)); // the top did change: the check below means something
            for (const int threads : {2, 4}) CHECK(bitwise_equal(hybrid(greedy, boxes, config, threads), reference));
            config.grain = 4096; // everything in one task
            CHECK(bitwise_equal(hybrid(greedy, boxes, config, 4), reference));
        }
}

TEST_CASE("hybrid top: S of N or more gives the input back, S of 1 the binned SAH tree bit for bit") {
    test::for_each_small_case<SurfaceArea<>>(16, 500, 184, [](std::span<const Box> boxes) {
        const ClusterTree greedy = LocallyOrderedBuilder::build<SurfaceArea<>>(boxes);
        HybridTopConfig whole;
        whole.cluster_size = boxes.size();
        const ClusterTree same = hybrid(greedy, boxes, whole);
        CHECK(identical(same, greedy));
        // Renumbered in post-order with box-area heights, as reinsertion's zero rounds do it.
        ReinsertionConfig none;
        none.rounds = 0;
        CHECK(bitwise_equal(same, ReinsertionOptimizer::optimize(greedy, boxes, none)));
        whole.cluster_size = std::numeric_limits<std::size_t>::max();
        CHECK(bitwise_equal(hybrid(greedy, boxes, whole), same));
        // One element per cluster: every weight is 1, so the top is Wald's binned SAH over the
        // elements, whatever tree came in.
        const ClusterTree binned = BinnedSahBuilder::build(boxes);
        for (const HybridTopWeight weight :
             {HybridTopWeight::unit, HybridTopWeight::elements, HybridTopWeight::subtree_cost}) {
            HybridTopConfig single;
            single.cluster_size = 1;
            single.weight = weight;
            single.bins = BinnedSahBuilder::bin_count;
            single.grain = 8;
            CHECK(bitwise_equal(hybrid(greedy, boxes, single, 2), binned));
            CHECK(bitwise_equal(hybrid(MedianSplitBuilder::build(boxes), boxes, single), binned));
        }
    });
}

TEST_CASE("hybrid top: bad trees, boxes and settings are refused by name") {
    auto boxes = test::make_boxes(SetKind::random, 10, 185);
    const ClusterTree tree = LocallyOrderedBuilder::build<SurfaceArea<>>(boxes);
    CHECK_THROWS_WITH_AS((void)HybridTopBuilder::build(tree, std::span<const Box>(boxes).first(9)),
                         doctest::Contains("hybrid top: not a tree over the 9 elements"), InputError);
    ClusterTree cycle = tree;
    cycle.nodes.back().left = cycle.root();
    CHECK_THROWS_WITH_AS((void)HybridTopBuilder::build(cycle, boxes),
                         doctest::Contains("hybrid top: not a tree over the 10 elements"), InputError);
    HybridTopConfig config;
    config.cluster_size = 0;
    CHECK_THROWS_WITH_AS((void)HybridTopBuilder::build(tree, boxes, config),
                         "hybrid top: cluster_size 0: a kept cluster holds at least one element", InputError);
    config.cluster_size = 4;
    config.bins = 1;
    CHECK_THROWS_WITH_AS((void)HybridTopBuilder::build(tree, boxes, config),
                         "hybrid top: bins 1 must be 0 (a full sweep) or 2 to 1024", InputError);
    boxes[3].upper.z = std::numeric_limits<float>::infinity();
    CHECK_THROWS_WITH_AS((void)HybridTopBuilder::build(tree, boxes), "element 3: upper.z is infinite", InputError);
    CHECK_THROWS_WITH_AS((void)HybridTopBuilder::build(ClusterTree{}, std::span<const Box>{}),
                         "hybrid top: no elements", InputError);
}
