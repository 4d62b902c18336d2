// Chains in rounds over one shared k-d tree: the greedy tree, the parallel builder's bits for
// every thread count, schedule and round size, and the parallel builder's choice of it.

#include "builders.hpp"

#include <agglo/agglomerative/chain_rounds.hpp>
#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

using namespace agglo;
using agglo::test::SetKind;

namespace {

using P3 = std::array<double, 3>;
using P8 = std::array<double, 8>;

/// ChainRoundsBuilder in an arena of `threads` threads; `per_thread` queries a round per
/// thread (1: almost one chain at a time, many rounds), perturbed when `perturb_seed` != 0.
template <class D>
ClusterTree rounds_build(std::span<const typename D::Element> elements, int threads, std::size_t per_thread = 128,
                         std::uint64_t perturb_seed = 0, BuildStats* stats = nullptr, double rebuild_fraction = 0.7) {
    ChainRoundsBuilder::Config config;
    config.queries_per_thread = per_thread;
    config.grain = 1 + per_thread % 5;
    config.perturb_seed = perturb_seed;
    config.rebuild_fraction = rebuild_fraction;
    config.stats = stats;
    return test::in_arena(threads, [&] { return ChainRoundsBuilder::build<D>(elements, {}, config); });
}

template <class D>
void check_small_sets_against_naive(std::uint64_t seed_base) {
    test::for_each_small_case<D>(60, 400, seed_base, [](std::span<const typename D::Element> elements) {
        const ClusterTree reference = test::parallel_build<D>(elements, 1);
        test::check_greedy_clusters<D>(reference, elements);
        int mismatches = 0;
        for (const int threads : {1, 2, 3})
            for (const std::size_t per_thread : {1u, 4u, 128u})
                mismatches += !bitwise_equal(rounds_build<D>(elements, threads, per_thread), reference);
        CHECK(mismatches == 0);
    });
}

template <class D>
void check_perturbed_schedules(SetKind kind, std::size_t n, std::uint64_t seed) {
    const auto elements = test::make_set<D>(kind, n, seed);
    const ClusterTree reference = test::parallel_build<D>(elements, 1);
    REQUIRE(identical(reference, HeapBuilder::build<D>(elements)));
    const std::uint64_t schedules = test::quick_run() ? 3 : 8;
    int runs = 0, mismatches = 0;
    for (const int threads : {1, 2, 3, 4, 8, 16})
        for (std::uint64_t run = 1; run <= schedules; ++run) {
            ++runs;
            // Round sizes from one query to hundreds, rebuilds from never to after every few merges.
            const std::size_t per_thread = std::size_t(1) << (run % 9);
            const double rebuild = run % 3 == 0 ? 0.0 : run % 3 == 1 ? 0.7 : 0.95;
            mismatches += !bitwise_equal(
                rounds_build<D>(elements, threads, per_thread, run * 7919 + std::uint64_t(threads), nullptr, rebuild),
                reference);
        }
    CHECK(runs == int(schedules) * 6);
    CHECK(mismatches == 0);
}

} // namespace

TEST_CASE("chain rounds: equal naive greedy on small sets, the parallel builder's bytes at 1-3 threads") {
    check_small_sets_against_naive<SurfaceArea<>>(131);
    check_small_sets_against_naive<Volume<>>(132);
    check_small_sets_against_naive<Ward<P3>>(133);
    check_small_sets_against_naive<Ward<P8>>(134);
}

TEST_CASE("chain rounds: perturbed schedules, round sizes and rebuilds give byte-identical arrays") {
    SUBCASE("surface area, random") { check_perturbed_schedules<SurfaceArea<>>(SetKind::random, 1500, 141); }
    SUBCASE("surface area, integer grid") {
        check_perturbed_schedules<SurfaceArea<>>(SetKind::integer_grid, 1500, 142);
    }
    SUBCASE("volume, duplicates") { check_perturbed_schedules<Volume<>>(SetKind::duplicates, 1500, 143); }
    SUBCASE("ward, integer grid") { check_perturbed_schedules<Ward<P3>>(SetKind::integer_grid, 1000, 144); }
    SUBCASE("ward, 8 coordinates, random") { check_perturbed_schedules<Ward<P8>>(SetKind::random, 1500, 145); }
    SUBCASE("ward, 8 coordinates, duplicates") { check_perturbed_schedules<Ward<P8>>(SetKind::duplicates, 1500, 146); }
}

TEST_CASE("chain rounds: identical to heap greedy on 2 x 10^4 points in 8 coordinates at 1-4 threads") {
    const auto points = test::make_set<Ward<P8>>(SetKind::random, 20000, 151);
    const ClusterTree heap = HeapBuilder::build<Ward<P8>>(points);
    const ClusterTree reference = rounds_build<Ward<P8>>(points, 1);
    CHECK(identical(reference, heap));
    CHECK(bitwise_equal(reference, test::parallel_build<Ward<P8>>(points, 1)));
    for (const int threads : {2, 3, 4}) {
        CAPTURE(threads);
        CHECK(bitwise_equal(rounds_build<Ward<P8>>(points, threads), reference));
    }
}

