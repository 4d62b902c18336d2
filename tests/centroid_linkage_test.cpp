// CentroidLinkageBuilder (Ward, centroid and median from the clusters' centroids, any dimension)
// against the naive O(n^3) greedy loop over the same policy, across thread counts and through
// linkage().

#include "generators.hpp"

#include <agglo/agglomerative/naive.hpp>
#include <agglo/core/error.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/median.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/linkage/centroid_linkage.hpp>
#include <agglo/runtime/linkage.hpp>

#include <doctest/doctest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace {

using agglo::ClusterTree;
using agglo::test::SetKind;

/// Where no two candidate merges tie (random coordinates), the greedy tree is unique and both
/// compute d with the policy's steps: the same clusters with the same heights, bit for bit.
template <template <class> class Policy, std::size_t D>
void check_against_naive(SetKind kind) {
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
        const std::size_t n = 2 + seed * 23;
        const auto points = agglo::test::make_points<D>(kind, n, seed);
        const ClusterTree tree = agglo::CentroidLinkageBuilder::build<Policy>(agglo::test::table_of(points));
        using Metric = Policy<std::array<double, D>>;
        const ClusterTree naive = agglo::NaiveBuilder::build<Metric>(points);
        CAPTURE(Metric::name);
        CAPTURE(D);
        CAPTURE(seed);
        REQUIRE(agglo::validate(tree, n, Metric::reducible));
        REQUIRE(agglo::identical(tree, naive));
        CHECK(agglo::tree_hash(tree) == agglo::tree_hash(naive));
    }
}

/// On tied inputs the greedy tree depends on the tie rule; what holds for every rule: each
/// merge joins two active clusters at the smallest d among all pairs at that moment, and its
/// height is that d. Replayed with the naive builder's own summaries. O(n^3).
template <template <class> class Policy, std::size_t D>
void check_greedy_replay(const std::vector<std::array<double, D>>& points, const ClusterTree& tree) {
    using M = Policy<std::array<double, D>>;
    const std::size_t n = points.size();
    std::vector<typename M::Summary> summary(tree.nodes.size());
    std::vector<agglo::NodeIndex> active;
    for (std::size_t i = 0; i < n; ++i) {
        summary[i] = M::leaf(points[i]);
        active.push_back(agglo::NodeIndex(i));
    }
    std::vector<agglo::NodeIndex> order;
    for (std::size_t i = n; i < tree.nodes.size(); ++i) order.push_back(agglo::NodeIndex(i));
    for (const agglo::NodeIndex node : order) {
        const agglo::ClusterNode& c = tree.nodes[node];
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t a = 0; a < active.size(); ++a)
            for (std::size_t b = a + 1; b < active.size(); ++b)
                best = std::min(best, M::distance(summary[active[a]], summary[active[b]]));
        REQUIRE(std::find(active.begin(), active.end(), c.left) != active.end());
        REQUIRE(std::find(active.begin(), active.end(), c.right) != active.end());
        CHECK(M::distance(summary[c.left], summary[c.right]) == best);
        CHECK(c.height == best);
        summary[node] = M::merge(summary[c.left], summary[c.right]);
        std::erase(active, c.left);
        std::erase(active, c.right);
        active.push_back(node);
    }
}

} // namespace

TEST_CASE("centroid linkage: the naive greedy tree, bit for bit, in 3 and 24 dimensions") {
    check_against_naive<agglo::Ward, 3>(SetKind::random);
    check_against_naive<agglo::Ward, 24>(SetKind::random);
    check_against_naive<agglo::Ward, 3>(SetKind::clumps);
    check_against_naive<agglo::Centroid, 3>(SetKind::random);
    check_against_naive<agglo::Centroid, 24>(SetKind::random);
    check_against_naive<agglo::Median, 3>(SetKind::random);
    check_against_naive<agglo::Median, 24>(SetKind::random);
}

TEST_CASE("centroid linkage: a greedy tree on grids and duplicates") {
    for (const SetKind kind : {SetKind::integer_grid, SetKind::duplicates}) {
        for (std::uint64_t seed = 1; seed <= 4; ++seed) {
            const auto points = agglo::test::make_points<3>(kind, 40 + seed * 15, seed);
            CAPTURE(agglo::test::name(kind));
            CAPTURE(seed);
            const agglo::PointTable table = agglo::test::table_of(points);
            check_greedy_replay<agglo::Ward>(points, agglo::CentroidLinkageBuilder::build<agglo::Ward>(table));
            check_greedy_replay<agglo::Centroid>(points, agglo::CentroidLinkageBuilder::build<agglo::Centroid>(table));
            check_greedy_replay<agglo::Median>(points, agglo::CentroidLinkageBuilder::build<agglo::Median>(table));
        }
    }
}

