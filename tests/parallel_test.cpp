// The parallel locally-ordered builder: the greedy tree, and the same output arrays bit for bit
// for every thread count and schedule.

#include "builders.hpp"

#include <agglo/agglomerative/chain_rounds.hpp>
#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <doctest/doctest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <bit>
#include <span>
#include <string>
#include <tuple>

using namespace agglo;
using agglo::test::SetKind;

namespace {

using P3 = std::array<double, 3>;
constexpr int thread_counts[] = {1, 2, 3, 4, 8, 16};
// At 10^6 each build takes seconds: the thread counts that change the parts (2, and 4, which
// oversubscribes CI's two cores) after the 1-thread reference, which the heap tree checks; the
// 10^5 case runs 1 to 16.
constexpr int large_thread_counts[] = {2, 4};

using test::parallel_build;

template <class D>
void check_small_sets_against_naive(std::uint64_t seed_base) {
    test::for_each_small_case<D>(60, 400, seed_base, [](std::span<const typename D::Element> elements) {
        const ClusterTree reference = parallel_build<D>(elements, 1);
        test::check_greedy_clusters<D>(reference, elements);
        // Many small parts: most clusters sit near a border.
        for (int threads : {2, 3})
            CHECK(bitwise_equal(parallel_build<D>(elements, threads, 0, 2 * std::size_t(threads) + 1), reference));
    });
}

template <class D>
void check_perturbed_schedules(SetKind kind, std::size_t n, std::uint64_t seed) {
    const auto elements = test::make_set<D>(kind, n, seed);
    const ClusterTree reference = parallel_build<D>(elements, 1);
    REQUIRE(identical(reference, HeapBuilder::build<D>(elements)));
    // A sanitizer run (quick_run) tries 5 schedules per thread count: the same ones, fewer.
    const std::uint64_t schedules = test::quick_run() ? 5 : 20;
    int runs = 0, mismatches = 0;
    for (int threads : thread_counts)
        for (std::uint64_t run = 1; run <= schedules; ++run) {
            ++runs;
            mismatches += !bitwise_equal(
                parallel_build<D>(elements, threads, run * 7919 + std::uint64_t(threads), 1 + run % 9), reference);
        }
    CHECK(runs == int(schedules) * 6);
    CHECK(mismatches == 0);
}

template <class D>
void check_large_against_heap(SetKind kind, std::size_t n, std::uint64_t seed, std::span<const int> threads_to_check) {
    const auto elements = test::make_set<D>(kind, n, seed);
    const ClusterTree heap = HeapBuilder::build<D>(elements);
    const ClusterTree reference = parallel_build<D>(elements, 1);
    CHECK(identical(reference, heap));
    for (int threads : threads_to_check) {
        CAPTURE(threads);
        CHECK(bitwise_equal(parallel_build<D>(elements, threads), reference));
    }
}

template <class D>
concept ParallelAccepts = requires(std::span<const typename D::Element> s) {
    ParallelLocallyOrderedBuilder::build<D>(s);
};

} // namespace

static_assert(ParallelAccepts<SurfaceArea<>> && ParallelAccepts<Volume<>> && ParallelAccepts<Ward<P3>>);
static_assert(!ParallelAccepts<Centroid<P3>>, "centroid linkage is not reducible");

TEST_CASE("parallel: equals naive greedy on small sets, identical bytes at 1, 2, 3 threads") {
    check_small_sets_against_naive<SurfaceArea<>>(31);
    check_small_sets_against_naive<Volume<>>(32);
    check_small_sets_against_naive<Ward<P3>>(33);
}

TEST_CASE("parallel: 20 perturbed schedules x 6 thread counts give byte-identical arrays") {
    SUBCASE("surface area, random") { check_perturbed_schedules<SurfaceArea<>>(SetKind::random, 1500, 41); }
    SUBCASE("surface area, integer grid") { check_perturbed_schedules<SurfaceArea<>>(SetKind::integer_grid, 1500, 42); }
    SUBCASE("volume, duplicates") { check_perturbed_schedules<Volume<>>(SetKind::duplicates, 1500, 43); }
    SUBCASE("ward, integer grid") { check_perturbed_schedules<Ward<P3>>(SetKind::integer_grid, 1000, 44); }
    SUBCASE("ward, random") { check_perturbed_schedules<Ward<P3>>(SetKind::random, 1000, 45); }
}

TEST_CASE("parallel: identical to heap greedy on 10^5 elements at 1-16 threads") {
    SUBCASE("surface area, random") {
        check_large_against_heap<SurfaceArea<>>(SetKind::random, 100000, 51, thread_counts);
    }
    SUBCASE("volume, integer grid") {
        check_large_against_heap<Volume<>>(SetKind::integer_grid, 30000, 52, thread_counts);
    }
    SUBCASE("ward, random") { check_large_against_heap<Ward<P3>>(SetKind::random, 100000, 53, thread_counts); }
    SUBCASE("ward, duplicates") { check_large_against_heap<Ward<P3>>(SetKind::duplicates, 30000, 54, thread_counts); }
}

TEST_CASE("parallel: identical to heap greedy on 10^6 boxes at 1, 2 and 4 threads [large]") {
    check_large_against_heap<SurfaceArea<>>(SetKind::random, 1000000, 61, large_thread_counts);
}

