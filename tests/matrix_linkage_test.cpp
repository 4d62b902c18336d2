// The matrix linkage builders (Prim, nearest-neighbour chains, the generic algorithm) against
// the naive O(n^3) greedy loop over the same matrix, against the k-d Ward builder, and across
// thread counts.

#include "generators.hpp"

#include <agglo/core/error.hpp>
#include <agglo/linkage/boruvka_mst.hpp>
#include <agglo/linkage/matrix_generic.hpp>
#include <agglo/linkage/matrix_mst.hpp>
#include <agglo/linkage/matrix_nn_chain.hpp>
#include <agglo/runtime/linkage.hpp>

#include <doctest/doctest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace {

using agglo::ClusterTree;
using agglo::CondensedMatrix;
namespace lw = agglo::lance_williams;

/// The greedy loop itself: every pair of active clusters, the smallest merged (lowest indices
/// on ties), its row updated by U. O(n^3); the oracle of the matrix builders.
template <lw::Update U>
ClusterTree naive_matrix_greedy(const CondensedMatrix& m) {
    const std::size_t n = m.observations;
    std::vector<std::vector<double>> d(n, std::vector<double>(n, 0.0));
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j)
            if (i != j) d[i][j] = m(i, j);
    std::vector<std::int64_t> size(n, 1);
    std::vector<agglo::NodeIndex> node(n);
    for (std::size_t i = 0; i < n; ++i) node[i] = agglo::NodeIndex(i);
    ClusterTree tree;
    tree.nodes.resize(2 * n - 1);
    for (std::size_t k = 0; k + 1 < n; ++k) {
        std::size_t x = 0, y = 0;
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 1; j < n; ++j)
                if (size[i] && size[j] && d[i][j] < best) best = d[i][j], x = i, y = j;
        tree.nodes[n + k] = {node[x], node[y], best};
        for (std::size_t i = 0; i < n; ++i)
            if (size[i] && i != x && i != y)
                d[i][y] = d[y][i] = U::update(d[i][x], d[i][y], best, size[x], size[y], size[i]);
        size[y] += size[x];
        size[x] = 0;
        node[y] = agglo::NodeIndex(n + k);
    }
    return tree;
}

/// Height of each cluster (as its sorted element list).
std::map<std::vector<std::uint32_t>, double> heights_by_cluster(const ClusterTree& tree) {
    const std::size_t n = tree.element_count();
    std::vector<std::vector<std::uint32_t>> members(tree.nodes.size());
    std::map<std::vector<std::uint32_t>, double> out;
    for (std::size_t i = 0; i < tree.nodes.size(); ++i) {
        if (i < n) {
            members[i] = {std::uint32_t(i)};
            continue;
        }
        const agglo::ClusterNode& c = tree.nodes[i];
        members[i] = members[c.left];
        members[i].insert(members[i].end(), members[c.right].begin(), members[c.right].end());
        std::sort(members[i].begin(), members[i].end());
        out[members[i]] = c.height;
    }
    return out;
}

void check_same_clusters(const ClusterTree& tree, const ClusterTree& oracle, double relative) {
    REQUIRE(agglo::identical(tree, oracle));
    const auto mine = heights_by_cluster(tree), theirs = heights_by_cluster(oracle);
    for (const auto& [cluster, height] : theirs) CHECK(mine.at(cluster) == doctest::Approx(height).epsilon(relative));
}

template <lw::Update U, class Build>
void check_against_naive(Build&& build, bool monotone) {
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
        const std::size_t n = 2 + seed * 9;
        const CondensedMatrix m = agglo::euclidean_distances(
            agglo::test::table_of(agglo::test::make_points<3>(agglo::test::SetKind::random, n, seed)));
        CAPTURE(U::name);
        CAPTURE(seed);
        const ClusterTree tree = build(m);
        REQUIRE(agglo::validate(tree, n, monotone));
        check_same_clusters(tree, naive_matrix_greedy<U>(m), 1e-12);
    }
}

} // namespace

TEST_CASE("matrix builders: the naive greedy tree for every method, random points") {
    const auto mst = [](const CondensedMatrix& m) { return agglo::MatrixMstBuilder::build(m); };
    check_against_naive<lw::Single>(mst, true);
    const auto chain = [](auto update) {
        return [update](const CondensedMatrix& m) { return agglo::MatrixNnChainBuilder::build(m, update); };
    };
    check_against_naive<lw::Complete>(chain(lw::Complete{}), true);
    check_against_naive<lw::Average>(chain(lw::Average{}), true);
    check_against_naive<lw::Weighted>(chain(lw::Weighted{}), true);
    check_against_naive<lw::Ward>(chain(lw::Ward{}), true);
    const auto generic = [](auto update) {
        return [update](const CondensedMatrix& m) { return agglo::MatrixGenericBuilder::build(m, update); };
    };
    check_against_naive<lw::Centroid>(generic(lw::Centroid{}), false);
    check_against_naive<lw::Median>(generic(lw::Median{}), false);
    // The generic algorithm is exact for reducible updates too.
    check_against_naive<lw::Average>(generic(lw::Average{}), true);
    agglo::MatrixBuilderConfig triangle;
    triangle.layout = agglo::MatrixBuilderConfig::Layout::triangle;
    check_against_naive<lw::Complete>(
        [&](const CondensedMatrix& m) { return agglo::MatrixNnChainBuilder::build(m, lw::Complete{}, triangle); },
        true);
    check_against_naive<lw::Centroid>(
        [&](const CondensedMatrix& m) { return agglo::MatrixGenericBuilder::build(m, lw::Centroid{}, triangle); },
        false);
}

