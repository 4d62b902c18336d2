// ReinsertionOptimizer: never a higher SAH cost, every element once, cheaper where a tree is
// poor, the same bits for every thread count, and bad input refused by name.

#include "builders.hpp"
#include "passes.hpp"

#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/divisive/binned_sah.hpp>
#include <agglo/divisive/median_split.hpp>
#include <agglo/optimize/reinsertion.hpp>
#include <agglo/render/sah_cost.hpp>

#include <doctest/doctest.h>

#include <cstdint>
#include <limits>
#include <vector>

using namespace agglo;
using agglo::test::optimized;
using agglo::test::SetKind;

namespace {

/// The trees the pass is meant for: the greedy tree and the two divisive ones.
std::vector<ClusterTree> input_trees(std::span<const Box> boxes) {
    return {LocallyOrderedBuilder::build<SurfaceArea<>>(boxes), BinnedSahBuilder::build(boxes),
            MedianSplitBuilder::build(boxes)};
}

} // namespace

TEST_CASE("reinsertion: never a higher SAH cost, every element exactly once") {
    test::for_each_small_case<SurfaceArea<>>(24, 400, 131, [](std::span<const Box> boxes) {
        for (const ClusterTree& tree : input_trees(boxes)) {
            const ReinsertionStats stats = test::check_no_higher_cost<ReinsertionOptimizer>(tree, boxes);
            CHECK(stats.moves_applied <= stats.moves_proposed);
        }
    });
}

TEST_CASE("reinsertion: a poor tree gets cheaper, rounds help, the best tree stays put") {
    const auto runs = test::check_improves_poor_tree<ReinsertionOptimizer>(132, 8);
    CHECK(runs.stats.moves_applied > 0);
    CHECK(runs.stats.moves_applied <= runs.stats.moves_proposed);
}

TEST_CASE("reinsertion: the same bits at 1, 2, 3 and 8 threads, any grain") {
    const auto boxes = test::make_boxes(SetKind::clumps, 2000, 133);
    test::check_same_bits_for_every_schedule<ReinsertionOptimizer>(input_trees(boxes), boxes, {.candidate_share = 0.2});
}

TEST_CASE("reinsertion: bad trees, boxes and settings are refused by name") {
    auto boxes = test::make_boxes(SetKind::random, 10, 134);
    const ClusterTree tree = BinnedSahBuilder::build(boxes);
    test::check_refuses_setting<ReinsertionOptimizer>(tree, boxes, {.candidate_share = 0.0},
                                                      "reinsertion: candidate_share 0.000000 must lie in (0, 1]");
    test::check_refuses_bad_trees<ReinsertionOptimizer>(tree, boxes, "reinsertion");
    boxes[3].upper.z = std::numeric_limits<float>::infinity();
    CHECK_THROWS_WITH_AS((void)ReinsertionOptimizer::optimize(tree, boxes), "element 3: upper.z is infinite",
                         InputError);
}
