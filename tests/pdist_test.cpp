// pdist's metrics (core/pdist.hpp) against their formulas written out directly on small data,
// against hand-counted boolean pairs, across thread counts, and their input errors. The
// comparison with SciPy itself is tests/python/test_metrics.py.

#include "generators.hpp"
#include "input_error.hpp"

#include <agglo/core/pdist.hpp>

#include <doctest/doctest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

namespace {

using agglo::PdistMetric;
using agglo::PdistOptions;
using agglo::PointTable;

/// n rows of `dim` coordinates, uniform in [-2, 2), about one in five a zero.
PointTable random_table(std::size_t n, std::size_t dim, std::uint64_t seed) {
    agglo::test::Rng rng(seed);
    PointTable table{dim, std::vector<double>(n * dim)};
    for (double& v : table.values) v = rng.below(5) == 0 ? 0.0 : 4.0 * rng.uniform() - 2.0;
    return table;
}

/// `f(u, v)` for every pair in pdist's order: the oracle's loop.
template <class F>
std::vector<double> direct(const PointTable& t, F&& f) {
    std::vector<double> out;
    for (std::size_t i = 0; i < t.rows(); ++i)
        for (std::size_t j = i + 1; j < t.rows(); ++j)
            out.push_back(f(&t.values[i * t.dimension], &t.values[j * t.dimension]));
    return out;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void check_close(const std::vector<double>& mine, const std::vector<double>& theirs, double relative) {
    REQUIRE(mine.size() == theirs.size());
    for (std::size_t k = 0; k < mine.size(); ++k) {
        CAPTURE(k);
        CHECK(mine[k] == doctest::Approx(theirs[k]).epsilon(relative));
    }
}

} // namespace

TEST_CASE("pdist: cityblock, sqeuclidean, chebyshev, braycurtis and canberra are their sums in coordinate order") {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        const PointTable t = random_table(3 + seed * 5, 1 + seed % 4, seed);
        const std::size_t d = t.dimension;
        CAPTURE(seed);
        CHECK(
            same_bits(agglo::pdist(t, PdistMetric::cityblock).values, direct(t, [&](const double* u, const double* v) {
                          double s = 0;
                          for (std::size_t k = 0; k < d; ++k) s += std::abs(u[k] - v[k]);
                          return s;
                      })));
        CHECK(same_bits(agglo::pdist(t, PdistMetric::sqeuclidean).values,
                        direct(t, [&](const double* u, const double* v) {
                            double s = 0;
                            for (std::size_t k = 0; k < d; ++k) s += (u[k] - v[k]) * (u[k] - v[k]);
                            return s;
                        })));
        CHECK(
            same_bits(agglo::pdist(t, PdistMetric::chebyshev).values, direct(t, [&](const double* u, const double* v) {
                          double s = 0;
                          for (std::size_t k = 0; k < d; ++k) s = std::max(s, std::abs(u[k] - v[k]));
                          return s;
                      })));
        CHECK(
            same_bits(agglo::pdist(t, PdistMetric::braycurtis).values, direct(t, [&](const double* u, const double* v) {
                          double a = 0, b = 0;
                          for (std::size_t k = 0; k < d; ++k) a += std::abs(u[k] - v[k]), b += std::abs(u[k] + v[k]);
                          return a / b;
                      })));
        CHECK(same_bits(agglo::pdist(t, PdistMetric::canberra).values, direct(t, [&](const double* u, const double* v) {
                            double s = 0;
                            for (std::size_t k = 0; k < d; ++k) {
                                const double denom = std::abs(u[k]) + std::abs(v[k]);
                                if (denom > 0) s += std::abs(u[k] - v[k]) / denom;
                            }
                            return s;
                        })));
        // Euclidean is the one definition the matrix builders share.
        CHECK(same_bits(agglo::pdist(t, "euclidean").values, agglo::euclidean_distances(t).values));
    }
}

