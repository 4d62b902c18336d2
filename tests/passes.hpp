#pragma once
// Helpers the tests of the passes over a finished BVH (optimize/) share: a pass run in an arena
// of its own, and the checks every pass must pass: the same bits for every thread count and
// schedule, trivial trees kept, and bad trees refused by name.

#include "builders.hpp"

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/divisive/median_split.hpp>

#include <doctest/doctest.h>

#include <cstdint>
#include <span>
#include <string>

namespace agglo::test {

/// Pass::optimize(tree, boxes, config) in an arena of `threads` threads.
template <class Pass>
ClusterTree optimized(const ClusterTree& tree, std::span<const Box> boxes, const typename Pass::Config& config = {},
                      int threads = 1) {
    return in_arena(threads, [&] { return Pass::optimize(tree, boxes, config); });
}

/// The pass gives `tree` at 2, 3 and 8 threads, under three schedules each, the bits it gives
/// at 1 thread.
template <class Pass>
void check_same_bits_for_every_schedule(const ClusterTree& tree, std::span<const Box> boxes,
                                        typename Pass::Config config) {
    const ClusterTree reference = optimized<Pass>(tree, boxes, config);
    for (int threads : {2, 3, 8})
        for (std::uint64_t run = 1; run <= 3; ++run) {
            config.schedule = {1 + 7 * run, run * 7919};
            CHECK(bitwise_equal(optimized<Pass>(tree, boxes, config, threads), reference));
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

/// The pass, named `name` in its messages, refuses `tree` over all but the last of `boxes`
/// (naming their count) and a copy of `tree` whose root is its own child.
template <class Pass>
void check_refuses_bad_trees(const ClusterTree& tree, std::span<const Box> boxes, const std::string& name) {
    const std::string message = name + ": not a tree over the " + std::to_string(boxes.size() - 1) + " elements";
    CHECK_THROWS_WITH_AS((void)Pass::optimize(tree, boxes.first(boxes.size() - 1)), doctest::Contains(message.c_str()),
                         InputError);
    ClusterTree cycle = tree;
    cycle.nodes.back().left = cycle.root();
    CHECK_THROWS_AS((void)Pass::optimize(cycle, boxes), InputError);
}

} // namespace agglo::test
