// The locally-ordered builder at scale: the heap builder's tree on 10^5 elements, and the work
// its nearest-neighbour chains do.

#include "generators.hpp"

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <doctest/doctest.h>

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
    // Each merge ends a chain link; every query either extends a chain or merges.
    CHECK(stats.best_match_queries == stats.chain_steps + stats.merges);
    CHECK(stats.best_match_queries < 5 * boxes.size());
    CHECK(stats.rebuilds > 0);
}