TEST_CASE("pdist: minkowski, seuclidean, mahalanobis and cosine against their formulas") {
    const PointTable t = random_table(17, 3, 7);
    const std::size_t d = t.dimension;
    PdistOptions p3;
    p3.p = 3.0;
    check_close(agglo::pdist(t, PdistMetric::minkowski, p3).values,
                direct(t,
                       [&](const double* u, const double* v) {
                           double s = 0;
                           for (std::size_t k = 0; k < d; ++k) s += std::pow(std::abs(u[k] - v[k]), 3.0);
                           return std::cbrt(s);
                       }),
                1e-14);
    // p = 1, 2 and inf are pdist_minkowski's shortcuts to cityblock, euclidean and chebyshev.
    for (const auto& [p, metric] : {std::pair{1.0, PdistMetric::cityblock}, std::pair{2.0, PdistMetric::euclidean},
                                    std::pair{HUGE_VAL, PdistMetric::chebyshev}}) {
        PdistOptions options;
        options.p = p;
        CHECK(same_bits(agglo::pdist(t, PdistMetric::minkowski, options).values, agglo::pdist(t, metric).values));
    }
    PdistOptions var;
    var.V = std::vector<double>{0.5, 2.0, 4.0};
    check_close(agglo::pdist(t, PdistMetric::seuclidean, var).values,
                direct(t,
                       [&](const double* u, const double* v) {
                           double s = 0;
                           for (std::size_t k = 0; k < d; ++k) s += (u[k] - v[k]) * (u[k] - v[k]) / (*var.V)[k];
                           return std::sqrt(s);
                       }),
                1e-15);
    // Mahalanobis with the identity is Euclidean, bit for bit (every other product is a zero).
    PdistOptions identity;
    identity.VI = std::vector<double>{1, 0, 0, 0, 1, 0, 0, 0, 1};
    CHECK(same_bits(agglo::pdist(t, PdistMetric::mahalanobis, identity).values, agglo::euclidean_distances(t).values));
    // With a diagonal VI it is seuclidean with V = 1 / VI's diagonal, to rounding.
    PdistOptions diagonal;
    diagonal.VI = std::vector<double>{2, 0, 0, 0, 0.5, 0, 0, 0, 0.25};
    check_close(agglo::pdist(t, PdistMetric::mahalanobis, diagonal).values,
                agglo::pdist(t, PdistMetric::seuclidean, var).values, 1e-14);
    check_close(agglo::pdist(t, PdistMetric::cosine).values,
                direct(t,
                       [&](const double* u, const double* v) {
                           double uv = 0, uu = 0, vv = 0;
                           for (std::size_t k = 0; k < d; ++k) uv += u[k] * v[k], uu += u[k] * u[k], vv += v[k] * v[k];
                           return 1.0 - uv / std::sqrt(uu * vv);
                       }),
                1e-12);
    const PointTable axes{2, {1, 0, 0, 3, -2, 0}};
    const std::vector<double> cosine = agglo::pdist(axes, "cos").values;
    CHECK(cosine == std::vector<double>{1.0, 2.0, 1.0});
}

TEST_CASE("pdist: the boolean metrics on a hand-counted pair") {
    // u = 10110, v = 11010: TT = 2, TF = 1, FT = 1, FF = 1 (any non-zero, NaN too, is true).
    const PointTable t{5, {1, 0, 2.5, NAN, 0, -1, 7, 0, 1, 0}};
    const auto one = [&](const char* name) { return agglo::pdist(t, name).values.at(0); };
    CHECK(one("dice") == 2.0 / 6.0);
    CHECK(one("jaccard") == 1.0); // numeric: the 4 coordinates where one is non-zero all differ
    CHECK(one("hamming") == 4.0 / 5.0);
    CHECK(one("kulczynski1") == 1.0);
    CHECK(one("kulsinski") == 5.0 / 7.0);
    CHECK(one("rogerstanimoto") == 4.0 / 7.0);
    CHECK(one("russellrao") == 3.0 * (1.0 / 5.0)); // SciPy multiplies by 1 / n
    CHECK(one("sokalmichener") == 4.0 / 7.0);
    CHECK(one("sokalsneath") == 4.0 / 6.0);
    CHECK(one("yule") == 2.0 / 3.0);
    const PointTable zeros{3, {0, 0, 0, 0, 0, 0}};
    CHECK(agglo::pdist(zeros, "jaccard").values.at(0) == 0.0);
    CHECK(std::isnan(agglo::pdist(zeros, "dice").values.at(0))); // SciPy's 0 / 0
}

