// Numerical stability and bad input: every dissimilarity with every builder that
// accepts it, on degenerate, stiff, tie-only and tiny inputs; bad input throws InputError
// naming the element and the field; the floating-point rules of DESIGN.md
// ("Floating-point rules"): exact symmetry, one rounding on every code path, true k-d bounds,
// no chain cycle on ties. The harness (tests/stability/harness.hpp) is shared with the table
// program and the soak run.

#include "stability/harness.hpp"

#include <agglo/core/float.hpp>
#include <agglo/dissimilarity/light_cluster.hpp>
#include <agglo/runtime/build.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

using namespace agglo;
using namespace agglo::stability;

namespace {

/// Runs check_case for every named case at sizes `sizes` (set-summary policies: `small_sizes`).
template <class D>
void sweep_named_cases(const char* policy, std::initializer_list<std::size_t> sizes,
                       std::initializer_list<std::size_t> small_sizes, const char* group) {
    for (const NamedCase& c : named_cases()) {
        if (std::string(c.group) != group) continue;
        for (std::size_t n : set_summaries<D> ? small_sizes : sizes) {
            const std::uint64_t seed = 4000 + n;
            const auto elements = case_elements<D>(c, n, seed);
            const CaseResult r = check_case<D>(elements);
            INFO("policy ", policy, ", case '", c.name, "', N = ", n, ", seed = ", seed);
            CHECK_MESSAGE(r.ok(), r.problems());
        }
    }
}

template <class D>
void sweep_group(const char* group) {
    sweep_named_cases<D>("", {1, 2, 3, 5, 17, 90}, {1, 2, 3, 5, 14}, group);
}

void sweep_all_policies(const char* group) {
    for_each_policy([&]<class D>(const char* name) {
        INFO("policy ", name);
        sweep_group<D>(group);
    });
}

} // namespace

// --- every case x every policy x every builder ---------------------------------------------

TEST_CASE("stability: degenerate geometry, every policy and builder equals greedy, finite, deterministic") {
    sweep_all_policies("degenerate");
}
TEST_CASE("stability: stiff scales, every policy and builder equals greedy, finite, deterministic") {
    sweep_all_policies("stiff");
}
TEST_CASE("stability: tie-only inputs, every policy and builder equals greedy, finite, deterministic") {
    sweep_all_policies("ties");
    sweep_all_policies("random");
}

TEST_CASE("stability: extreme light sets, every builder equals greedy, finite, deterministic") {
    // Intensities from 1e-20 to 1e20, zero intensities, one direction, opposite directions (the
    // cone over the whole sphere), coincident lights: omni monochrome and oriented RGB.
    const auto sweep = [&]<class Light>() {
        for (const test::LightSet kind : test::all_light_sets)
            for (std::size_t n : {1, 2, 5, 90, 400}) {
                const std::uint64_t seed = 4100 + n;
                const auto lights = test::make_lights<Light>(kind, n, seed);
                const CaseResult r = check_case<LightCluster<Light>>(std::span<const Light>(lights));
                INFO("light set '", test::name(kind), "', N = ", n, ", seed = ", seed);
                CHECK_MESSAGE(r.ok(), r.problems());
            }
    };
    sweep.operator()<OmniLight<1>>();
    sweep.operator()<OrientedLight<3>>();
}

TEST_CASE("stability: heap is the oracle at N = 400 on stiff and tie-only boxes and points") {
    for (const NamedCase& c : named_cases()) {
        INFO("case '", c.name, "'");
        const auto boxes = case_elements<SurfaceArea<float>>(c, 400, 77);
        CaseResult r = check_case<SurfaceArea<float>>(boxes, false);
        CHECK_MESSAGE(r.ok(), r.problems());
        const auto points = case_elements<Ward<P3>>(c, 400, 78);
        r = check_case<Ward<P3>>(points, false);
        CHECK_MESSAGE(r.ok(), r.problems());
    }
}

// --- regressions ---------------------------------------------------------------------------

