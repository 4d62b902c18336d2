// PlocBuilder: the greedy tree when the window sees every cluster, a valid tree of its own below
// that, the same bits for every thread count and schedule. Also what came with it: Morton
// codes, the exclusive scan, and the error measure foreign_cluster_share.

#include "builders.hpp"

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/ploc.hpp>
#include <agglo/core/morton.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/render/sah_cost.hpp>

#include <doctest/doctest.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <set>
#include <stdexcept>
#include <vector>

using namespace agglo;
using agglo::test::SetKind;

namespace {

using P3 = std::array<double, 3>;

template <class D>
ClusterTree ploc(std::span<const typename D::Element> elements, std::uint32_t radius, int threads = 1,
                 parallel::Schedule schedule = {}, BuildStats* stats = nullptr) {
    PlocBuilder::Config config;
    config.radius = radius;
    return test::build_in_arena<PlocBuilder, D>(elements, config, threads, schedule, stats);
}

template <class D>
void check_full_window_is_greedy(std::uint64_t seed_base) {
    test::for_each_small_case<D>(40, 300, seed_base, [](std::span<const typename D::Element> elements) {
        const auto all = static_cast<std::uint32_t>(elements.size());
        const ClusterTree tree = ploc<D>(elements, all);
        test::check_greedy_clusters<D>(tree, elements);
        CHECK(bitwise_equal(ploc<D>(elements, all, 3, {7, 0}), tree));
    });
}

template <class D>
void check_small_windows(std::uint64_t seed_base) {
    test::for_each_small_case<D>(40, 400, seed_base, [](std::span<const typename D::Element> elements) {
        for (std::uint32_t radius : {1u, 2u, 8u}) {
            CAPTURE(radius);
            const ClusterTree tree = ploc<D>(elements, radius);
            // Windows can invert heights; the tree itself must be whole.
            CHECK(validate(tree, elements.size(), false).problem == "");
            for (int threads : {2, 3, 4, 8}) CHECK(bitwise_equal(ploc<D>(elements, radius, threads, {5, 0}), tree));
        }
    });
}

} // namespace

TEST_CASE("ploc: a window over every cluster gives the greedy tree") {
    test::for_each_dissimilarity<SurfaceArea<>, Volume<>, Ward<P3>>(
        81, []<class D>(std::uint64_t seed) { check_full_window_is_greedy<D>(seed); });
}

TEST_CASE("ploc: small windows give valid trees, the same bits at 1, 2, 3, 4, 8 threads") {
    test::for_each_dissimilarity<SurfaceArea<>, Volume<double>, Ward<P3>, Centroid<P3>>(
        84, []<class D>(std::uint64_t seed) { check_small_windows<D>(seed); });
}

TEST_CASE("ploc: 10 perturbed schedules x 5 thread counts give byte-identical trees") {
    const auto boxes = test::make_boxes(SetKind::random, 1500, 88);
    test::check_same_bits_under_perturbed_schedules(
        [&](int threads, parallel::Schedule schedule) { return ploc<SurfaceArea<>>(boxes, 8, threads, schedule); });
}

TEST_CASE("ploc: SAH cost near the greedy tree's at radius 1 and 64, the greedy tree at N - 1") {
    const auto boxes = test::make_boxes(SetKind::random, 1500, 89);
    const ClusterTree greedy = HeapBuilder::build<SurfaceArea<>>(boxes);
    const double greedy_cost = sah_cost(greedy, boxes);
    BuildStats narrow_stats, wide_stats;
    const double narrow = sah_cost(ploc<SurfaceArea<>>(boxes, 1, 1, {}, &narrow_stats), boxes);
    const double wide = sah_cost(ploc<SurfaceArea<>>(boxes, 64, 1, {}, &wide_stats), boxes);
    CAPTURE(greedy_cost);
    CAPTURE(narrow);
    CAPTURE(wide);
    // Measured on this input: 1.005 and 1.021 (a wider window is not always better).
    CHECK(narrow / greedy_cost < 1.05);
    CHECK(wide / greedy_cost < 1.05);
    CHECK(identical(ploc<SurfaceArea<>>(boxes, 1499), greedy));
    CHECK(narrow_stats.merges == 1499);
    CHECK(wide_stats.rounds >= 1);
    CHECK(wide_stats.distance_evaluations > narrow_stats.distance_evaluations);
}

