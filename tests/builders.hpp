#pragma once
// Helpers the test files share to run builders: a build in an arena of its own (the parallel
// builder's, say), the check against the naive greedy tree, and the loop over seeded small
// cases of every set kind.

#include "generators.hpp"

#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/parallel.hpp>

#include <doctest/doctest.h>
#include <oneapi/tbb/task_arena.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>

namespace agglo::test {

/// make() run in an arena of `threads` threads, where the builders and passes it calls run
/// their parallel work; the tree it returns.
template <class Make>
ClusterTree in_arena(int threads, Make&& make) {
    tbb::task_arena arena(threads);
    ClusterTree tree;
    arena.execute([&] { tree = make(); });
    return tree;
}

/// Builder::build<D>(elements, {}, config) in an arena of `threads` threads, with `schedule` and
/// `stats` set in `config`.
template <class Builder, class D>
ClusterTree build_in_arena(std::span<const typename D::Element> elements, typename Builder::Config config, int threads,
                           parallel::Schedule schedule, BuildStats* stats) {
    config.schedule = schedule;
    config.stats = stats;
    return in_arena(threads, [&] { return Builder::template build<D>(elements, {}, config); });
}

/// The parallel builder in an arena of `threads` threads. `parts` != 0 fixes the part count and
/// lets parts be as small as 4 clusters, so even small inputs have many borders; 0 is the
/// default configuration. `perturb_seed` != 0 perturbs the schedule.
template <class D>
ClusterTree parallel_build(std::span<const typename D::Element> elements, int threads, std::uint64_t perturb_seed = 0,
                           std::size_t parts = 0) {
    ParallelLocallyOrderedBuilder::Config config;
    config.perturb_seed = perturb_seed;
    if (parts) {
        config.parts = parts;
        config.min_part_clusters = 4;
    }
    return in_arena(threads, [&] { return ParallelLocallyOrderedBuilder::build<D>(elements, {}, config); });
}

/// `tree` over `elements` is a valid cluster tree, its heights in order where D is
/// non-decreasing as computed, with the clusters of `naive`, the naive greedy tree.
template <class D>
void check_greedy_clusters(const ClusterTree& tree, std::span<const typename D::Element> elements,
                           const ClusterTree& naive) {
    CHECK(validate(tree, elements.size(), D::non_decreasing).problem == "");
    CHECK(identical(tree, naive));
}

/// The same check against the naive greedy tree over `elements`, built here.
template <class D>
void check_greedy_clusters(const ClusterTree& tree, std::span<const typename D::Element> elements) {
    check_greedy_clusters<D>(tree, elements, NaiveBuilder::build<D>(elements));
}

/// True when AGGLO_TEST_QUICK is set to anything but 0 (tests/sanitize.sh sets it): the
/// small-case loops then run a quarter of their cases, the same code paths at a sanitizer's
/// 10-20x cost.
inline bool quick_run() {
    static const bool quick = [] {
        const char* value = std::getenv("AGGLO_TEST_QUICK");
        return value != nullptr && std::string_view(value) != "0";
    }();
    return quick;
}

/// Calls check(elements) on `cases` seeded element sets of D, of sizes 2..max_n, the set kinds
/// in turn; kind, size and seed are captured in failure messages, so a failure replays. In a
/// quick_run(), one block of four cases (every kind once) in four: a subset of the same cases.
template <class D, class Check>
void for_each_small_case(int cases, std::size_t max_n, std::uint64_t seed_base, Check&& check) {
    Rng sizes(seed_base);
    for (int c = 0; c < cases; ++c) {
        const SetKind kind = all_set_kinds[std::size_t(c) % all_set_kinds.size()];
        const std::size_t n = 2 + sizes.below(max_n - 1);
        if (quick_run() && (c / 4) % 4 != 0) continue;
        const std::uint64_t seed = seed_base * 1000 + std::uint64_t(c);
        const auto elements = make_set<D>(kind, n, seed);
        const std::string kind_name = name(kind);
        CAPTURE(kind_name);
        CAPTURE(n);
        CAPTURE(seed);
        check(std::span<const typename D::Element>(elements));
    }
}

/// build(threads, schedule) gives at each of 1, 2, 3, 4 and 8 threads, under 10 perturbed
/// schedules each (grains 16 to 48), the bits of build(1, {}).
template <class Build>
void check_same_bits_under_perturbed_schedules(Build&& build) {
    const ClusterTree reference = build(1, parallel::Schedule{});
    int mismatches = 0;
    for (int threads : {1, 2, 3, 4, 8})
        for (std::uint64_t run = 1; run <= 10; ++run)
            mismatches += !bitwise_equal(build(threads, parallel::Schedule{16 + 8 * (run % 5), run * 7919}), reference);
    CHECK(mismatches == 0);
}

/// check.template operator()<D>(seed) for each D of Ds in turn, with the seeds first_seed,
/// first_seed + 1, ...: one check over a list of dissimilarities.
template <class... Ds, class Check>
void for_each_dissimilarity(std::uint64_t first_seed, Check&& check) {
    std::uint64_t seed = first_seed;
    (check.template operator()<Ds>(seed++), ...);
}

} // namespace agglo::test