TEST_CASE("matrix builders: Ward on the matrix gives the k-d Ward builder's clusters") {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        const agglo::PointTable points =
            agglo::test::table_of(agglo::test::make_points<4>(agglo::test::SetKind::clumps, 150 + seed * 20, seed));
        const ClusterTree matrix = agglo::MatrixNnChainBuilder::build(agglo::euclidean_distances(points), lw::Ward{});
        const ClusterTree kd = agglo::cluster_points(agglo::BuilderKind::local, agglo::Linkage::ward, points);
        REQUIRE(agglo::identical(matrix, kd));
        const std::vector<agglo::LinkageRow> from_matrix = agglo::node_order_linkage(matrix);
        const std::vector<agglo::LinkageRow> from_kd = agglo::scipy_linkage(agglo::Linkage::ward, kd);
        REQUIRE(from_matrix.size() == from_kd.size());
        double worst = 0;
        for (std::size_t i = 0; i < from_kd.size(); ++i)
            worst = std::max(worst, std::abs(from_matrix[i].height - from_kd[i].height) / from_kd[i].height);
        CHECK(worst < 1e-10); // the Lance-Williams form and the centroid form round apart
    }
}

namespace {
std::vector<std::vector<std::uint32_t>> partitions_by_height(const ClusterTree& tree);
} // namespace

TEST_CASE("matrix builders: Prim from points is Prim from the matrix, bit for bit") {
    for (const agglo::test::SetKind kind : agglo::test::all_set_kinds) {
        const agglo::PointTable points = agglo::test::table_of(agglo::test::make_points<3>(kind, 300, 7));
        CHECK(agglo::bitwise_equal(agglo::MatrixMstBuilder::build_euclidean(points),
                                   agglo::MatrixMstBuilder::build(agglo::euclidean_distances(points))));
    }
    // The scans take eight rows at a time: a dimension and a count that are no multiples of
    // eight, and float rows, widened as pdist widens them.
    const agglo::PointTable wide =
        agglo::test::table_of(agglo::test::make_points<13>(agglo::test::SetKind::random, 203, 9));
    CHECK(agglo::bitwise_equal(agglo::MatrixMstBuilder::build_euclidean(wide),
                               agglo::MatrixMstBuilder::build(agglo::euclidean_distances(wide))));
    const std::vector<float> narrow(wide.values.begin(), wide.values.end());
    const agglo::PointTable widened{13, std::vector<double>(narrow.begin(), narrow.end())};
    CHECK(agglo::bitwise_equal(agglo::MatrixMstBuilder::build_euclidean(agglo::PointRows<float>{narrow, 13}),
                               agglo::MatrixMstBuilder::build(agglo::euclidean_distances(widened))));
    CHECK(agglo::bitwise_equal(agglo::MatrixMstBuilder::build_squared_euclidean(agglo::PointRows<float>{narrow, 13}),
                               agglo::MatrixMstBuilder::build_squared_euclidean(widened)));
    // Ordered by squared distances: the same tree where no two squares round to one distance
    // (random coordinates), the same heights and partitions where lengths tie.
    for (const agglo::test::SetKind kind : agglo::test::all_set_kinds) {
        CAPTURE(int(kind));
        const agglo::PointTable points = agglo::test::table_of(agglo::test::make_points<5>(kind, 400, 8));
        const ClusterTree squared = agglo::MatrixMstBuilder::build_squared_euclidean(points);
        const ClusterTree reference = agglo::MatrixMstBuilder::build_euclidean(points);
        if (kind == agglo::test::SetKind::random) CHECK(agglo::bitwise_equal(squared, reference));
        CHECK(partitions_by_height(squared) == partitions_by_height(reference));
    }
}

