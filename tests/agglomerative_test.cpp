// Every builder the library offers for a dissimilarity produces the greedy tree: the naive
// O(N^3) loop for small sets, the heap-based builder for large ones.

#include "builders.hpp"

#include <agglo/agglomerative/chain_rounds.hpp>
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
#include <vector>

using namespace agglo;
using agglo::test::SetKind;

namespace {

using P3 = std::array<double, 3>;

template <class D>
concept LocallyOrderedAccepts = requires(std::span<const typename D::Element> s) {
    LocallyOrderedBuilder::build<D>(s);
}
&&requires(std::span<const typename D::Element> s) { ParallelLocallyOrderedBuilder::build<D>(s); }
&&requires(std::span<const typename D::Element> s) { ChainRoundsBuilder::build<D>(s); };

/// Heights can be checked for monotonicity exactly where d is non-decreasing as computed. Ward
/// is reducible only in exact arithmetic: where d comes from rounded centroids its heights can
/// invert by an ulp, so its trees are validated without the height order (on integer sums d
/// is the exact value rounded, and the test below checks the order there).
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
        test::check_greedy_clusters<D>(heap, elements, naive);
        CHECK(to_linkage(heap) == to_linkage(naive));
        if constexpr (LocallyOrderedAccepts<D>) {
            // Leaf size 1 and 2 force deep trees and many rebuilds; 16 is the default.
            for (std::uint32_t leaf_size : {1u, 2u, 16u}) {
                LocallyOrderedBuilder::Config config;
                config.index.leaf_size = leaf_size;
                const ClusterTree local = LocallyOrderedBuilder::build<D>(elements, {}, config);
                CAPTURE(leaf_size);
                test::check_greedy_clusters<D>(local, elements, naive);
                CHECK(to_linkage(local) == to_linkage(naive));
            }
            // The parallel builder and the chain rounds accept the same dissimilarities (default
            // arena; rounds of two queries per thread).
            const ClusterTree parallel = ParallelLocallyOrderedBuilder::build<D>(elements);
            test::check_greedy_clusters<D>(parallel, elements, naive);
            ChainRoundsBuilder::Config rounds;
            rounds.queries_per_thread = 2;
            test::check_greedy_clusters<D>(ChainRoundsBuilder::build<D>(elements, {}, rounds), elements, naive);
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
static_assert(sizeof(Centroid<P3>::Summary) == 7 * sizeof(double), "only Ward's summaries carry the integer flag");

namespace {

/// One row of the table below: metric D, `Sets` cases of 2 to MaxN elements from seed `Seed`.
template <class D, int Sets, std::size_t MaxN, std::uint64_t Seed>
struct NaiveCase {
    using Metric = D;
    static constexpr int sets = Sets;
    static constexpr std::size_t max_n = MaxN;
    static constexpr std::uint64_t seed = Seed;
};

} // namespace

// Centroid linkage is not monotone (heights may invert): only the heap builder takes it. The
// convex hull's cost per evaluation keeps its sets at 40 elements.
TEST_CASE_TEMPLATE("every builder that accepts the metric equals the naive greedy tree", Case,
                   NaiveCase<SurfaceArea<float>, 200, 400, 11>, NaiveCase<SurfaceArea<double>, 40, 200, 12>,
                   NaiveCase<Volume<float>, 200, 400, 13>, NaiveCase<Ward<P3>, 200, 400, 14>,
                   NaiveCase<Ward<test::Point<2>>, 60, 200, 15>, NaiveCase<Ward<test::Point<5>>, 60, 200, 16>,
                   NaiveCase<Ward<glm::dvec3>, 20, 100, 17>, NaiveCase<Centroid<P3>, 200, 400, 18>,
                   NaiveCase<Diameter<P3>, 200, 400, 19>, NaiveCase<ConvexHullVolume<P3>, 200, 40, 20>) {
    const std::uint64_t seed = Case::seed; // names the row in a failure
    CAPTURE(seed);
    check_against_naive<typename Case::Metric>(Case::sets, Case::max_n, seed);
}

namespace {

/// `sets` point sets of 3 to max_n points with coordinates 0..largest (three-way ties at
/// non-zero d are common): every exact builder that accepts Ward gives the naive tree, bit for
/// bit in the clusters and heights, and the parallel one the same for 1 to 4 threads.
template <class P>
void ward_on_small_integers(int sets, std::uint64_t seed, int largest, int max_n) {
    using D = Ward<P>;
    test::Rng rng(seed);
    for (int s = 0; s < sets; ++s) {
        std::vector<P> points(std::size_t(rng.integer(3, max_n)));
        for (P& p : points)
            for (std::size_t k = 0; k < PointTraits<P>::dimension; ++k)
                p[static_cast<decltype(0)>(k)] = static_cast<typename PointTraits<P>::Scalar>(rng.integer(0, largest));
        CAPTURE(s);
        const ClusterTree naive = NaiveBuilder::build<D>(points);
        CHECK(validate(naive, points.size(), true).problem == "");
        CHECK(identical(HeapBuilder::build<D>(points), naive));
        CHECK(identical(LocallyOrderedBuilder::build<D>(points), naive));
        const ClusterTree one = test::parallel_build<D>(points, 1, 0, 3);
        CHECK(identical(one, naive));
        for (int threads : {2, 3, 4}) CHECK(bitwise_equal(test::parallel_build<D>(points, threads, 0, 3), one));
    }
}

} // namespace

TEST_CASE("ward on small integers: a three-way tie at d = 2 stays a tie (found by fuzz_engine)") {
    // (1,2,3) against {(1,2,5), (2,3,4), (2,3,4)}: exactly 2, as are (1,2,3)-(2,3,4) and
    // (1,2,5)-{(2,3,4) x 2}; from the rounded centroid (5/3, 8/3, 13/3) d was 2 - 4.4e-16.
    using D = Ward<glm::vec3>;
    const D::Summary merged = D::merge(D::leaf({1, 2, 5}), D::merge(D::leaf({2, 3, 4}), D::leaf({2, 3, 4})));
    CHECK(D::distance(D::leaf({1, 2, 3}), merged) == 2.0);
    CHECK(D::distance(merged, D::leaf({1, 2, 3})) == 2.0);
    CHECK(D::distance(D::leaf({1, 2, 3}), D::leaf({1, 2, 4})) == 0.5);
    CHECK(D::distance(D::leaf({0.5f, 0, 0}), D::leaf({0, 0, 0})) == 0.125); // not integers: from the centroids
    const std::vector<glm::vec3> points{{0, 1, 2}, {3, 4, 5}, {6, 7, 0}, {1, 2, 5}, {0, 5, 6},
                                        {7, 0, 1}, {2, 3, 4}, {5, 6, 7}, {0, 1, 2}, {3, 4, 5},
                                        {6, 7, 0}, {1, 2, 3}, {4, 5, 6}, {7, 0, 1}, {2, 3, 4}};
    const ClusterTree naive = NaiveBuilder::build<D>(points);
    CHECK(identical(LocallyOrderedBuilder::build<D>(points), naive));
    for (int threads : {1, 2, 3, 4}) CHECK(identical(test::parallel_build<D>(points, threads, 0, 3), naive));
}

TEST_CASE("ward on small integers: every exact builder gives the naive tree, any thread count") {
    // With d from rounded centroids, one set of each of the first three runs left the greedy
    // tree (measured before the fix: DESIGN.md, "Ward on integer coordinates: one rounding").
    const int sets = test::quick_run() ? 75 : 300;
    ward_on_small_integers<P3>(sets, 21, 4, 160);
    ward_on_small_integers<glm::vec3>(sets, 22, 3, 160);
    ward_on_small_integers<test::Point<5>>(sets, 24, 3, 160);
    ward_on_small_integers<test::Point<2>>(sets, 23, 7, 48);
}