namespace {

const NamedCase& named_case(const std::string& name) {
    for (const NamedCase& c : named_cases())
        if (c.name == name) return c;
    FAIL("no named case '", name, "'");
    return named_cases().front();
}

} // namespace

TEST_CASE("stability: regression: Ward on duplicated points, locally-ordered and parallel equal greedy") {
    // Soak case seed 11554966721453809938 (agglo_soak --replay): ward<double>, duplicated
    // elements, N = 64, element seed 4466942915063509661 (drawn by the soak's Rng from the case
    // seed). Before the centroid clamp (point_cluster_metric.hpp, merge) local and parallel
    // built other clusters than naive and heap: copies of one point got centroids an ulp apart.
    const NamedCase& duplicated = named_case("duplicated elements");
    {
        const auto points = case_elements<Ward<P3>>(duplicated, 64, 4466942915063509661ull);
        const CaseResult r = check_case<Ward<P3>>(points);
        CHECK_MESSAGE(r.ok(), r.problems());
    }
    // The same family over many seeds and sizes, double and float points (naive oracle).
    for (std::uint64_t seed = 1; seed <= 40; ++seed)
        for (std::size_t n : {16u, 64u, 150u}) {
            INFO("seed ", seed, ", N = ", n);
            const auto points = case_elements<Ward<P3>>(duplicated, n, seed);
            CaseResult r = check_case<Ward<P3>>(points);
            CHECK_MESSAGE(r.ok(), r.problems());
            const auto float_points = case_elements<Ward<glm::vec3>>(duplicated, n, seed);
            r = check_case<Ward<glm::vec3>>(float_points);
            CHECK_MESSAGE(r.ok(), r.problems());
        }
}

TEST_CASE_TEMPLATE("floating-point rules: clusters of copies of one point keep it as centroid, at distance 0", D,
                   Ward<P3>, Ward<glm::vec3>, Centroid<P3>) {
    // The root cause of the Ward regression above: sum / count of k copies of x is not x in
    // floating point (3 x 0.1 / 3 = 0.10000000000000002). Any merge order, any count.
    test::Rng rng(12);
    std::size_t moved = 0, clusters = 0;
    for (int trial = 0; trial < 300; ++trial) {
        typename D::Element p{};
        for (std::size_t k = 0; k < PointTraits<typename D::Element>::dimension; ++k)
            p[static_cast<decltype(0)>(k)] = static_cast<typename PointTraits<typename D::Element>::Scalar>(
                log_uniform(rng, -20, 20) * (rng.uniform() - 0.5));
        const auto leaf = D::leaf(p);
        std::vector<typename D::Summary> pool{leaf};
        for (int step = 0; step < 40; ++step) {
            const auto a = pool[rng.below(pool.size())]; // copies: push_back may reallocate
            const auto b = pool[rng.below(pool.size())];
            pool.push_back(rng.below(2) ? D::merge(a, b) : D::merge(b, a));
            ++clusters;
            const auto& merged = pool.back();
            moved += merged.centroid != leaf.centroid;
            CHECK(D::distance(merged, leaf) == 0);
            CHECK(D::distance(merged, a) == 0);
        }
    }
    CHECK(moved == 0);
    CHECK(clusters == 300 * 40);
}

// --- extreme counts ------------------------------------------------------------------------

TEST_CASE("stability: N = 0 is an InputError for every builder") {
    const std::vector<Box> none;
    const std::vector<P3> no_points;
    const std::string message = "empty input: N = 0, at least one element is needed";
    CHECK_THROWS_WITH_AS((void)NaiveBuilder::build<SurfaceArea<>>(none), message.c_str(), InputError);
    CHECK_THROWS_WITH_AS((void)HeapBuilder::build<SurfaceArea<>>(none), message.c_str(), InputError);
    CHECK_THROWS_WITH_AS((void)LocallyOrderedBuilder::build<SurfaceArea<>>(none), message.c_str(), InputError);
    CHECK_THROWS_WITH_AS((void)ParallelLocallyOrderedBuilder::build<SurfaceArea<>>(none), message.c_str(), InputError);
    CHECK_THROWS_WITH_AS((void)HeapBuilder::build<Centroid<P3>>(no_points), message.c_str(), InputError);
    CHECK_THROWS_WITH_AS((void)ParallelLocallyOrderedBuilder::build<Ward<P3>>(no_points), message.c_str(), InputError);
    CHECK_THROWS_WITH_AS((void)LocallyOrderedBuilder::build<ConvexHullVolume<P3>>(no_points), message.c_str(),
                         InputError);
}

