// AacBuilder: the greedy tree when one subset holds every element, a valid tree of its own below
// that, the same bits for every thread count and schedule, and its settings refused by name.

#include "builders.hpp"

#include <agglo/agglomerative/aac.hpp>
#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/core/morton.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/render/sah_cost.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

using namespace agglo;
using agglo::test::SetKind;

namespace {

using P3 = std::array<double, 3>;

struct AacSetting {
    std::uint32_t delta;
    double epsilon;
};

template <class D>
ClusterTree aac(std::span<const typename D::Element> elements, AacSetting setting, int threads = 1,
                parallel::Schedule schedule = {}, BuildStats* stats = nullptr) {
    AacBuilder::Config config;
    config.delta = setting.delta;
    config.epsilon = setting.epsilon;
    return test::build_in_arena<AacBuilder, D>(elements, config, threads, schedule, stats);
}

/// One subset over everything: the greedy loop itself, for any d, heights included.
template <class D>
void check_one_subset_is_greedy(std::uint64_t seed_base) {
    test::for_each_small_case<D>(40, 300, seed_base, [](std::span<const typename D::Element> elements) {
        const ClusterTree naive = NaiveBuilder::build<D>(elements);
        const AacSetting whole{static_cast<std::uint32_t>(elements.size() + 1), 0.1};
        const ClusterTree tree = aac<D>(elements, whole);
        test::check_greedy_clusters<D>(tree, elements, naive);
        CHECK(to_linkage(tree) == to_linkage(naive));
    });
}

template <class D>
void check_subsets_are_deterministic(std::uint64_t seed_base) {
    test::for_each_small_case<D>(24, 400, seed_base, [](std::span<const typename D::Element> elements) {
        for (const AacSetting setting :
             {AacSetting{2, 0.5}, AacSetting{4, 0.2}, AacSetting{20, 0.1}, AacSetting{9, 0}}) {
            CAPTURE(setting.delta);
            CAPTURE(setting.epsilon);
            BuildStats stats;
            const ClusterTree tree = aac<D>(elements, setting, 1, {}, &stats);
            // Subsets can invert heights; the tree itself must be whole.
            CHECK(validate(tree, elements.size(), false).problem == "");
            CHECK(stats.merges == elements.size() - 1);
            // Grain 16: subsets above 16 elements are split into tasks.
            for (int threads : {2, 3, 8}) CHECK(bitwise_equal(aac<D>(elements, setting, threads, {16, 5}), tree));
        }
    });
}

/// AAC's recursion written plainly, the oracle of the builder's cached matrices and best
/// matches: the builder's Morton order and plan, each subset's clusters merged by the naive
/// greedy step (every pair, the smallest pair key), ids in the plan's order.
template <class D>
ClusterTree reference_aac(std::span<const typename D::Element> elements, AacSetting setting) {
    using State = detail::MergeState<D>;
    using Entry = typename State::Entry;
    AacBuilder::Config config;
    config.delta = setting.delta;
    config.epsilon = setting.epsilon;
    State state(elements);
    const detail::MortonOrder<D> order = detail::morton_order<D>(elements, config.schedule);
    const detail::AacPlan plan(order.codes, config);
    const auto run = [&](const auto& self, std::uint32_t index, std::uint32_t first_id) -> std::vector<Entry> {
        const detail::AacSubset& subset = plan.subsets[index];
        std::vector<Entry> clusters;
        if (subset.mid == subset.last) {
            clusters.assign(order.leaves.begin() + std::ptrdiff_t(subset.first),
                            order.leaves.begin() + std::ptrdiff_t(subset.last));
        } else {
            clusters = self(self, subset.lower, first_id);
            const std::vector<Entry> upper = self(self, subset.upper, first_id + plan.subsets[subset.lower].merges);
            clusters.insert(clusters.end(), upper.begin(), upper.end());
            first_id += plan.subsets[subset.lower].merges + plan.subsets[subset.upper].merges;
        }
        while (clusters.size() > subset.kept) {
            std::size_t best_p = 0, best_q = 1;
            auto best_key = PairKey<typename D::Scalar>::of(D::distance(clusters[0].summary, clusters[1].summary),
                                                            clusters[0].min_element, clusters[1].min_element);
            for (std::size_t p = 0; p < clusters.size(); ++p)
                for (std::size_t q = p + 1; q < clusters.size(); ++q) {
                    const auto key =
                        PairKey<typename D::Scalar>::of(D::distance(clusters[p].summary, clusters[q].summary),
                                                        clusters[p].min_element, clusters[q].min_element);
                    if (key < best_key) best_key = key, best_p = p, best_q = q;
                }
            const bool p_left = clusters[best_p].min_element < clusters[best_q].min_element;
            clusters[best_p] = state.merge_into(first_id++, clusters[p_left ? best_p : best_q],
                                                clusters[p_left ? best_q : best_p], best_key.d);
            clusters.erase(clusters.begin() + std::ptrdiff_t(best_q));
        }
        return clusters;
    };
    run(run, 0, static_cast<std::uint32_t>(elements.size()));
    return std::move(state.tree);
}

template <class D>
void check_subsets_match_the_reference(std::uint64_t seed_base) {
    test::for_each_small_case<D>(24, 400, seed_base, [](std::span<const typename D::Element> elements) {
        for (const AacSetting setting :
             {AacSetting{2, 0.5}, AacSetting{4, 0.2}, AacSetting{8, 0.2}, AacSetting{20, 0.1}, AacSetting{9, 0}}) {
            CAPTURE(setting.delta);
            CAPTURE(setting.epsilon);
            CHECK(bitwise_equal(aac<D>(elements, setting), reference_aac<D>(elements, setting)));
        }
    });
}

} // namespace

