// Signed zeros: -0.0 and +0.0 compare equal but are different bits; no tree, height or summary
// may depend on which of them the input holds (DESIGN.md, "Signed zeros").

#include "builders.hpp"
#include "stability/harness.hpp"

#include <agglo/divisive/binned_sah.hpp>
#include <agglo/divisive/median_split.hpp>

#include <doctest/doctest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

using namespace agglo;
using namespace agglo::stability;

namespace {

constexpr int thread_counts[] = {1, 2, 3, 4, 8};

/// n elements of D with coordinates in {-1, 0, 1, 2}, about half of them zeros of random sign;
/// boxes get faces (lower, upper) = (+0.0, -0.0) on some axes: sorted, since they compare equal.
template <class D>
std::vector<typename D::Element> mixed_zero_set(std::size_t n, std::uint64_t seed) {
    using E = typename D::Element;
    test::Rng rng(seed);
    std::vector<E> elements(n);
    auto value = [&]() -> double {
        const int v = rng.integer(-2, 2);
        if (v == -2 || v == 0) return rng.below(2) ? -0.0 : 0.0;
        return double(v);
    };
    for (E& e : elements) {
        if constexpr (requires { e.lower; }) {
            using T = typename E::coordinate_type;
            for (int k = 0; k < 3; ++k) {
                T a = T(value()), b = T(value());
                if (b < a) std::swap(a, b);
                if (a == 0 && b == 0 && rng.below(2)) a = T(0.0), b = T(-0.0);
                e.lower[k] = a;
                e.upper[k] = b;
            }
        } else {
            for_each_coordinate(e, [&](auto& c) { c = static_cast<std::remove_reference_t<decltype(c)>>(value()); });
        }
    }
    return elements;
}

/// The tree of `build` on the mixed set: heights d(children) bit for bit, no -0.0 in any
/// summary (check_summaries), and bitwise_equal to the tree of the set with +0.0 only.
template <class D, class Build>
void check_builder(const char* builder, std::span<const typename D::Element> mixed,
                   std::span<const typename D::Element> positive, Build&& build) {
    CAPTURE(builder);
    const ClusterTree tree = build(mixed);
    CHECK(check_summaries<D>(tree, mixed) == "");
    CHECK(bitwise_equal(tree, build(positive)));
}

} // namespace

TEST_CASE_TEMPLATE("signed zeros: d is symmetric bit for bit and no tree depends on a zero's sign", D,
                   SurfaceArea<float>, SurfaceArea<double>, Volume<float>, Volume<double>, Ward<P3>, Ward<glm::vec3>,
                   Centroid<P3>, Diameter<P3>, ConvexHullVolume<glm::vec3>) {
    const tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 8);
    constexpr bool small = std::is_same_v<D, Diameter<P3>> || std::is_same_v<D, ConvexHullVolume<glm::vec3>>;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        CAPTURE(seed);
        const auto mixed = mixed_zero_set<D>(small ? 30 : 90, seed);
        const auto positive = zeros_made_positive<typename D::Element>(mixed);
        REQUIRE(!positive.empty());

        // Leaves, and clusters of two, against each other in both orders.
        std::vector<typename D::Summary> summaries;
        for (const auto& e : mixed) summaries.push_back(D::leaf(e));
        for (std::size_t i = 0; i + 1 < mixed.size(); i += 2)
            summaries.push_back(D::merge(summaries[i], summaries[i + 1]));
        for (const auto& s : summaries) REQUIRE(!has_negative_zero(s));
        for (std::size_t i = 0; i < summaries.size(); ++i)
            for (std::size_t j = 0; j < i; ++j)
                REQUIRE(std::bit_cast<std::uint64_t>(double(D::distance(summaries[i], summaries[j]))) ==
                        std::bit_cast<std::uint64_t>(double(D::distance(summaries[j], summaries[i]))));

        using E = typename D::Element;
        check_builder<D>("naive", mixed, positive, [](std::span<const E> e) { return NaiveBuilder::build<D>(e); });
        check_builder<D>("heap", mixed, positive, [](std::span<const E> e) { return HeapBuilder::build<D>(e); });
        if constexpr (ReducibleDissimilarity<D>) {
            check_builder<D>("local", mixed, positive,
                             [](std::span<const E> e) { return LocallyOrderedBuilder::build<D>(e); });
            const ClusterTree one = test::parallel_build<D>(mixed, 1, 0, 3);
            for (const int threads : thread_counts) {
                CAPTURE(threads);
                check_builder<D>("parallel", mixed, positive, [threads](std::span<const E> e) {
                    return test::parallel_build<D>(e, threads, 0, std::size_t(threads) + 2);
                });
                CHECK(bitwise_equal(test::parallel_build<D>(mixed, threads, 0, std::size_t(threads) + 2), one));
            }
        }
    }
}

TEST_CASE("signed zeros: the divisive trees do not depend on a zero's sign, at any thread count") {
    const tbb::global_control workers(tbb::global_control::max_allowed_parallelism, 8);
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        CAPTURE(seed);
        const std::vector<Box> mixed = mixed_zero_set<SurfaceArea<float>>(3000, seed);
        const std::vector<Box> positive = zeros_made_positive<Box>(mixed);
        auto divisive = [](auto builder, std::span<const Box> boxes, int threads) {
            typename decltype(builder)::Config config;
            config.grain = 16;
            tbb::task_arena arena(threads);
            ClusterTree tree;
            arena.execute([&] { tree = decltype(builder)::build(boxes, config); });
            return tree;
        };
        const ClusterTree sah = divisive(BinnedSahBuilder{}, positive, 1),
                          median = divisive(MedianSplitBuilder{}, positive, 1);
        for (const int threads : thread_counts) {
            CAPTURE(threads);
            CHECK(bitwise_equal(divisive(BinnedSahBuilder{}, mixed, threads), sah));
            CHECK(bitwise_equal(divisive(MedianSplitBuilder{}, mixed, threads), median));
        }
    }
}