TEST_CASE("stability: N = 1, 2, 3 give 1, 3, 5 nodes under every policy and builder") {
    for_each_policy([]<class D>(const char* name) {
        for (std::size_t n : {1u, 2u, 3u}) {
            const auto elements = to_elements<D>(random_boxes(n, 9, 0, 1, 0.1));
            const CaseResult r = check_case<D>(elements);
            INFO(name, " N = ", n);
            CHECK_MESSAGE(r.ok(), r.problems());
            for (const Run& run : r.runs) CHECK(run.depth == (n == 1 ? 0 : n - 1));
        }
    });
}

// --- bad input -----------------------------------------------------------------------------

namespace {

/// The InputError message of every builder on `elements`; all must agree.
template <class D>
std::string input_error_of(const std::vector<typename D::Element>& elements) {
    std::vector<std::string> messages;
    auto attempt = [&](auto&& build) {
        try {
            (void)build();
            messages.push_back("no error");
        } catch (const InputError& e) {
            messages.emplace_back(e.what());
        } catch (const std::exception& e) {
            messages.push_back(std::string("not an InputError: ") + e.what());
        }
    };
    attempt([&] { return NaiveBuilder::build<D>(elements); });
    attempt([&] { return HeapBuilder::build<D>(elements); });
    if constexpr (ReducibleDissimilarity<D>) {
        attempt([&] { return LocallyOrderedBuilder::build<D>(elements); });
        tbb::task_arena arena(2);
        attempt([&] {
            ClusterTree t;
            arena.execute([&] { t = ParallelLocallyOrderedBuilder::build<D>(elements); });
            return t;
        });
    }
    for (const std::string& m : messages)
        if (m != messages.front()) return "builders disagree: '" + messages.front() + "' vs '" + m + "'";
    return messages.front();
}

} // namespace

TEST_CASE_TEMPLATE("stability: NaN, +-Inf and inverted boxes throw InputError naming element and field", D,
                   SurfaceArea<float>, Volume<double>) {
    using T = typename D::Element::coordinate_type;
    const T bad_values[] = {std::numeric_limits<T>::quiet_NaN(), std::numeric_limits<T>::infinity(),
                            -std::numeric_limits<T>::infinity(), std::numeric_limits<T>::signaling_NaN()};
    const char* axis[] = {"x", "y", "z"};
    for (std::size_t index : {0u, 6u, 11u}) {
        for (int k = 0; k < 3; ++k) {
            for (bool upper : {false, true}) {
                for (T bad : bad_values) {
                    auto boxes = to_elements<D>(random_boxes(12, 5, 0, 1, 0.1));
                    (upper ? boxes[index].upper : boxes[index].lower)[k] = bad;
                    const std::string expected = "element " + std::to_string(index) + ": " +
                                                 (upper ? "upper." : "lower.") + axis[k] + " is " +
                                                 (std::isnan(bad) ? "NaN" : "infinite");
                    CHECK(input_error_of<D>(boxes) == expected);
                }
            }
            auto boxes = to_elements<D>(random_boxes(12, 5, 0, 1, 0.1));
            boxes[index].lower[k] = boxes[index].upper[k] + T(1);
            const std::string message = input_error_of<D>(boxes);
            CHECK(message.starts_with("element " + std::to_string(index) + ": inverted box: lower." + axis[k]));
            // The smallest inversion: one ulp.
            boxes = to_elements<D>(random_boxes(12, 5, 0, 1, 0.1));
            boxes[index].lower[k] = std::nextafter(boxes[index].upper[k], std::numeric_limits<T>::infinity());
            CHECK(input_error_of<D>(boxes).starts_with("element " + std::to_string(index) + ": inverted box"));
        }
    }
}