TEST_CASE("chain rounds: every cluster asks at least once, in rounds, and the tree rebuilds") {
    const auto points = test::make_set<Ward<P8>>(SetKind::random, 5000, 161);
    BuildStats stats;
    const ClusterTree tree = rounds_build<Ward<P8>>(points, 2, 16, 0, &stats);
    CHECK(identical(tree, HeapBuilder::build<Ward<P8>>(points)));
    CHECK(stats.merges == points.size() - 1);
    CHECK(stats.best_match_queries >= 2 * points.size() - 2); // a cluster merges only once it has asked
    CHECK(stats.best_match_queries < 4 * points.size());
    CHECK(stats.rounds >= stats.best_match_queries / (2 * 16)); // a round asks at most 16 per thread, plus demands
    CHECK(stats.rebuilds >= 3);                                 // 0.7^k of 5000 clusters: every few hundred merges
    CHECK(stats.phases == 0);
}

TEST_CASE("chain rounds: a line with growing gaps, and all-equal elements (one chain, a round per link)") {
    // Every point's best match is its left neighbour: one chain through all of them, which the
    // rounds grow one link at a time. Copies of one box all answer the smallest element.
    const auto [boxes, points] = test::growing_gaps_line(2000);
    const ClusterTree area = rounds_build<SurfaceArea<>>(boxes, 2);
    CHECK(identical(area, HeapBuilder::build<SurfaceArea<>>(boxes)));
    CHECK(bitwise_equal(rounds_build<SurfaceArea<>>(boxes, 3, 1), area));
    const ClusterTree ward = rounds_build<Ward<P3>>(points, 2);
    CHECK(identical(ward, HeapBuilder::build<Ward<P3>>(points)));
    const std::vector<Box> same(1000, Box{glm::vec3(0), glm::vec3(1)});
    BuildStats stats;
    const ClusterTree copies = rounds_build<SurfaceArea<>>(same, 2, 128, 0, &stats);
    CHECK(identical(copies, HeapBuilder::build<SurfaceArea<>>(same)));
    CHECK(stats.best_match_queries < 4 * same.size());
}

TEST_CASE("parallel: chain rounds where queries are expensive, on 2+ threads, the same tree") {
    const auto points = test::make_set<Ward<P8>>(SetKind::random, 4000, 171);
    const auto boxes = test::make_boxes(SetKind::random, 4000, 172);
    const auto point_sample = ChainRoundsBuilder::sample_search<Ward<P8>>(points);
    const auto box_sample = ChainRoundsBuilder::sample_search<SurfaceArea<>>(boxes);
    CHECK(point_sample.evaluations > 60); // 8 coordinates: much of the sample
    CHECK(point_sample.crossing > 0.04);
    CHECK(box_sample.crossing < 0.04); // boxes in 3-D: answers near
    CHECK(box_sample.crossing >= 0);
    auto run = [](const auto& elements, int threads, double from_cost) {
        using D = std::conditional_t<std::is_same_v<typename std::decay_t<decltype(elements)>::value_type, Box>,
                                     SurfaceArea<>, Ward<P8>>;
        BuildStats stats;
        ParallelLocallyOrderedBuilder::Config config;
        config.stats = &stats;
        config.rounds_from_evaluations = from_cost;
        config.rounds_from_crossing = from_cost == 0 ? 0 : 0.04;
        const ClusterTree tree = test::in_arena(
            threads, [&] { return ParallelLocallyOrderedBuilder::build<D>(std::span(elements), {}, config); });
        return std::pair(tree, stats);
    };
    const double never = std::numeric_limits<double>::infinity();
    const auto one = run(points, 1, 60), two = run(points, 2, 60), parts = run(points, 2, never);
    CHECK(one.second.rounds == 0);
    CHECK(one.second.phases == 1);
    CHECK(two.second.rounds > 0);
    CHECK(two.second.phases == 0);
    CHECK(parts.second.rounds == 0);
    CHECK(parts.second.phases >= 1);
    CHECK(bitwise_equal(two.first, one.first));
    CHECK(bitwise_equal(parts.first, one.first));
    CHECK(identical(one.first, HeapBuilder::build<Ward<P8>>(points)));
    const auto box_default = run(boxes, 2, 60), box_rounds = run(boxes, 2, 0);
    CHECK(box_default.second.rounds == 0);
    CHECK(box_rounds.second.rounds > 0);
    CHECK(bitwise_equal(box_rounds.first, box_default.first));
}