// Duplicates, not the integer grid: at 10^6 the grid is 5832 distinct boxes, each about 170
// times, and every k-d query ties with a share of the set that grows with N (STABILITY.md,
// finding 6).
TEST_CASE("parallel: identical to heap greedy on 10^6 duplicated boxes by volume at 1, 2 and 4 threads [large]") {
    check_large_against_heap<Volume<>>(SetKind::duplicates, 1000000, 62, large_thread_counts);
}

TEST_CASE("parallel: identical to heap greedy on 10^6 points by Ward at 1, 2 and 4 threads [large]") {
    check_large_against_heap<Ward<P3>>(SetKind::random, 1000000, 63, large_thread_counts);
}

TEST_CASE("parallel: honours tbb::global_control and reports work") {
    const auto boxes = test::make_boxes(SetKind::random, 5000, 71);
    const ClusterTree reference = parallel_build<SurfaceArea<>>(boxes, 1);
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    BuildStats stats;
    ParallelLocallyOrderedBuilder::Config config;
    config.stats = &stats;
    CHECK(bitwise_equal(ParallelLocallyOrderedBuilder::build<SurfaceArea<>>(boxes, {}, config), reference));
    CHECK(stats.merges == boxes.size() - 1);
    CHECK(stats.best_match_queries >= 2 * boxes.size() - 2); // every cluster but the root asks once
    CHECK(stats.best_match_queries < 5 * boxes.size());
}

TEST_CASE("parallel: bad input and tiny inputs, in parts and in chain rounds") {
    std::vector<Box> boxes(3, Box{glm::vec3(0), glm::vec3(1)});
    boxes[1].upper.y = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_WITH_AS((void)ParallelLocallyOrderedBuilder::build<SurfaceArea<>>(boxes), "element 1: upper.y is NaN",
                         InputError);
    CHECK_THROWS_WITH_AS((void)ChainRoundsBuilder::build<SurfaceArea<>>(boxes), "element 1: upper.y is NaN",
                         InputError);
    CHECK_THROWS_AS((void)ParallelLocallyOrderedBuilder::build<SurfaceArea<>>(std::span<const Box>{}), InputError);
    CHECK_THROWS_AS((void)ChainRoundsBuilder::build<SurfaceArea<>>(std::span<const Box>{}), InputError);
    for (std::size_t n : {1u, 2u, 3u}) {
        const std::vector<Box> same(n, Box{glm::vec3(0), glm::vec3(1)});
        const ClusterTree naive = NaiveBuilder::build<SurfaceArea<>>(same);
        const ClusterTree tree = parallel_build<SurfaceArea<>>(same, 4);
        CHECK(validate(tree, n));
        CHECK(identical(tree, naive));
        const ClusterTree rounds = test::in_arena(4, [&] { return ChainRoundsBuilder::build<SurfaceArea<>>(same); });
        CHECK(validate(rounds, n));
        CHECK(identical(rounds, naive));
    }
}

TEST_CASE("parallel: a line with growing gaps (one long chain across every border)") {
    // Every point's best match is its left neighbour: one chain runs through every part, so
    // every border parks it and the phases must fall back to fewer parts. It must still
    // terminate, with the greedy tree, at any thread and part count.
    const auto [boxes, points] = test::growing_gaps_line(2000);
    const ClusterTree area = parallel_build<SurfaceArea<>>(boxes, 1);
    CHECK(identical(area, HeapBuilder::build<SurfaceArea<>>(boxes)));
    CHECK(bitwise_equal(parallel_build<SurfaceArea<>>(boxes, 3), area));
    CHECK(bitwise_equal(parallel_build<SurfaceArea<>>(boxes, 2, 0, 16), area));
    const ClusterTree ward = parallel_build<Ward<P3>>(points, 2);
    CHECK(identical(ward, HeapBuilder::build<Ward<P3>>(points)));
    CHECK(bitwise_equal(parallel_build<Ward<P3>>(points, 2, 0, 7), ward));
}

TEST_CASE("parallel: node arrays in greedy merge order, the same for every part count") {
    // The arrays do not record how the build went: internal nodes come in greedy merge order
    // (the pair key: height, then the children's smallest elements) and the child holding the
    // smaller element comes first, whatever the thread count, part count or phase sequence.
    const auto boxes = test::make_boxes(SetKind::random, 6000, 81);
    const ClusterTree reference = parallel_build<SurfaceArea<>>(boxes, 1);
    CHECK(identical(reference, HeapBuilder::build<SurfaceArea<>>(boxes)));
    const std::vector<NodeIndex> smallest = smallest_elements(reference);
    const std::size_t n = boxes.size();
    int out_of_order = 0, children_swapped = 0;
    for (std::size_t i = n; i < reference.nodes.size(); ++i) {
        const ClusterNode& node = reference.nodes[i];
        children_swapped += smallest[node.left] > smallest[node.right];
        if (i == n) continue;
        const ClusterNode& before = reference.nodes[i - 1];
        const auto key = std::tuple(node.height, smallest[node.left], smallest[node.right]);
        const auto key_before = std::tuple(before.height, smallest[before.left], smallest[before.right]);
        out_of_order += !(key_before < key);
    }
    CHECK(out_of_order == 0);
    CHECK(children_swapped == 0);
    for (std::size_t parts : {1u, 2u, 3u, 5u, 16u, 64u})
        for (int threads : {1, 2, 4}) {
            CAPTURE(parts);
            CAPTURE(threads);
            CHECK(bitwise_equal(parallel_build<SurfaceArea<>>(boxes, threads, 0, parts), reference));
        }
}