TEST_CASE_TEMPLATE("stability: non-finite point coordinates throw InputError naming element and coordinate", D,
                   Ward<P3>, Centroid<P3>, Diameter<P3>, ConvexHullVolume<P3>, Ward<glm::vec3>) {
    using T = typename PointTraits<typename D::Element>::Scalar;
    for (std::size_t index : {0u, 4u, 9u})
        for (int k = 0; k < 3; ++k)
            for (T bad : {std::numeric_limits<T>::quiet_NaN(), std::numeric_limits<T>::infinity(),
                          -std::numeric_limits<T>::infinity()}) {
                auto points = to_elements<D>(random_boxes(10, 6, 0, 1, 0));
                points[index][k] = bad;
                CHECK(input_error_of<D>(points) == "element " + std::to_string(index) + ": coordinate " +
                                                       std::to_string(k) + " is " +
                                                       (std::isnan(bad) ? "NaN" : "infinite"));
            }
}

TEST_CASE_TEMPLATE(
    "stability: point coordinates beyond the metric's range throw InputError naming element and coordinate", D,
    Ward<P3>, Centroid<P3>, Diameter<P3>, ConvexHullVolume<P3>) {
    // Beyond the range a squared distance (or a hull determinant) could overflow double; at the
    // range's edge every height is finite. Found by fuzzing: Diameter on raw double bit
    // patterns near 1e305 gave +inf diameters (tests/fuzz/regressions/engine/diameter_double_*).
    const bool hull = std::is_same_v<D, ConvexHullVolume<P3>>;
    const int exponent = hull ? 300 : 480;
    const std::string metric = std::is_same_v<D, Ward<P3>>       ? "ward"
                               : std::is_same_v<D, Centroid<P3>> ? "centroid"
                               : hull                            ? "hull volume"
                                                                 : "diameter";
    const double limit = std::ldexp(1.0, exponent);
    auto points = to_elements<D>(random_boxes(10, 6, 0, 1, 0));
    points[2] = {limit, -limit, limit};
    points[7] = {-limit, limit, -limit};
    points[8] = {limit, limit, -limit};
    points[9] = {-limit, -limit, limit};
    if constexpr (std::is_same_v<D, ConvexHullVolume<P3>>) {
        // The hull is non-decreasing as computed only on small integers (its header): check
        // finiteness alone, on the builder that is exact for any dissimilarity.
        for (const ClusterNode& node : HeapBuilder::build<D>(points).nodes) CHECK(std::isfinite(node.height));
    } else {
        const CaseResult r = check_case<D>(points);
        CHECK_MESSAGE(r.ok(), r.problems());
    }
    for (std::size_t index : {0u, 4u, 9u})
        for (int k = 0; k < 3; ++k) {
            auto bad = points;
            bad[index][k] = (k == 1 ? -1 : 1) * std::nextafter(limit, 2 * limit);
            const std::string message = input_error_of<D>(bad);
            INFO(message);
            CHECK(message.starts_with("element " + std::to_string(index) + ": coordinate " + std::to_string(k) + " = " +
                                      (k == 1 ? "-" : "")));
            CHECK(message.find(" is out of range for the " + metric + " metric (|coordinate| must be at most 2^" +
                               std::to_string(exponent) + " = ") != std::string::npos);
            CHECK(message.ends_with(", so that every d is finite)"));
        }
    auto huge = points;
    huge[4][0] = 1e300;
    CHECK(input_error_of<D>(huge).starts_with("element 4: coordinate 0 = 1e+300 is out of range"));
}