TEST_CASE("aac: every subset's merges are its naive greedy merges, ids in the plan's order") {
    // The cached pair matrices, the halves' best matches handed up and the scans over merged
    // places must not change one merge: the plain recursion is the oracle.
    test::for_each_dissimilarity<SurfaceArea<>, Volume<double>, Ward<P3>, Centroid<P3>>(
        121, []<class D>(std::uint64_t seed) { check_subsets_match_the_reference<D>(seed); });
}

TEST_CASE("aac: one subset over every element gives the greedy tree, for any d") {
    test::for_each_dissimilarity<SurfaceArea<>, Volume<>, Ward<P3>, Centroid<P3>>(
        101, []<class D>(std::uint64_t seed) { check_one_subset_is_greedy<D>(seed); });
}

TEST_CASE("aac: a subset above the pair matrix's size gives the greedy tree too") {
    // delta > N: one subset of more clusters than detail::aac_matrix_clusters, searched without
    // the matrix; the exact greedy tree is the oracle.
    const std::size_t n = detail::aac_matrix_clusters + 200;
    const auto boxes = test::make_boxes(SetKind::clumps, n, 111);
    const ClusterTree greedy = HeapBuilder::build<SurfaceArea<>>(boxes);
    BuildStats stats;
    const ClusterTree tree = aac<SurfaceArea<>>(boxes, {static_cast<std::uint32_t>(n + 1), 0.1}, 1, {}, &stats);
    CHECK(identical(tree, greedy));
    CHECK(to_linkage(tree) == to_linkage(greedy));
    CHECK(stats.distance_evaluations > n * (n - 1) / 2); // re-searches evaluate again
}

TEST_CASE("aac: the halves' pair matrices are reused, not re-evaluated") {
    // Below the matrix size a subset evaluates the pairs across its halves (and within a half
    // that merged nothing) and each merged cluster against the others, nothing more: counted
    // from the plan, against every pair of every subset's inputs without the reuse.
    const auto boxes = test::make_boxes(SetKind::random, 3000, 112);
    BuildStats stats;
    const ClusterTree tree = aac<SurfaceArea<>>(boxes, {20, 0.1}, 1, {}, &stats);
    CHECK(validate(tree, boxes.size(), false).problem == "");
    const auto codes = morton_codes(boxes.size(), 3, parallel::Schedule{}, [&](std::size_t i, std::size_t a) {
        return SurfaceArea<>::key(SurfaceArea<>::leaf(boxes[i]), a);
    });
    std::vector<std::uint64_t> sorted_codes;
    for (const CodedIndex& c : sorted_by_code(codes)) sorted_codes.push_back(c.code);
    const detail::AacPlan plan(sorted_codes, AacBuilder::Config{});
    const auto pairs = [](std::uint64_t k) { return k * (k - 1) / 2; };
    const auto inputs = [&](const detail::AacSubset& s) -> std::uint64_t {
        return s.mid == s.last ? s.last - s.first : plan.subsets[s.lower].kept + plan.subsets[s.upper].kept;
    };
    const auto merges_here = [&](const detail::AacSubset& s) { return inputs(s) > s.kept; };
    std::uint64_t expected = 0, without_reuse = 0;
    for (const detail::AacSubset& s : plan.subsets) {
        if (!merges_here(s)) continue;
        const std::uint64_t m = inputs(s);
        REQUIRE(m <= detail::aac_matrix_clusters);
        std::uint64_t initial = pairs(m);
        if (s.mid != s.last) {
            const detail::AacSubset &lower = plan.subsets[s.lower], &upper = plan.subsets[s.upper];
            initial = std::uint64_t{lower.kept} * upper.kept + (merges_here(lower) ? 0 : pairs(lower.kept)) +
                      (merges_here(upper) ? 0 : pairs(upper.kept));
        }
        std::uint64_t unions = 0;
        for (std::uint64_t size = m; size > s.kept; --size) unions += size - 2;
        expected += initial + unions;
        without_reuse += pairs(m) + unions;
    }
    CAPTURE(without_reuse);
    CHECK(stats.distance_evaluations == expected);
    CHECK(expected < without_reuse);
}