TEST_CASE("matrix builders: the matrix from points holds pdist's bits, eight rows at a time") {
    // A dimension and a count that are no multiples of eight, double and float rows.
    const agglo::PointTable wide =
        agglo::test::table_of(agglo::test::make_points<13>(agglo::test::SetKind::clumps, 203, 11));
    const std::vector<float> narrow(wide.values.begin(), wide.values.end());
    const agglo::PointTable widened{13, std::vector<double>(narrow.begin(), narrow.end())};
    const CondensedMatrix expected = agglo::euclidean_distances(wide),
                          expected_float = agglo::euclidean_distances(widened);
    const agglo::parallel::Schedule schedule{16, 3};
    const auto square = agglo::detail::euclidean_matrix<agglo::detail::SquareMatrix>(wide, schedule);
    const auto triangle = agglo::detail::euclidean_matrix<agglo::detail::TriangleMatrix>(wide, schedule);
    const auto square_float =
        agglo::detail::euclidean_matrix<agglo::detail::SquareMatrix>(agglo::PointRows<float>{narrow, 13}, schedule);
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < 203; ++i)
        for (std::size_t j = 0; j < 203; ++j) {
            if (i == j) continue;
            mismatches += square(i, j) != expected(i, j) || triangle(i, j) != expected(i, j) ||
                          square_float(i, j) != expected_float(i, j);
        }
    CHECK(mismatches == 0);
    CHECK(agglo::bitwise_equal(agglo::MatrixNnChainBuilder::build_euclidean(wide, lw::Average{}),
                               agglo::MatrixNnChainBuilder::build(expected, lw::Average{})));
    CHECK(agglo::bitwise_equal(agglo::MatrixGenericBuilder::build_euclidean(wide, lw::Centroid{}),
                               agglo::MatrixGenericBuilder::build(expected, lw::Centroid{})));
}

TEST_CASE("matrix builders: the same bits for 1, 2 and 4 threads, scans split into small chunks") {
    const agglo::PointTable points =
        agglo::test::table_of(agglo::test::make_points<2>(agglo::test::SetKind::integer_grid, 400, 3));
    const CondensedMatrix m = agglo::euclidean_distances(points);
    for (const std::size_t grain : {std::size_t(7), std::size_t(4096)}) {
        const agglo::MatrixBuilderConfig config{{grain, grain == 7 ? 11u : 0u}};
        const auto run = [&](int threads) {
            tbb::task_arena arena(threads);
            return arena.execute([&] {
                return std::vector<ClusterTree>{agglo::MatrixMstBuilder::build(m, config),
                                                agglo::MatrixMstBuilder::build_euclidean(points, config),
                                                agglo::MatrixNnChainBuilder::build(m, lw::Complete{}, config),
                                                agglo::MatrixNnChainBuilder::build(m, lw::Ward{}, config),
                                                agglo::MatrixGenericBuilder::build(m, lw::Median{}, config)};
            });
        };
        const std::vector<ClusterTree> one = run(1);
        for (const int threads : {2, 4}) {
            const std::vector<ClusterTree> many = run(threads);
            for (std::size_t i = 0; i < one.size(); ++i) CHECK(agglo::bitwise_equal(many[i], one[i]));
        }
    }
}

TEST_CASE("matrix builders: the square and the triangle give the same bits") {
    using Layout = agglo::MatrixBuilderConfig::Layout;
    const auto layout_config = [](Layout layout, std::size_t grain) {
        agglo::MatrixBuilderConfig config{{grain, grain == 7 ? 5u : 0u}};
        config.layout = layout;
        return config;
    };
    for (const agglo::test::SetKind kind : agglo::test::all_set_kinds) {
        CAPTURE(int(kind));
        const agglo::PointTable points = agglo::test::table_of(agglo::test::make_points<3>(kind, 230, 4));
        const CondensedMatrix m = agglo::euclidean_distances(points);
        const auto every_method = [&](const agglo::MatrixBuilderConfig& config) {
            return std::vector<ClusterTree>{
                agglo::MatrixNnChainBuilder::build(m, lw::Complete{}, config),
                agglo::MatrixNnChainBuilder::build(m, lw::Average{}, config),
                agglo::MatrixNnChainBuilder::build_euclidean(points, lw::Weighted{}, config),
                agglo::MatrixNnChainBuilder::build_euclidean(points, lw::Ward{}, config),
                agglo::MatrixGenericBuilder::build(m, lw::Centroid{}, config),
                agglo::MatrixGenericBuilder::build_euclidean(points, lw::Median{}, config)};
        };
        const std::vector<ClusterTree> square = every_method(layout_config(Layout::square, 4096));
        for (const std::size_t grain : {std::size_t(7), std::size_t(4096)}) {
            const std::vector<ClusterTree> triangle = every_method(layout_config(Layout::triangle, grain));
            for (std::size_t i = 0; i < square.size(); ++i) CHECK(agglo::bitwise_equal(triangle[i], square[i]));
        }
    }
    agglo::MatrixBuilderConfig automatic;
    CHECK(agglo::detail::square_layout(1000, automatic));
    automatic.square_limit_bytes = 1000 * 1000 * sizeof(double);
    CHECK(agglo::detail::square_layout(1000, automatic));
    CHECK_FALSE(agglo::detail::square_layout(1001, automatic));
}