TEST_CASE("ploc: bad settings and bad elements are refused by name") {
    std::vector<Box> boxes = test::make_boxes(SetKind::random, 10, 90);
    CHECK_THROWS_WITH_AS((void)ploc<SurfaceArea<>>(boxes, 0),
                         "PLOC radius 0: at least 1 neighbour on each side is needed", InputError);
    boxes[4].lower.y = std::numeric_limits<float>::quiet_NaN();
    CHECK_THROWS_WITH_AS((void)ploc<SurfaceArea<>>(boxes, 4), "element 4: lower.y is NaN", InputError);
    CHECK_THROWS_AS((void)ploc<SurfaceArea<>>(std::span<const Box>{}, 4), InputError);
    const std::vector<Box> one(1, boxes[0]);
    CHECK(ploc<SurfaceArea<>>(one, 4).nodes.size() == 1);
}

namespace {

/// The element sets of a tree's internal nodes, each sorted.
std::set<std::vector<NodeIndex>> internal_sets(const ClusterTree& tree) {
    std::vector<std::vector<NodeIndex>> below(tree.nodes.size());
    std::set<std::vector<NodeIndex>> sets;
    for (NodeIndex i = 0; i < tree.nodes.size(); ++i) { // children before parents in every builder's tree
        const ClusterNode& node = tree.nodes[i];
        if (node.is_leaf()) {
            below[i] = {i};
            continue;
        }
        below[i] = below[node.left];
        below[i].insert(below[i].end(), below[node.right].begin(), below[node.right].end());
        std::sort(below[i].begin(), below[i].end());
        sets.insert(below[i]);
    }
    return sets;
}

} // namespace

TEST_CASE("foreign_cluster_share: 0 for the exact builders, a set-by-set count for PLOC") {
    test::for_each_small_case<SurfaceArea<>>(24, 120, 92, [](std::span<const Box> boxes) {
        const ClusterTree greedy = NaiveBuilder::build<SurfaceArea<>>(boxes);
        CHECK(foreign_cluster_share(HeapBuilder::build<SurfaceArea<>>(boxes), greedy) == 0.0);
        CHECK(foreign_cluster_share(greedy, greedy) == 0.0);
        const auto greedy_sets = internal_sets(greedy);
        for (std::uint32_t radius : {1u, 3u}) {
            const ClusterTree tree = ploc<SurfaceArea<>>(boxes, radius);
            std::size_t foreign = 0;
            for (const auto& set : internal_sets(tree)) foreign += greedy_sets.count(set) == 0;
            CAPTURE(radius);
            CHECK(foreign_cluster_share(tree, greedy) == double(foreign) / double(boxes.size() - 1));
        }
    });
    const auto boxes = test::make_boxes(SetKind::random, 10, 93);
    const ClusterTree ten = HeapBuilder::build<SurfaceArea<>>(boxes);
    const ClusterTree nine = HeapBuilder::build<SurfaceArea<>>(std::span<const Box>(boxes).first(9));
    CHECK_THROWS_AS((void)foreign_cluster_share(ten, nine), std::invalid_argument);
    const ClusterTree one = HeapBuilder::build<SurfaceArea<>>(std::span<const Box>(boxes).first(1));
    CHECK(foreign_cluster_share(one, one) == 0.0);
}

