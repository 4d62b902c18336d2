// The locally-ordered builder at scale: the heap builder's tree on 10^5 elements, the work its
// nearest-neighbour chains do, and the answers its merges decide.

#include "generators.hpp"

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <doctest/doctest.h>
#include <tbb/task_arena.h>

#include <array>

using namespace agglo;
using agglo::test::SetKind;

namespace {
using P3 = std::array<double, 3>;
} // namespace

TEST_CASE("locally-ordered equals heap-based on 10^5 elements") {
    constexpr std::size_t n = 100000;
    SUBCASE("surface area, random boxes") {
        const auto boxes = test::make_boxes(SetKind::random, n, 101);
        CHECK(identical(LocallyOrderedBuilder::build<SurfaceArea<>>(boxes), HeapBuilder::build<SurfaceArea<>>(boxes)));
    }
    SUBCASE("surface area, integer grid boxes (ties)") {
        const auto boxes = test::make_boxes(SetKind::integer_grid, n, 102);
        CHECK(identical(LocallyOrderedBuilder::build<SurfaceArea<>>(boxes), HeapBuilder::build<SurfaceArea<>>(boxes)));
    }
    SUBCASE("volume, duplicated boxes") {
        const auto boxes = test::make_boxes(SetKind::duplicates, n, 103);
        CHECK(identical(LocallyOrderedBuilder::build<Volume<>>(boxes), HeapBuilder::build<Volume<>>(boxes)));
    }
    SUBCASE("ward, random 3D points") {
        const auto points = test::make_points<3>(SetKind::random, n, 104);
        CHECK(identical(LocallyOrderedBuilder::build<Ward<P3>>(points), HeapBuilder::build<Ward<P3>>(points)));
    }
    SUBCASE("ward, integer grid points (ties)") {
        const auto points = test::make_points<3>(SetKind::integer_grid, n, 105);
        CHECK(identical(LocallyOrderedBuilder::build<Ward<P3>>(points), HeapBuilder::build<Ward<P3>>(points)));
    }
}

TEST_CASE("work counters: locally-ordered needs a few best-match queries per element") {
    const auto boxes = test::make_boxes(SetKind::random, 20000, 7);
    BuildStats stats;
    LocallyOrderedBuilder::Config config;
    config.stats = &stats;
    const ClusterTree tree = LocallyOrderedBuilder::build<SurfaceArea<>>(boxes, {}, config);
    CHECK(stats.merges == boxes.size() - 1);
    // Each merge ends a chain link; every answer, a query's or one a merge decided, either
    // extends a chain or merges.
    CHECK(stats.best_match_queries + stats.merge_decided == stats.chain_steps + stats.merges);
    CHECK(stats.best_match_queries < 5 * boxes.size());
    CHECK(stats.rebuilds > 0);
}

// Copies of one box merge into that box, so the cluster below them in the chain keeps its d and
// takes the merged cluster without a query (DESIGN.md, "Answers a merge decides").
TEST_CASE("answers a merge decides: taken on duplicated boxes, the trees unchanged") {
    const auto boxes = test::make_boxes(SetKind::duplicates, 30000, 9);
    const ClusterTree reference = HeapBuilder::build<SurfaceArea<>>(boxes);
    BuildStats local_stats;
    LocallyOrderedBuilder::Config config;
    config.stats = &local_stats;
    CHECK(identical(LocallyOrderedBuilder::build<SurfaceArea<>>(boxes, {}, config), reference));
    CHECK(local_stats.merge_decided > 0);
    CHECK(local_stats.best_match_queries + local_stats.merge_decided == local_stats.chain_steps + local_stats.merges);
    for (int threads : {1, 2, 3}) {
        INFO("threads = ", threads);
        BuildStats stats;
        ParallelLocallyOrderedBuilder::Config parallel_config;
        parallel_config.stats = &stats;
        tbb::task_arena arena(threads);
        const ClusterTree tree = arena.execute(
            [&] { return ParallelLocallyOrderedBuilder::build<SurfaceArea<>>(boxes, {}, parallel_config); });
        CHECK(identical(tree, reference));
        CHECK(stats.merge_decided > 0);
    }
    const auto small = test::make_boxes(SetKind::duplicates, 60, 10);
    BuildStats small_stats;
    config.stats = &small_stats;
    CHECK(identical(LocallyOrderedBuilder::build<SurfaceArea<>>(small, {}, config),
                    NaiveBuilder::build<SurfaceArea<>>(small)));
    CHECK(small_stats.merge_decided > 0);
}