TEST_CASE("matrix builders: a kept buffer gives a fresh buffer's bits, and is released") {
    // A larger matrix's kept buffer holds its distances when a smaller build takes it over:
    // every entry the smaller one reads must be its own.
    using Layout = agglo::MatrixBuilderConfig::Layout;
    const agglo::PointTable large =
        agglo::test::table_of(agglo::test::make_points<3>(agglo::test::SetKind::random, 400, 8));
    const agglo::PointTable small =
        agglo::test::table_of(agglo::test::make_points<3>(agglo::test::SetKind::duplicates, 150, 9));
    for (const Layout layout : {Layout::square, Layout::triangle}) {
        CAPTURE(int(layout));
        agglo::MatrixBuilderConfig config;
        config.layout = layout;
        (void)agglo::release_kept_memory();
        const ClusterTree fresh = agglo::MatrixNnChainBuilder::build_euclidean(small, lw::Average{}, config);
        const ClusterTree fresh_generic = agglo::MatrixGenericBuilder::build_euclidean(small, lw::Median{}, config);
        (void)agglo::MatrixNnChainBuilder::build_euclidean(large, lw::Complete{}, config);
        CHECK(agglo::bitwise_equal(agglo::MatrixNnChainBuilder::build_euclidean(small, lw::Average{}, config), fresh));
        CHECK(agglo::bitwise_equal(agglo::MatrixGenericBuilder::build_euclidean(small, lw::Median{}, config),
                                   fresh_generic));
        // 400 x 400 doubles, rounded up to whole 2 MiB pages: the square's 1.2 MiB, the triangle's 0.6 MiB.
        CHECK(agglo::release_kept_memory() == std::size_t(2) << 20);
        CHECK(agglo::release_kept_memory() == 0);
    }
}

TEST_CASE("matrix builders: one and two observations") {
    const CondensedMatrix two{2, {3.5}};
    for (const ClusterTree& tree :
         {agglo::MatrixMstBuilder::build(two), agglo::MatrixNnChainBuilder::build(two, lw::Average{}),
          agglo::MatrixGenericBuilder::build(two, lw::Centroid{})}) {
        REQUIRE(tree.nodes.size() == 3);
        CHECK(tree.nodes[2].left == 0);
        CHECK(tree.nodes[2].right == 1);
        CHECK(tree.nodes[2].height == 3.5);
    }
    CHECK(agglo::MatrixNnChainBuilder::build(CondensedMatrix{1, {}}, lw::Ward{}).nodes.size() == 1);
}

TEST_CASE("linkage: bad condensed matrices and point tables are named") {
    CHECK(agglo::observations_of_condensed(10) == 5);
    CHECK(agglo::observations_of_condensed(1) == 2);
    CHECK_THROWS_WITH_AS((void)agglo::observations_of_condensed(5),
                         "condensed distance matrix of length 5: the length must be n (n - 1) / 2 for some n >= 2 "
                         "observations",
                         agglo::InputError);
    CHECK_THROWS_AS((void)agglo::observations_of_condensed(0), agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::linkage(agglo::Linkage::average, CondensedMatrix{4, {1, 2, 3, 4, -0.5, 6}}),
                         "condensed distance matrix entry 4 (observations 1 and 3) is negative: distances must be "
                         "finite and non-negative",
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::linkage(agglo::Linkage::single, agglo::PointTable{2, {0, 0, 1, NAN}}),
                         "element 1: coordinate 1 is NaN", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::linkage(agglo::Linkage::ward, agglo::PointTable{3, {0, 0, 1}}),
                         "at least 2 observations are needed, got 1", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::linkage(agglo::Linkage::average, agglo::PointTable{2, {0, 0, 1, 1}},
                                              agglo::parse_linkage_builder("heap")),
                         "average linkage has no point builder: use the matrix builders", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::linkage(agglo::Linkage::median, agglo::PointTable{2, {0, 0, 1, 1}},
                                              agglo::parse_linkage_builder("local")),
                         "median linkage is not reducible: use --builder naive or heap", agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::parse_linkage_builder("kd"),
                         "unknown linkage builder 'kd' (expected auto, matrix, vector or a point builder: naive, heap, "
                         "local, parallel, flann)",
                         agglo::InputError);
}

TEST_CASE("linkage builders: name_of reads back what parse_linkage_builder parses") {
    for (const char* name : {"auto", "matrix", "vector", "naive", "heap", "local", "parallel"}) {
        CAPTURE(name);
        const agglo::LinkageOptions options = agglo::parse_linkage_builder(name);
        CHECK(agglo::name_of(options) == name);
    }
    CHECK(agglo::name_of(agglo::LinkageOptions{agglo::LinkageAlgorithm::points, agglo::BuilderKind::heap}) == "heap");
}

