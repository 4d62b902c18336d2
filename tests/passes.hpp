#pragma once
// Helpers the tests of the passes over a finished BVH (optimize/) share: a pass run in an arena
// of its own, and the checks every pass must pass: a poor tree improved, the same bits for every
// thread count and schedule, trivial trees kept, and bad trees refused by name.

#include "builders.hpp"

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/divisive/median_split.hpp>
#include <agglo/render/sah_cost.hpp>

#include <doctest/doctest.h>

#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace agglo::test {

/// Pass::optimize(tree, boxes, config) in an arena of `threads` threads.
template <class Pass>
ClusterTree optimized(const ClusterTree& tree, std::span<const Box> boxes, const typename Pass::Config& config = {},
                      int threads = 1) {
    return in_arena(threads, [&] { return Pass::optimize(tree, boxes, config); });
}

/// A poor tree for a pass to improve: the median-split tree over 3000 random boxes of `seed`,
/// and its SAH cost.
struct PoorTree {
    std::vector<Box> boxes;
    ClusterTree median;
    double cost = 0;
};
inline PoorTree poor_tree(std::uint64_t seed) {
    PoorTree poor{make_boxes(SetKind::random, 3000, seed), {}, 0};
    poor.median = MedianSplitBuilder::build(poor.boxes);
    poor.cost = sah_cost(poor.median, poor.boxes);
    return poor;
}

/// Runs the pass with `config` on `tree` and checks that it gives a valid tree over `boxes` of no
/// higher SAH cost, as its stats say too; returns the stats for the pass's own checks.
template <class Pass>
auto check_no_higher_cost(const ClusterTree& tree, std::span<const Box> boxes, typename Pass::Config config = {}) {
    std::remove_pointer_t<decltype(config.stats)> stats;
    config.stats = &stats;
    const ClusterTree out = optimized<Pass>(tree, boxes, config);
    CHECK(validate(out, boxes.size(), false).problem == "");
    CHECK(sah_cost(out, boxes) <= sah_cost(tree, boxes));
    CHECK(stats.cost_after <= stats.cost_before);
    return stats;
}

/// The pass gives each of `trees` at 2, 3 and 8 threads, under three schedules each, the bits
/// it gives at 1 thread.
template <class Pass>
void check_same_bits_for_every_schedule(std::span<const ClusterTree> trees, std::span<const Box> boxes,
                                        const typename Pass::Config& settings) {
    for (const ClusterTree& tree : trees) {
        typename Pass::Config config = settings;
        const ClusterTree reference = optimized<Pass>(tree, boxes, config);
        for (int threads : {2, 3, 8})
            for (std::uint64_t run = 1; run <= 3; ++run) {
                config.schedule = {1 + 7 * run, run * 7919};
                CHECK(bitwise_equal(optimized<Pass>(tree, boxes, config, threads), reference));
            }
    }
}

/// At zero rounds the pass gives back the clusters of `tree`, renumbered, and over the first two
/// of `boxes` the one tree there is.
template <class Pass>
void check_keeps_trivial_trees(const ClusterTree& tree, std::span<const Box> boxes) {
    typename Pass::Config none;
    none.rounds = 0;
    CHECK(identical(optimized<Pass>(tree, boxes, none), tree));
    const std::span<const Box> two = boxes.first(2);
    CHECK(identical(optimized<Pass>(MedianSplitBuilder::build(two), two), MedianSplitBuilder::build(two)));
}

/// A poor tree improved by one round of the pass and by `rounds` of them, with the counters of
/// the longer run.
template <class Pass>
struct PoorTreeRuns {
    PoorTree poor;
    ClusterTree after_one, after_many;
    std::remove_pointer_t<decltype(typename Pass::Config{}.stats)> stats{};
};

/// Runs the pass on poor_tree(seed) for one round and for `rounds`, and checks that each run is
/// cheaper than the last, as the counters say too, and that trivial trees are kept; returns the
/// runs for the pass's own checks.
template <class Pass>
PoorTreeRuns<Pass> check_improves_poor_tree(std::uint64_t seed, std::uint32_t rounds) {
    PoorTreeRuns<Pass> runs{poor_tree(seed), {}, {}, {}};
    const PoorTree& poor = runs.poor;
    typename Pass::Config one, many;
    one.rounds = 1;
    many.rounds = rounds;
    many.stats = &runs.stats;
    runs.after_one = optimized<Pass>(poor.median, poor.boxes, one);
    runs.after_many = optimized<Pass>(poor.median, poor.boxes, many);
    const double before = poor.cost, after_one = sah_cost(runs.after_one, poor.boxes),
                 after_many = sah_cost(runs.after_many, poor.boxes);
    CAPTURE(before);
    CAPTURE(after_one);
    CAPTURE(after_many);
    CHECK(after_one < before);
    CHECK(after_many < after_one);
    CHECK(runs.stats.cost_after < runs.stats.cost_before);
    check_keeps_trivial_trees<Pass>(poor.median, poor.boxes);
    return runs;
}

/// The pass, named `name` in its messages, refuses `tree` over all but the last of `boxes`
/// (naming their count), a copy of `tree` whose root is its own child, and the empty tree.
template <class Pass>
void check_refuses_bad_trees(const ClusterTree& tree, std::span<const Box> boxes, const std::string& name) {
    const std::string message = name + ": not a tree over the " + std::to_string(boxes.size() - 1) + " elements";
    CHECK_THROWS_WITH_AS((void)Pass::optimize(tree, boxes.first(boxes.size() - 1)), doctest::Contains(message.c_str()),
                         InputError);
    ClusterTree cycle = tree;
    cycle.nodes.back().left = cycle.root();
    CHECK_THROWS_AS((void)Pass::optimize(cycle, boxes), InputError);
    CHECK_THROWS_AS((void)Pass::optimize(ClusterTree{}, std::span<const Box>{}), InputError);
}

/// The pass refuses `config` for `tree` over `boxes` with an InputError saying `message`.
template <class Pass>
void check_refuses_setting(const ClusterTree& tree, std::span<const Box> boxes, const typename Pass::Config& config,
                           const std::string& message) {
    CHECK_THROWS_WITH_AS((void)Pass::optimize(tree, boxes, config), message.c_str(), InputError);
}

} // namespace agglo::test