TEST_CASE("pdist: jensenshannon of distributions, and inf where SciPy gives it") {
    const PointTable t{2, {1, 0, 0, 1, 1, 1, -1, 2}};
    const std::vector<double> js = agglo::pdist(t, "js").values;
    CHECK(js[0] == doctest::Approx(std::sqrt(std::log(2.0))).epsilon(1e-15));
    CHECK(std::isinf(js[2])); // a negative entry
}

TEST_CASE("pdist: the same bits for 1, 2 and 4 threads") {
    const PointTable t = random_table(300, 5, 11);
    PdistOptions vi;
    vi.VI = std::vector<double>(25, 0.0);
    for (std::size_t k = 0; k < 5; ++k) (*vi.VI)[k * 6] = 1.0 + double(k);
    (*vi.VI)[1] = (*vi.VI)[5] = 0.25;
    const auto run = [&](int threads, PdistMetric metric, const PdistOptions& options) {
        tbb::task_arena arena(threads);
        return arena.execute([&] { return agglo::pdist(t, metric, options).values; });
    };
    for (const auto& [metric, options] :
         {std::pair{PdistMetric::correlation, PdistOptions{}}, std::pair{PdistMetric::mahalanobis, vi},
          std::pair{PdistMetric::yule, PdistOptions{}}}) {
        const std::vector<double> one = run(1, metric, options);
        for (const int threads : {2, 4}) CHECK(same_bits(run(threads, metric, options), one));
    }
}

TEST_CASE("pdist: names, aliases and parameters are checked") {
    using agglo::test::contains;
    using agglo::test::input_error;
    const PointTable t = random_table(4, 2, 3);
    CHECK(agglo::parse_pdist_metric("CityBlock") == PdistMetric::cityblock);
    CHECK(agglo::parse_pdist_metric("matching") == PdistMetric::hamming);
    for (const auto& [alias, metric] : agglo::pdist_metric_aliases())
        CHECK(agglo::parse_pdist_metric(agglo::pdist_metric_name(metric)) == metric);
    CHECK(input_error([&] { return agglo::pdist(t, "manhattan"); }) == "Unknown Distance Metric: manhattan");
    CHECK(
        contains(input_error([&] { return agglo::pdist(t, PdistMetric::seuclidean); }), "needs the variance vector V"));
    PdistOptions short_v;
    short_v.V = std::vector<double>{1.0};
    CHECK(contains(input_error([&] { return agglo::pdist(t, PdistMetric::seuclidean, short_v); }),
                   "has 1 entries, expected 2"));
    PdistOptions negative;
    negative.w = std::vector<double>{1.0, -1.0};
    CHECK(contains(input_error([&] { return agglo::pdist(t, PdistMetric::cityblock, negative); }), "non-negative"));
    CHECK(contains(input_error([&] { return agglo::pdist(t, PdistMetric::jensenshannon, negative); }),
                   "takes no weights"));
    PdistOptions p0;
    p0.p = 0.0;
    CHECK(
        contains(input_error([&] { return agglo::pdist(t, PdistMetric::minkowski, p0); }), "p must be greater than 0"));
    CHECK(contains(input_error([&] { return agglo::pdist(t, PdistMetric::cosine, p0); }), "takes no parameter p"));
    // Weights of 1 change nothing: w * |x - y| is |x - y|.
    PdistOptions ones;
    ones.w = std::vector<double>{1.0, 1.0};
    CHECK(same_bits(agglo::pdist(t, PdistMetric::cityblock, ones).values,
                    agglo::pdist(t, PdistMetric::cityblock).values));
    CHECK(agglo::pdist(PointTable{2, {1, 2}}, "cosine").values.empty());
}