TEST_CASE("linkage: any dimension, and the automatic choice agrees with the matrix builders") {
    agglo::test::Rng rng(9);
    agglo::PointTable wide{40, {}};
    for (int i = 0; i < 60 * 40; ++i) wide.values.push_back(rng.uniform());
    for (const agglo::Linkage method : {agglo::Linkage::ward, agglo::Linkage::single, agglo::Linkage::average,
                                        agglo::Linkage::centroid, agglo::Linkage::median}) {
        CAPTURE(agglo::name_of(method));
        const auto automatic = agglo::linkage(method, wide);
        // 60 rows in 40 coordinates: every method on the matrix (its n^2 reads beat the scans' n^2 D).
        if (agglo::has_point_policy(method))
            CHECK(agglo::automatic_linkage(method, wide).algorithm == agglo::LinkageAlgorithm::matrix);
        CHECK(automatic == agglo::linkage(method, wide, {agglo::LinkageAlgorithm::matrix}));
        CHECK(automatic.size() == 59);
    }
    const agglo::PointTable narrow =
        agglo::test::table_of(agglo::test::make_points<3>(agglo::test::SetKind::random, 200, 4));
    const auto kd = agglo::linkage(agglo::Linkage::ward, narrow);
    const auto matrix = agglo::linkage(agglo::Linkage::ward, narrow, {agglo::LinkageAlgorithm::matrix});
    REQUIRE(kd.size() == matrix.size());
    for (std::size_t i = 0; i < kd.size(); ++i) {
        CHECK(kd[i].id1 == matrix[i].id1);
        CHECK(kd[i].id2 == matrix[i].id2);
        CHECK(kd[i].height == doctest::Approx(matrix[i].height).epsilon(1e-12));
    }
}

TEST_CASE("linkage: the automatic choice follows the data, and gives the chosen builder's tree") {
    // In 12 coordinates standard normal points defeat the k-d tree, while ten tight blobs or a
    // curve embedded in the same space do not: the choice must see the difference, and every
    // choice must give the tree its builder gives when asked by name.
    agglo::test::Rng rng(31);
    const auto normal_value = [&] { // Irwin-Hall: near enough to normal for this purpose
        double sum = -6;
        for (int k = 0; k < 12; ++k) sum += rng.uniform();
        return sum;
    };
    const std::size_t n = 1500, dim = 12;
    agglo::PointTable normal{dim, {}}, blobs{dim, {}}, curve{dim, {}};
    std::vector<double> centres(10 * dim);
    for (double& c : centres) c = 100 * rng.uniform();
    for (std::size_t i = 0; i < n; ++i) {
        const double t = rng.uniform();
        for (std::size_t k = 0; k < dim; ++k) {
            normal.values.push_back(normal_value());
            blobs.values.push_back(centres[(i % 10) * dim + k] + normal_value());
            curve.values.push_back(std::sin(3.0 * t * double(k + 1)) + 1e-6 * normal_value());
        }
    }
    for (const agglo::Linkage method : {agglo::Linkage::ward, agglo::Linkage::centroid, agglo::Linkage::median}) {
        CAPTURE(agglo::name_of(method));
        // 1500 rows: Ward's chains scan 2 to 3 times per merge, and the matrix beats them from 11 coordinates.
        const agglo::LinkageAlgorithm scans =
            method == agglo::Linkage::ward ? agglo::LinkageAlgorithm::matrix : agglo::LinkageAlgorithm::vectors;
        CHECK(agglo::automatic_linkage(method, normal).algorithm == scans);
        CHECK(agglo::automatic_linkage(method, blobs).algorithm == agglo::LinkageAlgorithm::points);
        CHECK(agglo::automatic_linkage(method, curve).algorithm == agglo::LinkageAlgorithm::points);
        for (const agglo::PointTable* points : {&normal, &blobs, &curve}) {
            const auto automatic = agglo::linkage(method, *points);
            CHECK(automatic == agglo::linkage(method, *points, agglo::automatic_linkage(method, *points)));
            // Tie-free data: the k-d and the centroid builders agree bit for bit (the matrix's
            // Lance-Williams heights are SciPy's arithmetic, not the centroids').
            if (agglo::automatic_linkage(method, *points).algorithm != agglo::LinkageAlgorithm::matrix)
                CHECK(automatic == agglo::linkage(method, *points, {agglo::LinkageAlgorithm::vectors}));
        }
    }
    CHECK_THROWS_AS((void)agglo::automatic_linkage(agglo::Linkage::average, normal), agglo::InputError);
    // A coordinate beyond the policy's range is named by its row in the input (11), not in the
    // sample (1): the stride sample takes rows k * 1500 / 128.
    agglo::PointTable far = normal;
    far.values[11 * dim + 3] = 1e300;
    CHECK_THROWS_WITH_AS((void)agglo::linkage(agglo::Linkage::ward, far), doctest::Contains("element 11: "),
                         agglo::InputError);
}