/// The block scans' contract (detail::SlotBlockValue) checked lane by lane against the one-pair
/// d, through merges in threes (centroids that round, integer sums that do not) and the slot
/// list's compactions and appends: a block with a lane below the bound says so, and that lane's
/// value is the pair's d bit for bit.
template <template <class> class Policy>
void check_block_scans(bool new_ids) {
    using Rows = agglo::detail::CentroidRows<Policy<std::array<double, 1>>>;
    using agglo::detail::no_cluster;
    for (const SetKind kind : {SetKind::integer_grid, SetKind::random}) {
        const std::size_t n = 150;
        const agglo::PointTable table = agglo::test::table_of(agglo::test::make_points<11>(kind, n, 5));
        Rows rows(table);
        agglo::detail::ActiveList active(n, 2 * n);
        std::vector<std::uint32_t> ids(n);
        std::iota(ids.begin(), ids.end(), 0u);
        std::uint32_t next_id = std::uint32_t(n);
        std::size_t checked = 0, compactions = 0;
        for (std::size_t step = 0; ids.size() > 3; ++step) {
            // The first alive cluster joins one further on, into the latter's row.
            const std::uint32_t a = ids[step % ids.size()], b = ids[(step * 7 + 3) % ids.size()];
            if (a == b) continue;
            std::erase(ids, a);
            if (new_ids) {
                std::erase(ids, b);
                active.remove(a);
                active.remove(b);
                active.append(next_id);
                rows.merge_as(a, b, next_id, active);
                ids.push_back(next_id++);
            } else {
                const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
                if (lo != a) std::erase(ids, lo), ids.push_back(a);
                active.remove(lo);
                rows.merge(lo, hi, 0.0, active);
            }
            std::sort(ids.begin(), ids.end());
            compactions = active.compactions();
            if (step % 5 != 0) continue;
            for (const std::uint32_t x : ids) {
                const auto from = rows.from(x);
                for (std::size_t p = 0; p < active.slots(); ++p) {
                    const std::uint32_t id = active.at(p);
                    if (id == no_cluster || id == x) continue;
                    const double d = rows(x, id);
                    double out[Rows::slot_block];
                    const std::size_t block = p / Rows::slot_block, lane = p % Rows::slot_block;
                    REQUIRE(from.block(block, out, std::nextafter(d, HUGE_VAL)));
                    REQUIRE(out[lane] == d);
                    ++checked;
                }
            }
        }
        CHECK(compactions > 2);
        CHECK(checked > 10000);
    }
}

TEST_CASE("centroid linkage: block scans give each pair's d through merges and compactions") {
    check_block_scans<agglo::Ward>(false);
    check_block_scans<agglo::Centroid>(true);
    check_block_scans<agglo::Median>(true);
}

TEST_CASE("centroid linkage: the same bits for 1, 2 and 4 threads, scans split into small chunks") {
    const agglo::PointTable points =
        agglo::test::table_of(agglo::test::make_points<20>(SetKind::duplicates, 700, 3)); // ties: the rule must hold
    agglo::CentroidLinkageBuilder::Config config;
    config.schedule = agglo::parallel::Schedule{16};
    const auto run = [&](int threads) {
        tbb::task_arena arena(threads);
        return arena.execute([&] {
            return std::vector<ClusterTree>{agglo::CentroidLinkageBuilder::build<agglo::Ward>(points, config),
                                            agglo::CentroidLinkageBuilder::build<agglo::Centroid>(points, config),
                                            agglo::CentroidLinkageBuilder::build<agglo::Median>(points, config)};
        });
    };
    const std::vector<ClusterTree> one = run(1);
    for (const int threads : {2, 4}) {
        const std::vector<ClusterTree> many = run(threads);
        for (std::size_t i = 0; i < one.size(); ++i) CHECK(agglo::bitwise_equal(one[i], many[i]));
    }
}

TEST_CASE("centroid linkage: one observation, bad coordinates named") {
    CHECK(agglo::CentroidLinkageBuilder::build<agglo::Ward>(agglo::PointTable{5, {1, 2, 3, 4, 5}}).nodes.size() == 1);
    CHECK_THROWS_WITH_AS((void)agglo::CentroidLinkageBuilder::build<agglo::Ward>(agglo::PointTable{2, {}}),
                         "empty input: N = 0, at least one element is needed", agglo::InputError);
    CHECK_THROWS_WITH_AS(
        (void)agglo::CentroidLinkageBuilder::build<agglo::Centroid>(agglo::PointTable{2, {0, 0, 1, std::nan("")}}),
        "element 1: coordinate 1 is NaN", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::CentroidLinkageBuilder::build<agglo::Median>(agglo::PointTable{1, {0, 1e300}}),
                         doctest::Contains("element 1: coordinate 0 = 1e+300 is out of range for the median metric"),
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::linkage(agglo::Linkage::average, agglo::PointTable{1, {0, 1}},
                                              agglo::parse_linkage_builder("vector")),
                         "average linkage has no vector builder (it needs the distance matrix): use the matrix "
                         "builders",
                         agglo::InputError);
}