TEST_CASE("stability: point tables of the wrong shape or dimension throw InputError from cluster_points") {
    PointTable table;
    table.dimension = 3;
    table.values = {0, 0, 0, 1, 1, 1, 2, 2}; // the last point has two of three coordinates
    CHECK_THROWS_WITH_AS((void)cluster_points(BuilderKind::heap, Linkage::ward, table),
                         "element 2: coordinate 2 is missing (the point table holds 8 values, not a multiple of "
                         "its dimension 3)",
                         InputError);
    table.values = {0, 0, 0, 1}; // element 1 has one of three
    CHECK_THROWS_WITH_AS((void)cluster_points(BuilderKind::parallel, Linkage::ward, table),
                         "element 1: coordinate 1 is missing (the point table holds 4 values, not a multiple of "
                         "its dimension 3)",
                         InputError);
    table.dimension = 0;
    CHECK_THROWS_AS((void)cluster_points(BuilderKind::local, Linkage::ward, table), InputError);
    table.dimension = max_point_dimension + 1;
    table.values.assign(table.dimension * 2, 1.0);
    CHECK_THROWS_WITH_AS((void)cluster_points(BuilderKind::local, Linkage::ward, table),
                         "points have 17 coordinates; 1 to 16 are supported", InputError);
    table.dimension = 2;
    table.values = {0, 0, 1, std::numeric_limits<double>::quiet_NaN(), 2, 2};
    CHECK_THROWS_WITH_AS((void)cluster_points(BuilderKind::parallel, Linkage::ward, table),
                         "element 1: coordinate 1 is NaN", InputError);
    table.values.clear();
    CHECK_THROWS_AS((void)cluster_points(BuilderKind::heap, Linkage::centroid, table), InputError);
}

// --- floating-point rules ------------------------------------------------------------------

namespace {

/// Summaries of leaves and of random merges of the case's elements: what d and the bounds see.
template <class D>
std::vector<typename D::Summary> mixed_summaries(const std::vector<typename D::Element>& elements, std::uint64_t seed) {
    std::vector<typename D::Summary> s;
    for (const auto& e : elements) s.push_back(D::leaf(e));
    test::Rng rng(seed);
    const std::size_t leaves = s.size();
    for (std::size_t i = 0; i < leaves / 2; ++i) s.push_back(D::merge(s[rng.below(s.size())], s[rng.below(leaves)]));
    return s;
}

template <class D>
std::uint64_t bits(typename D::Scalar v) {
    if constexpr (sizeof(v) == 4) return std::bit_cast<std::uint32_t>(v);
    else return std::bit_cast<std::uint64_t>(v);
}

/// Runs f<D>(name, summaries) over every policy and every stiff, degenerate and tie case.
template <class F>
void over_case_summaries(std::size_t n, F&& f) {
    for_each_policy([&]<class D>(const char* policy) {
        for (const NamedCase& c : named_cases()) {
            const auto s = mixed_summaries<D>(case_elements<D>(c, n, 31), 32);
            f.template operator()<D>(std::string(policy) + " / " + c.name, s);
        }
    });
}

} // namespace

TEST_CASE("floating-point rules: d(A, B) == d(B, A) bitwise on stiff values, every policy") {
    std::size_t pairs = 0;
    over_case_summaries(14, [&]<class D>(const std::string& where, const auto& s) {
        INFO(where);
        for (std::size_t i = 0; i < s.size(); ++i)
            for (std::size_t j = 0; j < s.size(); ++j) {
                ++pairs;
                const auto ab = D::distance(s[i], s[j]), ba = D::distance(s[j], s[i]);
                if (bits<D>(ab) != bits<D>(ba))
                    FAIL_CHECK("d(", i, ",", j, ") = ", ab, " but d(", j, ",", i, ") = ", ba);
                if (!(ab >= 0)) FAIL_CHECK("d(", i, ",", j, ") = ", ab, " is negative or NaN");
            }
    });
    CHECK(pairs > 20000);
}