TEST_CASE("aac: small subsets give valid trees, the same bits at 1, 2, 3 and 8 threads") {
    test::for_each_dissimilarity<SurfaceArea<>, Volume<double>, Ward<P3>, Centroid<P3>>(
        105, []<class D>(std::uint64_t seed) { check_subsets_are_deterministic<D>(seed); });
}

TEST_CASE("aac: 10 perturbed schedules x 5 thread counts give byte-identical trees") {
    const auto boxes = test::make_boxes(SetKind::random, 3000, 109);
    test::check_same_bits_under_perturbed_schedules([&](int threads, parallel::Schedule schedule) {
        return aac<SurfaceArea<>>(boxes, {4, 0.2}, threads, schedule);
    });
}

TEST_CASE("aac: SAH cost near the greedy tree's at the paper's settings, fewer evaluations when fast") {
    const auto boxes = test::make_boxes(SetKind::random, 3000, 110);
    const ClusterTree greedy = HeapBuilder::build<SurfaceArea<>>(boxes);
    const double greedy_cost = sah_cost(greedy, boxes);
    BuildStats fast_stats, hq_stats;
    const ClusterTree fast_tree = aac<SurfaceArea<>>(boxes, {4, 0.2}, 1, {}, &fast_stats);
    const ClusterTree hq_tree = aac<SurfaceArea<>>(boxes, {20, 0.1}, 1, {}, &hq_stats);
    const double fast = sah_cost(fast_tree, boxes), hq = sah_cost(hq_tree, boxes);
    CAPTURE(greedy_cost);
    CAPTURE(fast);
    CAPTURE(hq);
    CHECK(fast / greedy_cost < 1.15);
    CHECK(hq / greedy_cost < 1.10);
    CHECK(foreign_cluster_share(hq_tree, greedy) > 0.0);
    CHECK(fast_stats.distance_evaluations < hq_stats.distance_evaluations);
    CHECK(fast_stats.merges == 2999);
}

TEST_CASE("aac: bad settings and bad elements are refused by name") {
    std::vector<Box> boxes = test::make_boxes(SetKind::random, 10, 111);
    CHECK_THROWS_WITH_AS((void)aac<SurfaceArea<>>(boxes, {1, 0.1}), "AAC delta 1: at least 2 is needed", InputError);
    CHECK_THROWS_WITH_AS((void)aac<SurfaceArea<>>(boxes, {4, 0.6}), "AAC epsilon 0.600000: must lie in [0, 0.5]",
                         InputError);
    CHECK_THROWS_AS((void)aac<SurfaceArea<>>(boxes, {4, -0.1}), InputError);
    CHECK_THROWS_AS((void)aac<SurfaceArea<>>(boxes, {4, std::numeric_limits<double>::quiet_NaN()}), InputError);
    boxes[4].lower.y = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_WITH_AS((void)aac<SurfaceArea<>>(boxes, {4, 0.2}), "element 4: lower.y is NaN", InputError);
    CHECK_THROWS_AS((void)aac<SurfaceArea<>>(std::span<const Box>{}, {4, 0.2}), InputError);
    const std::vector<Box> one(1, boxes[0]);
    CHECK(aac<SurfaceArea<>>(one, {4, 0.2}).nodes.size() == 1);
}

TEST_CASE("aac: equal Morton codes split in the middle, every element reached") {
    // All boxes equal: every code is 0, so the recursion halves ranges; the tree must still hold
    // every element once.
    const std::vector<Box> same(777, Box{{0, 0, 0}, {1, 1, 1}});
    for (const AacSetting setting : {AacSetting{2, 0.5}, AacSetting{4, 0.2}, AacSetting{20, 0.1}}) {
        const ClusterTree tree = aac<SurfaceArea<>>(same, setting, 4, {8, 3});
        CHECK(validate(tree, same.size(), false).problem == "");
        CHECK(bitwise_equal(tree, aac<SurfaceArea<>>(same, setting)));
    }
}
