// Every builder the library offers for a dissimilarity produces the greedy tree: the naive
// O(N^3) loop for small sets, the heap-based builder for large ones.

#include "builders.hpp"

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/convex_hull_volume.hpp>
#include <agglo/dissimilarity/diameter.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <doctest/doctest.h>

#include <string>

using namespace agglo;
using agglo::test::SetKind;

namespace {

using P2 = std::array<double, 2>;
using P3 = std::array<double, 3>;
using P5 = std::array<double, 5>;

template <class D>
concept LocallyOrderedAccepts = requires(std::span<const typename D::Element> s) {
    LocallyOrderedBuilder::build<D>(s);
}
&&requires(std::span<const typename D::Element> s) { ParallelLocallyOrderedBuilder::build<D>(s); };

/// Heights can be checked for monotonicity exactly where d is non-decreasing as computed. Ward
/// is reducible only in exact arithmetic: its rounded heights can invert by an ulp (seen on
/// integer grids), so its trees are validated without the height order.
template <class D>
constexpr bool monotone = D::non_decreasing;

/// Runs `sets` cases of sizes 2..max_n (all four kinds in turn) and checks every accepted
/// builder against the naive greedy loop.
template <class D>
void check_against_naive(int sets, std::size_t max_n, std::uint64_t seed_base) {
    test::for_each_small_case<D>(sets, max_n, seed_base, [](std::span<const typename D::Element> elements) {
        const std::size_t n = elements.size();
        const ClusterTree naive = NaiveBuilder::build<D>(elements);
        REQUIRE(validate(naive, n, monotone<D>).problem == "");
        const ClusterTree heap = HeapBuilder::build<D>(elements);
        CHECK(validate(heap, n, monotone<D>).problem == "");
        CHECK(identical(heap, naive));
        CHECK(to_linkage(heap) == to_linkage(naive));
        if constexpr (LocallyOrderedAccepts<D>) {
            // Leaf size 1 and 2 force deep trees and many rebuilds; 16 is the default.
            for (std::uint32_t leaf_size : {1u, 2u, 16u}) {
                LocallyOrderedBuilder::Config config;
                config.index.leaf_size = leaf_size;
                const ClusterTree local = LocallyOrderedBuilder::build<D>(elements, {}, config);
                CAPTURE(leaf_size);
                CHECK(validate(local, n, monotone<D>).problem == "");
                CHECK(identical(local, naive));
                CHECK(to_linkage(local) == to_linkage(naive));
            }
            // The parallel builder accepts the same dissimilarities (default arena).
            const ClusterTree parallel = ParallelLocallyOrderedBuilder::build<D>(elements);
            CHECK(validate(parallel, n, monotone<D>).problem == "");
            CHECK(identical(parallel, naive));
        }
    });
}

} // namespace

static_assert(LocallyOrderedAccepts<SurfaceArea<>>);
static_assert(LocallyOrderedAccepts<Volume<>>);
static_assert(LocallyOrderedAccepts<Ward<P3>>);
static_assert(LocallyOrderedAccepts<Diameter<P3>>);
static_assert(LocallyOrderedAccepts<ConvexHullVolume<P3>>);
static_assert(!LocallyOrderedAccepts<Centroid<P3>>, "centroid linkage is not reducible");

TEST_CASE("surface area: heap, locally-ordered and parallel equal the naive greedy tree") {
    check_against_naive<SurfaceArea<float>>(200, 400, 11);
}
TEST_CASE("surface area in double: heap, locally-ordered and parallel equal the naive greedy tree") {
    check_against_naive<SurfaceArea<double>>(40, 200, 12);
}
TEST_CASE("volume: heap, locally-ordered and parallel equal the naive greedy tree") {
    check_against_naive<Volume<float>>(200, 400, 13);
}
TEST_CASE("ward 3D: heap, locally-ordered and parallel equal the naive greedy tree") {
    check_against_naive<Ward<P3>>(200, 400, 14);
}
TEST_CASE("ward 2D and 5D: heap, locally-ordered and parallel equal the naive greedy tree") {
    check_against_naive<Ward<P2>>(60, 200, 15);
    check_against_naive<Ward<P5>>(60, 200, 16);
}
TEST_CASE("ward on GLM points") { check_against_naive<Ward<glm::dvec3>>(20, 100, 17); }
TEST_CASE("centroid: heap equals the naive greedy tree (non-monotone, heights may invert)") {
    check_against_naive<Centroid<P3>>(200, 400, 18);
}
TEST_CASE("diameter: heap, locally-ordered and parallel equal the naive greedy tree") {
    check_against_naive<Diameter<P3>>(200, 400, 19);
}
TEST_CASE("convex hull volume: heap, locally-ordered and parallel equal the naive greedy tree (sets of 2 to 40)") {
    check_against_naive<ConvexHullVolume<P3>>(200, 40, 20);
}