TEST_CASE("floating-point rules: a policy's Fold gives the join of bound(s) bit for bit, stiff values") {
    std::size_t folds = 0;
    over_case_summaries(15, [&]<class D>(const std::string& where, const auto& s) {
        if constexpr (requires { typename D::Fold; }) {
            INFO(where);
            for (std::size_t i = 0; i < s.size(); ++i) {
                typename D::Fold fold;
                auto joined = D::bound(s[i]);
                fold.add(s[i]);
                for (std::size_t j = 0; j < s.size(); ++j) {
                    const std::size_t k = (i + 7 * j) % s.size(); // every member, in another order per start
                    fold.add(s[k]);
                    joined = D::join(joined, D::bound(s[k]));
                    ++folds;
                    const auto folded = fold.bound();
                    if (std::memcmp(&folded, &joined, sizeof folded) != 0)
                        FAIL_CHECK("Fold and join differ after folding ", j + 2, " summaries from ", i);
                }
            }
        }
    });
    CHECK(folds > 1000);
}

TEST_CASE("floating-point rules: rounded_down<float>(v) is the largest float <= v") {
    const double edges[] = {0.0,
                            std::ldexp(1.0, -160),
                            std::ldexp(1.0, -149),
                            std::ldexp(1.5, -149),
                            std::ldexp(1.0, -126) * (1 - 0x1p-40),
                            1.0,
                            1.0 + 0x1p-30,
                            1.0 - 0x1p-60,
                            3.0e38,
                            double(std::numeric_limits<float>::max())};
    std::vector<double> values(std::begin(edges), std::end(edges));
    test::Rng rng(12345);
    for (int i = 0; i < 20000; ++i) {
        const std::uint64_t r = rng.next();
        values.push_back(std::ldexp(double(r >> 11) * 0x1p-53, int(r % 250) - 150));
    }
    for (const double v : values) {
        float want = static_cast<float>(v);
        if (double(want) > v) want = std::nextafter(want, 0.0f);
        const float got = rounded_down<float>(v);
        if (std::memcmp(&got, &want, sizeof got) != 0) FAIL_CHECK("rounded_down(", v, ") = ", got, ", want ", want);
        CHECK(double(got) <= v);
    }
    CHECK(rounded_down<double>(0.1) == 0.1);
}

TEST_CASE("floating-point rules: the k-d bound path and the distance path round alike (no FMA contraction)") {
    // A node holding one cluster: its bound must be d itself, bit for bit, for the metrics whose
    // bound uses d's formula on the member's own values (a contracted a*b+c on one path only
    // would show up here as a one-ulp difference). Ward's queries with integer sums have a
    // shrunk bound (d may come from the sums): there only bound <= d.
    auto exact_on_singletons = []<class D>(const std::string& where, const auto& s) {
        INFO(where);
        const auto shrunk = [](const typename D::Summary& q) {
            if constexpr (requires { q.integer_sums == true; }) return bool(q.integer_sums);
            return false;
        };
        for (std::size_t i = 0; i < s.size(); ++i)
            for (std::size_t j = 0; j < s.size(); ++j) {
                const auto d = D::distance(s[i], s[j]);
                const auto b = D::lower_bound(s[i], D::bound(s[j]));
                if constexpr (std::is_same_v<D, Diameter<P3>> || std::is_same_v<D, ConvexHullVolume<P3>>) {
                    if (!(b <= d)) FAIL_CHECK("bound ", b, " > d ", d, " at ", i, ",", j);
                } else if (shrunk(s[i])) {
                    if (!(b <= d)) FAIL_CHECK("bound ", b, " > d ", d, " at ", i, ",", j);
                } else if (bits<D>(b) != bits<D>(d)) {
                    FAIL_CHECK("bound ", b, " != d ", d, " at ", i, ",", j);
                }
            }
    };
    over_case_summaries(12, exact_on_singletons);
    // And the compiler really does not contract: fl(fl(a*b)+c) differs from fma(a,b,c) here.
    volatile double a = 1.0 + std::ldexp(1.0, -30), b = 1.0 - std::ldexp(1.0, -30), c = -1.0;
    const double product = a * b;
    const double two_roundings = product + c;
    CHECK(a * b + c == two_roundings);
    CHECK(std::fma(double(a), double(b), double(c)) != two_roundings);
}