TEST_CASE("linkage: float rows read in place give the bits of their double values") {
    // Every algorithm on float rows against the same values widened into a PointTable: in 5
    // coordinates (Boruvka, the k-d builders) and in 24 (Prim, the centroid scans), every set kind.
    using Algorithm = agglo::LinkageAlgorithm;
    agglo::test::Rng rng(17);
    for (const std::size_t dim : {std::size_t(5), std::size_t(24)})
        for (const agglo::test::SetKind kind : agglo::test::all_set_kinds) {
            std::vector<float> values;
            for (std::size_t i = 0; i < 180 * dim; ++i) {
                const double u = rng.uniform();
                values.push_back(kind == agglo::test::SetKind::random                        ? float(100 * u - 50)
                                 : kind == agglo::test::SetKind::duplicates && i >= 90 * dim ? values[i - 90 * dim]
                                                                                             : float(int(4 * u)));
            }
            const agglo::PointRows<float> rows{values, dim};
            const agglo::PointTable widened{dim, std::vector<double>(values.begin(), values.end())};
            for (const agglo::Linkage method :
                 {agglo::Linkage::single, agglo::Linkage::complete, agglo::Linkage::average, agglo::Linkage::weighted,
                  agglo::Linkage::ward, agglo::Linkage::centroid, agglo::Linkage::median}) {
                CAPTURE(dim);
                CAPTURE(agglo::name_of(method));
                std::vector<agglo::LinkageOptions> choices{{Algorithm::automatic}, {Algorithm::matrix}};
                if (agglo::has_point_policy(method)) {
                    choices.push_back({Algorithm::vectors});
                    if (dim <= agglo::max_point_dimension)
                        choices.push_back({Algorithm::points, agglo::BuilderKind::heap});
                    CHECK(agglo::automatic_linkage(method, rows).algorithm ==
                          agglo::automatic_linkage(method, widened).algorithm);
                }
                for (const agglo::LinkageOptions& options : choices)
                    CHECK(agglo::linkage(method, rows, options) == agglo::linkage(method, widened, options));
            }
            CHECK(agglo::single_linkage_walk(rows) == agglo::single_linkage_walk(widened));
        }
    const std::vector<float> bad{0, 1, 2, std::numeric_limits<float>::infinity()};
    CHECK_THROWS_WITH_AS((void)agglo::linkage(agglo::Linkage::average, agglo::PointRows<float>{bad, 2}),
                         doctest::Contains("element 1: coordinate 1"), agglo::InputError);
}

TEST_CASE("linkage: scikit-learn's single linkage is SciPy's with each pair in the walk's order") {
    for (const agglo::test::SetKind kind : agglo::test::all_set_kinds) {
        CAPTURE(int(kind));
        const agglo::PointTable points = agglo::test::table_of(agglo::test::make_points<3>(kind, 300, 12));
        const CondensedMatrix matrix = agglo::euclidean_distances(points);
        const auto walk = agglo::single_linkage_walk(points);
        CHECK(walk == agglo::single_linkage_walk(matrix));
        const auto scipy = agglo::linkage(agglo::Linkage::single, points, {agglo::LinkageAlgorithm::matrix});
        REQUIRE(walk.size() == scipy.size());
        bool some_swapped = false;
        for (std::size_t i = 0; i < walk.size(); ++i) {
            CHECK(std::min(walk[i].id1, walk[i].id2) == scipy[i].id1);
            CHECK(std::max(walk[i].id1, walk[i].id2) == scipy[i].id2);
            CHECK(walk[i].height == scipy[i].height);
            CHECK(walk[i].size == scipy[i].size);
            some_swapped |= walk[i].id1 > walk[i].id2;
        }
        CHECK(some_swapped); // the order is the walk's, not the ids'
    }
    CHECK_THROWS_AS((void)agglo::single_linkage_walk(agglo::PointTable{2, {0, 0}}), agglo::InputError);
}

TEST_CASE("linkage: a matrix larger than the machine's memory is refused before allocating") {
    // 2^22 observations: the square needs 128 TiB, the condensed matrix 64 TiB.
    const std::size_t n = std::size_t(1) << 22;
    agglo::PointTable points{1, std::vector<double>(n)};
    for (std::size_t i = 0; i < n; ++i) points.values[i] = double(i);
    REQUIRE(agglo::physical_memory_bytes() > 0);
    CHECK_THROWS_WITH_AS((void)agglo::linkage(agglo::Linkage::average, points),
                         doctest::Contains("the condensed distance matrix of 4194304 observations needs 65536.0 GiB"),
                         agglo::MemoryError);
    agglo::MatrixBuilderConfig square;
    square.layout = agglo::MatrixBuilderConfig::Layout::square;
    CHECK_THROWS_WITH_AS((void)agglo::MatrixNnChainBuilder::build_euclidean(points, lw::Average{}, square),
                         doctest::Contains("the 4194304 x 4194304 distance matrix needs 131072.0 GiB"),
                         agglo::MemoryError);
    CHECK_THROWS_WITH_AS((void)agglo::euclidean_distances(points),
                         doctest::Contains("the condensed distance matrix of 4194304 observations needs 65536.0 GiB"),
                         agglo::MemoryError);
}