TEST_CASE("morton codes: axis order, grid over the bounding box, equal axes") {
    // Corners of the unit cube: the code is the corner's bits, axis 0 most significant.
    const std::vector<P3> corners{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    const auto codes = morton_codes(corners.size(), 3, parallel::Schedule{},
                                    [&](std::size_t i, std::size_t a) { return corners[i][a]; });
    const std::uint64_t top = std::uint64_t{1} << 62; // bit 20 of axis 0 lands at 3 * 21 - 1
    CHECK(codes[0] == 0);
    CHECK(codes[1] >= top);
    CHECK(codes[2] < top);
    CHECK(codes[2] >= top / 2);
    CHECK(codes[3] < top / 2);
    CHECK(codes[3] >= top / 4);
    CHECK(codes[4] == (std::uint64_t{1} << 63) - 1);
    // One axis: the order of the coordinates, whatever their scale; all equal: all zero.
    const std::vector<double> xs{-1e300, -3, 0, 1e-300, 2, 1e300};
    const auto line =
        morton_codes(xs.size(), 1, parallel::Schedule{}, [&](std::size_t i, std::size_t) { return xs[i]; });
    CHECK(std::is_sorted(line.begin(), line.end()));
    const auto flat = morton_codes(4, 2, parallel::Schedule{}, [](std::size_t, std::size_t) { return 5.0; });
    CHECK(flat == std::vector<std::uint64_t>(4, 0));
}

TEST_CASE("morton codes: the masks interleave as the bit-by-bit loop does, 1 to 8 axes") {
    test::Rng rng(93);
    for (std::size_t axes = 1; axes <= max_morton_axes; ++axes) {
        const unsigned bits = static_cast<unsigned>(63 / axes);
        for (int trial = 0; trial < 2000; ++trial) {
            std::array<std::uint64_t, max_morton_axes> cell{};
            for (std::size_t a = 0; a < axes; ++a)
                cell[a] = trial == 0 ? (std::uint64_t{1} << bits) - 1 : rng.next() & ((std::uint64_t{1} << bits) - 1);
            std::uint64_t expected = 0, code = 0;
            for (unsigned b = bits; b-- > 0;)
                for (std::size_t a = 0; a < axes; ++a) expected = expected << 1 | ((cell[a] >> b) & 1u);
            for (std::size_t a = 0; a < axes; ++a) code |= spread_bits(cell[a], axes) << (axes - 1 - a);
            CAPTURE(axes);
            REQUIRE(code == expected);
        }
    }
}

TEST_CASE("sorted_by_code: the (code, index) order, ties by index, shared digits skipped") {
    test::Rng rng(94);
    for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{5000}}) {
        std::vector<std::uint64_t> codes(n);
        // Few distinct codes (ties), digits shared by all (skipped passes), and the top bit.
        for (auto& c : codes) c = (rng.below(40) << 33) | (std::uint64_t{0x5a5} << 11) | rng.below(3);
        if (n > 1) codes[n - 1] = ~std::uint64_t{0} >> 1;
        const std::vector<CodedIndex> order = sorted_by_code(codes);
        std::vector<std::uint32_t> expected(n);
        std::iota(expected.begin(), expected.end(), 0u);
        std::sort(expected.begin(), expected.end(),
                  [&](std::uint32_t a, std::uint32_t b) { return codes[a] != codes[b] ? codes[a] < codes[b] : a < b; });
        REQUIRE(order.size() == n);
        for (std::size_t i = 0; i < n; ++i) {
            CHECK(order[i].index == expected[i]);
            CHECK(order[i].code == codes[expected[i]]);
        }
    }
}

TEST_CASE("parallel::exclusive_scan equals the sequential prefix sums for every grain") {
    std::vector<std::uint64_t> values(10007);
    test::Rng rng(91);
    for (auto& v : values) v = rng.below(1000);
    std::vector<std::uint64_t> expected(values.size());
    std::exclusive_scan(values.begin(), values.end(), expected.begin(), std::uint64_t{0});
    const std::uint64_t total = std::accumulate(values.begin(), values.end(), std::uint64_t{0});
    for (std::size_t grain : {1u, 7u, 1024u, 20000u}) {
        CAPTURE(grain);
        std::vector<std::uint64_t> out;
        tbb::task_arena arena(3);
        std::uint64_t sum = 0;
        arena.execute([&] {
            sum = parallel::exclusive_scan(values.size(), parallel::Schedule{grain, grain}, out,
                                           [&](std::size_t i) { return values[i]; });
        });
        CHECK(sum == total);
        CHECK(out == expected);
    }
    std::vector<std::uint64_t> empty;
    CHECK(parallel::exclusive_scan(0, parallel::Schedule{}, empty, [](std::size_t) { return std::uint64_t{1}; }) == 0);
}