TEST_CASE("linkage: the automatic choice reports the sample it weighed") {
    // 1000 rows in 6 coordinates: the sample runs; its fraction decides, against the crossover.
    const agglo::PointTable points = agglo::test::uniform_table(6, 1000, 2);
    for (const agglo::Linkage method : {agglo::Linkage::ward, agglo::Linkage::centroid}) {
        agglo::KdSample sample{-1, -1};
        const agglo::LinkageOptions chosen = agglo::automatic_linkage(method, points, &sample);
        CHECK(sample.fraction > 0);
        CHECK(sample.fraction <= 1);
        CHECK(sample.crossover > 0.1);
        CHECK((chosen.algorithm == agglo::LinkageAlgorithm::points) == (sample.fraction < sample.crossover));
        agglo::KdSample again;
        CHECK(agglo::automatic_linkage(method, points, &again).algorithm == chosen.algorithm);
        CHECK(again.fraction == sample.fraction);
    }
}

TEST_CASE("linkage: the matrix for few rows in many coordinates, the scans beyond") {
    using agglo::Linkage;
    using agglo::LinkageAlgorithm;
    // Above 16 coordinates no k-d tree: the choice is by rows and coordinates alone.
    struct Case {
        std::size_t rows, dim;
        LinkageAlgorithm ward, centroid, median;
    };
    const Case cases[] = {
        {60, 50, LinkageAlgorithm::matrix, LinkageAlgorithm::matrix, LinkageAlgorithm::matrix},
        {60, 8, LinkageAlgorithm::vectors, LinkageAlgorithm::vectors, LinkageAlgorithm::vectors},
        {1000, 18, LinkageAlgorithm::matrix, LinkageAlgorithm::vectors, LinkageAlgorithm::matrix},
        {2500, 20, LinkageAlgorithm::vectors, LinkageAlgorithm::vectors, LinkageAlgorithm::vectors},
        {2500, 30, LinkageAlgorithm::matrix, LinkageAlgorithm::vectors, LinkageAlgorithm::vectors},
    };
    for (const Case& c : cases) {
        CAPTURE(c.rows);
        CAPTURE(c.dim);
        const agglo::PointTable points = agglo::test::uniform_table(c.dim, c.rows, 4);
        for (const std::pair<Linkage, LinkageAlgorithm>& choice :
             {std::pair{Linkage::ward, c.ward}, std::pair{Linkage::centroid, c.centroid},
              std::pair{Linkage::median, c.median}}) {
            const Linkage method = choice.first;
            const LinkageAlgorithm expected = choice.second;
            CAPTURE(agglo::name_of(method));
            // Above 16 coordinates or below 256 rows the choice runs no sample, and leaves it alone.
            agglo::KdSample sample{-1, -1};
            CHECK(agglo::automatic_linkage(method, points, &sample).algorithm == expected);
            CHECK(sample.fraction == -1);
            if (c.rows <= 1000) CHECK(agglo::linkage(method, points) == agglo::linkage(method, points, {expected}));
        }
    }
}

TEST_CASE("linkage: the vector builder gives the matrix builders' clusters in 40 dimensions") {
    const agglo::PointTable wide = agglo::test::uniform_table(40, 90, 9);
    for (const agglo::Linkage method : {agglo::Linkage::ward, agglo::Linkage::centroid, agglo::Linkage::median}) {
        CAPTURE(agglo::name_of(method));
        const auto vector = agglo::linkage(method, wide, agglo::parse_linkage_builder("vector"));
        const auto matrix = agglo::linkage(method, wide, {agglo::LinkageAlgorithm::matrix});
        REQUIRE(vector.size() == matrix.size());
        for (std::size_t i = 0; i < vector.size(); ++i) {
            CHECK(vector[i].id1 == matrix[i].id1);
            CHECK(vector[i].id2 == matrix[i].id2);
            CHECK(vector[i].size == matrix[i].size);
            CHECK(vector[i].height == doctest::Approx(matrix[i].height).epsilon(1e-12));
        }
    }
}
