// TreeletOptimizer: never a higher SAH cost, every element once, the optimal tree wherever one
// treelet covers the whole tree (against an enumeration of every merge order), the same bits
// for every thread count, and bad input refused by name.

#include "builders.hpp"
#include "passes.hpp"

#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/divisive/binned_sah.hpp>
#include <agglo/divisive/median_split.hpp>
#include <agglo/optimize/reinsertion.hpp>
#include <agglo/optimize/treelet.hpp>
#include <agglo/render/sah_cost.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

using namespace agglo;
using agglo::test::optimized;
using agglo::test::SetKind;

namespace {

/// The trees the pass is meant for: the greedy tree, the two divisive ones and a chain.
std::vector<ClusterTree> input_trees(std::span<const Box> boxes) {
    ClusterTree chain;
    chain.nodes.resize(2 * boxes.size() - 1);
    NodeIndex below = 0;
    for (NodeIndex i = 1; i < boxes.size(); ++i) {
        const auto parent = NodeIndex(boxes.size() - 1 + i);
        chain.nodes[parent] = {below, i, double(i)};
        below = parent;
    }
    return {LocallyOrderedBuilder::build<SurfaceArea<>>(boxes), BinnedSahBuilder::build(boxes),
            MedianSplitBuilder::build(boxes), chain};
}

/// The sum of the internal nodes' surface areas.
double internal_area(const ClusterTree& tree, std::span<const Box> boxes) {
    std::vector<Box> box(boxes.begin(), boxes.end());
    box.resize(tree.nodes.size());
    double total = 0.0;
    // Children come before parents in the output's post-order numbering.
    for (std::size_t v = boxes.size(); v < tree.nodes.size(); ++v) {
        box[v] = box_union(box[tree.nodes[v].left], box[tree.nodes[v].right]);
        total += surface_area(box[v]);
    }
    return total;
}

/// The least internal area over every binary tree on `clusters`, by trying every pair to merge
/// first, recursively (every tree arises from some merge order).
double least_internal_area(std::vector<Box> clusters) {
    if (clusters.size() < 2) return 0.0;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < clusters.size(); ++a)
        for (std::size_t b = a + 1; b < clusters.size(); ++b) {
            std::vector<Box> rest;
            for (std::size_t k = 0; k < clusters.size(); ++k)
                if (k != a && k != b) rest.push_back(clusters[k]);
            const Box merged = box_union(clusters[a], clusters[b]);
            rest.push_back(merged);
            best = std::min(best, surface_area(merged) + least_internal_area(rest));
        }
    return best;
}

} // namespace

TEST_CASE("treelets: never a higher SAH cost, every element exactly once") {
    test::for_each_small_case<SurfaceArea<>>(24, 400, 141, [](std::span<const Box> boxes) {
        for (const ClusterTree& tree : input_trees(boxes))
            for (const std::uint32_t leaves : {3u, 7u, 10u}) {
                TreeletConfig config;
                config.treelet_leaves = leaves;
                const TreeletStats stats = test::check_no_higher_cost<TreeletOptimizer>(tree, boxes, config);
                CHECK(stats.restructured <= stats.treelets);
                CHECK(stats.rounds <= config.rounds);
            }
    });
}

TEST_CASE("treelets: one treelet over the whole tree gives the optimal tree") {
    for (const SetKind kind : test::all_set_kinds)
        for (std::size_t n = 3; n <= 7; ++n)
            for (std::uint64_t seed = 0; seed < 6; ++seed) {
                const auto boxes = test::make_boxes(kind, n, 142 + 10 * seed + n);
                const double optimum = least_internal_area(boxes);
                for (const ClusterTree& tree : input_trees(boxes)) {
                    TreeletConfig config;
                    config.rounds = 1;
                    config.treelet_leaves = 7;
                    const ClusterTree out = optimized<TreeletOptimizer>(tree, boxes, config);
                    CAPTURE(test::name(kind));
                    CAPTURE(n);
                    CAPTURE(seed);
                    CHECK(validate(out, boxes.size(), false).problem == "");
                    // The rebuild is kept only for a gain beyond rounding, so equal within it.
                    CHECK(internal_area(out, boxes) <= optimum * (1.0 + 1e-12));
                }
            }
}

TEST_CASE("treelets: a poor tree gets cheaper, rounds help, the result is stable") {
    constexpr std::uint32_t rounds = 20;
    const auto runs = test::check_improves_poor_tree<TreeletOptimizer>(143, rounds);
    const std::vector<Box>& boxes = runs.poor.boxes;
    CHECK(runs.stats.restructured > 0);
    // A sweep that rebuilds nothing ends the pass, and a converged tree stays as it is.
    if (runs.stats.rounds < rounds) {
        TreeletConfig one;
        one.rounds = 1;
        CHECK(identical(optimized<TreeletOptimizer>(runs.after_many, boxes, one), runs.after_many));
    }
    // It composes with reinsertion: a tree after both is no more costly than after either.
    const ClusterTree passed = ReinsertionOptimizer::optimize(runs.poor.median, boxes);
    CHECK(sah_cost(optimized<TreeletOptimizer>(passed, boxes), boxes) <= sah_cost(passed, boxes));
}

TEST_CASE("treelets: the same bits at 1, 2, 3 and 8 threads, any grain") {
    for (const SetKind kind : {SetKind::clumps, SetKind::integer_grid}) {
        const auto boxes = test::make_boxes(kind, 2000, 144);
        test::check_same_bits_for_every_schedule<TreeletOptimizer>(input_trees(boxes), boxes, {.rounds = 4});
    }
}

TEST_CASE("treelets: bad trees, boxes and settings are refused by name") {
    auto boxes = test::make_boxes(SetKind::random, 10, 145);
    const ClusterTree tree = BinnedSahBuilder::build(boxes);
    test::check_refuses_bad_trees<TreeletOptimizer>(tree, boxes, "treelets");
    for (const std::uint32_t leaves : {2u, 11u})
        test::check_refuses_setting<TreeletOptimizer>(tree, boxes, {.treelet_leaves = leaves},
                                                      "treelets: treelet_leaves " + std::to_string(leaves) +
                                                          " must lie in [3, 10]");
    boxes[3].lower.y = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_WITH_AS((void)TreeletOptimizer::optimize(tree, boxes), doctest::Contains("element 3"), InputError);
}