namespace {

/// For every distinct height, the partition of the elements after all merges up to it, each
/// element named by the smallest element of its cluster: what single linkage fixes even when
/// lengths tie (every minimum spanning tree has the same partitions).
std::vector<std::vector<std::uint32_t>> partitions_by_height(const ClusterTree& tree) {
    const std::size_t n = tree.element_count();
    std::vector<const agglo::ClusterNode*> internal;
    for (std::size_t i = n; i < tree.nodes.size(); ++i) internal.push_back(&tree.nodes[i]);
    std::vector<std::uint32_t> parent(tree.nodes.size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = std::uint32_t(i);
    const auto find = [&](std::uint32_t v) {
        while (parent[v] != v) v = parent[v];
        return v;
    };
    std::vector<std::vector<std::uint32_t>> out;
    for (std::size_t k = 0; k < internal.size(); ++k) {
        const std::uint32_t node = std::uint32_t(n + k);
        parent[internal[k]->left] = parent[internal[k]->right] = node;
        if (k + 1 < internal.size() && internal[k + 1]->height == internal[k]->height) continue;
        std::vector<std::uint32_t> smallest(tree.nodes.size(), std::uint32_t(-1)), label(n);
        for (std::uint32_t e = 0; e < n; ++e) smallest[find(e)] = std::min(smallest[find(e)], e);
        for (std::uint32_t e = 0; e < n; ++e) label[e] = smallest[find(e)];
        out.push_back(label);
    }
    return out;
}

/// Boruvka's tree against Prim's: the same bits where no lengths tie, else the same heights and
/// partitions.
template <agglo::RowsOfPoints Points>
void check_against_prim(const Points& points, bool tie_free, const agglo::BoruvkaMstBuilder::Config& config) {
    const std::size_t n = points.rows();
    const ClusterTree boruvka = agglo::BoruvkaMstBuilder::build(points, config);
    const ClusterTree prim = agglo::MatrixMstBuilder::build_euclidean(points);
    CAPTURE(n);
    CAPTURE(points.dimension);
    CAPTURE(config.leaf_size);
    REQUIRE(agglo::validate(boruvka, n));
    if (tie_free) CHECK(agglo::bitwise_equal(boruvka, prim));
    for (std::size_t i = n; i < prim.nodes.size(); ++i) CHECK(boruvka.nodes[i].height == prim.nodes[i].height);
    CHECK(partitions_by_height(boruvka) == partitions_by_height(prim));
}

template <std::size_t D>
void check_boruvka_against_prim(agglo::test::SetKind kind, std::size_t n, std::uint64_t seed,
                                std::uint32_t leaf_size = 2) {
    CAPTURE(agglo::test::name(kind));
    check_against_prim(agglo::test::table_of(agglo::test::make_points<D>(kind, n, seed)),
                       kind == agglo::test::SetKind::random, {leaf_size});
}

} // namespace

TEST_CASE("boruvka: Prim's tree where no lengths tie, its partitions where they do") {
    for (const agglo::test::SetKind kind : agglo::test::all_set_kinds) {
        for (std::uint64_t seed = 1; seed <= 3; ++seed) {
            check_boruvka_against_prim<1>(kind, 50 * seed, seed);
            check_boruvka_against_prim<2>(kind, 300 * seed, seed);
            check_boruvka_against_prim<3>(kind, 400, seed);
            check_boruvka_against_prim<7>(kind, 250, seed);
            check_boruvka_against_prim<20>(kind, 120, seed);
        }
    }
    for (const std::size_t n : {std::size_t(1), std::size_t(2), std::size_t(3)})
        check_boruvka_against_prim<2>(agglo::test::SetKind::random, n, 4);
    const agglo::PointTable same{2, std::vector<double>(2 * 40, 3.0)}; // one point forty times
    const ClusterTree copies = agglo::BoruvkaMstBuilder::build(same);
    REQUIRE(agglo::validate(copies, 40));
    CHECK(copies.nodes.back().height == 0.0);
}

TEST_CASE("boruvka: Prim's tree in every unrolled dimension, with the default leaves") {
    // The searches are compiled for 1 to 8 coordinates and run-time ones above; leaves of 32 to
    // 128 points, scanned eight at a time, partly filled where the set is not a multiple of eight.
    for (const agglo::test::SetKind kind : agglo::test::all_set_kinds) {
        check_boruvka_against_prim<1>(kind, 901, 5, 0);
        check_boruvka_against_prim<2>(kind, 1203, 5, 0);
        check_boruvka_against_prim<3>(kind, 1500, 5, 0);
        check_boruvka_against_prim<4>(kind, 1000, 5, 0);
        check_boruvka_against_prim<5>(kind, 999, 5, 0);
        check_boruvka_against_prim<6>(kind, 800, 5, 0);
        check_boruvka_against_prim<7>(kind, 777, 5, 0);
        check_boruvka_against_prim<8>(kind, 1100, 5, 0);
        check_boruvka_against_prim<9>(kind, 650, 5, 0);
        check_boruvka_against_prim<12>(kind, 700, 5, 0);
        check_boruvka_against_prim<8>(kind, 300, 6, 5);
    }
}

TEST_CASE("boruvka: Prim's tree on float rows and at the ends of the double range") {
    const agglo::PointTable base =
        agglo::test::table_of(agglo::test::make_points<4>(agglo::test::SetKind::random, 1500, 11));
    // Lengths near 1e-155 have subnormal squares (the searches' looser threshold), 1e-300 squares
    // that vanish (every length 0, all tied), 1e150 squares near the top of the range.
    for (const double scale : {1.0, 1e-155, 1e-300, 1e150}) {
        CAPTURE(scale);
        agglo::PointTable scaled = base;
        for (double& v : scaled.values) v *= scale;
        check_against_prim(scaled, scale == 1.0 || scale == 1e150, {});
        check_against_prim(scaled, scale == 1.0 || scale == 1e150, {3});
    }
    std::vector<float> narrow(base.values.begin(), base.values.end());
    check_against_prim(agglo::PointRows<float>{narrow, 4}, true, {});
}

TEST_CASE("boruvka: the search share tells data near a curve from data that fill their coordinates") {
    agglo::test::Rng rng(41);
    const std::size_t n = 4096, dim = 16;
    agglo::PointTable filled{dim, {}}, curve{dim, {}};
    for (std::size_t i = 0; i < n; ++i) {
        const double t = rng.uniform();
        for (std::size_t k = 0; k < dim; ++k) {
            filled.values.push_back(rng.uniform());
            curve.values.push_back(std::sin(3.0 * t * double(k + 1)) + 1e-6 * rng.uniform());
        }
    }
    const double full = agglo::BoruvkaMstBuilder::search_share(filled);
    CHECK(full > 0.3);
    // Stopped early once past the limit, and then above it.
    const double stopped = agglo::BoruvkaMstBuilder::search_share(filled, 128, 0.05);
    CHECK(stopped > 0.05);
    CHECK(stopped < full);
    const double near_curve = agglo::BoruvkaMstBuilder::search_share(curve);
    CHECK(near_curve < 0.05);
    CHECK(agglo::BoruvkaMstBuilder::search_share(curve, 128, 0.05) == near_curve);
    CHECK(agglo::BoruvkaMstBuilder::search_share(curve) == near_curve);
    // So single linkage takes Boruvka's tree for the curve, Prim's for the rest; both are the
    // matrix's rows on tie-free data.
    for (const agglo::PointTable* points : {&filled, &curve})
        CHECK(agglo::linkage(agglo::Linkage::single, *points) ==
              agglo::linkage(agglo::Linkage::single, *points, {agglo::LinkageAlgorithm::matrix}));
}

TEST_CASE("boruvka: the same bits for 1, 2 and 4 threads and perturbed schedules") {
    const agglo::PointTable points =
        agglo::test::table_of(agglo::test::make_points<3>(agglo::test::SetKind::integer_grid, 3000, 8));
    const agglo::PointTable normal =
        agglo::test::table_of(agglo::test::make_points<6>(agglo::test::SetKind::random, 20000, 9));
    const ClusterTree one = agglo::BoruvkaMstBuilder::build(points);
    const ClusterTree normal_one = agglo::BoruvkaMstBuilder::build(normal);
    for (const int threads : {1, 2, 4})
        for (const std::uint64_t perturb : {std::uint64_t{0}, std::uint64_t{17}}) {
            tbb::task_arena arena(threads);
            const ClusterTree many = arena.execute([&] {
                return agglo::BoruvkaMstBuilder::build(points, {4, agglo::parallel::Schedule{7, perturb}});
            });
            CHECK(agglo::bitwise_equal(many, one));
            // Default leaves: what each point knows of its edge across rounds depends on the
            // schedule; the tree must not.
            const ClusterTree normal_many = arena.execute([&] {
                return agglo::BoruvkaMstBuilder::build(normal, {0, agglo::parallel::Schedule{64, perturb}});
            });
            CHECK(agglo::bitwise_equal(normal_many, normal_one));
        }
}