TEST_CASE("floating-point rules: every k-d lower bound <= the computed d of every member (exhaustive, stiff)") {
    // All 2^8 - 1 subsets of 8 summaries (leaves and merged clusters) as k-d nodes, every query.
    std::size_t checks = 0;
    over_case_summaries(6, [&]<class D>(const std::string& where, const auto& s) {
        INFO(where);
        const std::size_t m = std::min<std::size_t>(s.size(), 8);
        for (std::uint32_t subset = 1; subset < (1u << m); ++subset) {
            typename D::NodeBound node{};
            bool first = true;
            for (std::size_t k = 0; k < m; ++k)
                if (subset >> k & 1u) {
                    node = first ? D::bound(s[k]) : D::join(node, D::bound(s[k]));
                    first = false;
                }
            for (const auto& q : s) {
                const auto bound = D::lower_bound(q, node);
                for (std::size_t k = 0; k < m; ++k)
                    if (subset >> k & 1u) {
                        ++checks;
                        const auto d = D::distance(q, s[k]);
                        if (!(bound <= d))
                            FAIL_CHECK("subset ", subset, ": bound ", bound, " > d ", d, " of member ", k);
                    }
            }
        }
    });
    CHECK(checks > 100000);
}

TEST_CASE("floating-point rules: the locally-ordered chain cannot cycle on ties (chain steps <= 2N)") {
    // Tie-only inputs: every distance equal (coincident), or few distinct values (integer grids,
    // lattices); the strict pair order must still make every chain link strictly smaller.
    for (std::size_t n : {2u, 7u, 64u, 700u}) {
        for (const char* name : {"all coincident", "all coincident points (zero-size)", "integer grid",
                                 "regular lattice (every distance tied)", "collinear (zero-area boxes)"}) {
            const NamedCase* c = nullptr;
            for (const NamedCase& k : named_cases())
                if (std::string(k.name) == name) c = &k;
            REQUIRE(c != nullptr);
            INFO(name, " N = ", n);
            auto run = [&]<class D>() {
                const auto elements = case_elements<D>(*c, n, n);
                BuildStats stats;
                LocallyOrderedBuilder::Config config;
                config.stats = &stats;
                config.index.leaf_size = 2;
                const ClusterTree tree = LocallyOrderedBuilder::build<D>(elements, {}, config);
                CHECK(stats.chain_steps <= 2 * n);
                CHECK(stats.best_match_queries + stats.merge_decided == stats.chain_steps + stats.merges);
                CHECK(identical(tree, n <= 64 ? NaiveBuilder::build<D>(elements) : HeapBuilder::build<D>(elements)));
            };
            run.template operator()<SurfaceArea<float>>();
            run.template operator()<Volume<float>>();
            run.template operator()<Ward<P3>>();
            if (n <= 64) run.template operator()<Diameter<P3>>();
        }
    }
}

TEST_CASE("floating-point rules: a flat point set's hull volume is never negative, nor -0.0") {
    // Coplanar points with rounded coordinates: the hull's faces sum to tiny negative volumes
    // for about one set in ten without the clamp (found by fuzz_engine as negative heights).
    test::Rng rng(20261216);
    for (int c = 0; c < 20000; ++c) {
        CAPTURE(c);
        const double a = rng.uniform() * 3 - 1.5, b = rng.uniform() * 3 - 1.5;
        std::vector<glm::dvec3> points(4 + rng.below(12));
        for (glm::dvec3& p : points) {
            p.x = rng.uniform();
            p.y = rng.uniform();
            p.z = a * p.x + b * p.y;
        }
        const double volume = convex_hull(points).volume;
        REQUIRE(volume >= 0);
        REQUIRE(!std::signbit(volume));
    }
}
