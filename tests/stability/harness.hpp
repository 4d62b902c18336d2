#pragma once
// The stability harness shared by the ctest suite (tests/stability_test.cpp), the table program
// (agglo_stability_table) and the soak run (agglo_soak): the named input cases and
// one function that runs every builder a dissimilarity accepts on a case and checks the result.

#include "generators.hpp"

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/convex_hull_volume.hpp>
#include <agglo/dissimilarity/diameter.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <glm/vec3.hpp>
#include <oneapi/tbb/task_arena.h>

#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace agglo::stability {

using P3 = std::array<double, 3>;

// ---------------------------------------------------------------------------------------------
// The numbers a summary holds, for every summary type the policies use: finite, and no -0.0.

template <class T, class F>
void for_each_number(const BasicBox<T>& b, F&& f) {
    for (int k = 0; k < 3; ++k) f(double(b.lower[k])), f(double(b.upper[k]));
}
template <std::size_t N, bool I, class F>
void for_each_number(const PointCluster<N, I>& s, F&& f) {
    for (std::size_t k = 0; k < N; ++k) f(s.sum[k]), f(s.centroid[k]);
    f(s.count);
}
template <class F>
void for_each_number(const Hull& h, F&& f) {
    for (const auto& v : h.vertices) f(v.x), f(v.y), f(v.z);
    f(h.volume);
}
/// Diameter's summary: the points that span the cluster and its squared diameter.
template <class S>
concept DiameterSummary = requires(const S& s) {
    s.points;
    s.squared_diameter;
};
/// A light cluster's summary: a position box, an intensity and, for oriented lights, a cone.
template <class S>
concept LightSummary = requires(const S& s) {
    s.position;
    s.intensity;
};

template <DiameterSummary S, class F>
void for_each_number(const S& s, F&& f) {
    for (const auto& p : s.points)
        for (double c : p) f(c);
    f(s.squared_diameter);
}

template <LightSummary S, class F>
void for_each_number(const S& s, F&& f) {
    for_each_number(s.position, f);
    if constexpr (requires { s.direction.lower; }) for_each_number(s.direction, f);
    f(s.intensity);
}

template <class S>
bool finite(const S& s) {
    bool all = true;
    for_each_number(s, [&](double v) { all = all && std::isfinite(v); });
    return all;
}
/// Summaries hold no -0.0 (core/float.hpp): min and max are then symmetric bit for bit.
template <class S>
bool has_negative_zero(const S& s) {
    bool any = false;
    for_each_number(s, [&](double v) { any = any || (v == 0 && std::signbit(v)); });
    return any;
}

/// Which heights may be compared for monotonicity (as in equivalence_test.cpp): only where d is
/// non-decreasing as computed; Ward's rounded heights can invert by an ulp, centroid's by more.
template <class D>
constexpr bool monotone = D::non_decreasing;

/// Element count above which the heap builder, not the naive loop, is the oracle.
inline constexpr std::size_t naive_limit = 160;

// ---------------------------------------------------------------------------------------------
// One builder run and its checks.

/// What one builder did on one case: empty `problem` means every check passed.
struct Run {
    std::string builder;
    std::string problem;
    double seconds = 0;
    std::size_t depth = 0;
    BuildStats stats;
};

/// The outcome of every builder on one case.
struct CaseResult {
    std::vector<Run> runs;
    [[nodiscard]] bool ok() const {
        for (const Run& r : runs)
            if (!r.problem.empty()) return false;
        return true;
    }
    [[nodiscard]] std::string problems() const {
        std::string all;
        for (const Run& r : runs)
            if (!r.problem.empty()) all += r.builder + ": " + r.problem + "; ";
        return all;
    }
};

/// Recomputes every summary bottom-up from the elements (node i < N is the leaf of element i)
/// and checks that it is finite and that each stored height is D::distance of its children's
/// summaries bit for bit (the one function, same argument order). Returns the first problem.
template <class D>
std::string check_summaries(const ClusterTree& tree, std::span<const typename D::Element> elements) {
    const std::size_t n = elements.size();
    std::vector<typename D::Summary> summary(tree.nodes.size());
    for (std::size_t i = 0; i < n; ++i) {
        summary[i] = D::leaf(elements[i]);
        if (!finite(summary[i])) return "leaf " + std::to_string(i) + " has a non-finite summary";
        if (has_negative_zero(summary[i])) return "leaf " + std::to_string(i) + " has a -0.0 in its summary";
    }
    // Builders create parents after children, so index order is a valid bottom-up order.
    for (std::size_t i = n; i < tree.nodes.size(); ++i) {
        const ClusterNode& node = tree.nodes[i];
        if (node.left >= i || node.right >= i) return "node " + std::to_string(i) + " has a later child";
        const double d = static_cast<double>(D::distance(summary[node.left], summary[node.right]));
        if (std::bit_cast<std::uint64_t>(d) != std::bit_cast<std::uint64_t>(node.height))
            return "node " + std::to_string(i) + ": stored height " + std::to_string(node.height) +
                   " is not d(left, right) = " + std::to_string(d);
        summary[i] = D::merge(summary[node.left], summary[node.right]);
        if (!finite(summary[i])) return "node " + std::to_string(i) + " has a non-finite summary";
        if (has_negative_zero(summary[i])) return "node " + std::to_string(i) + " has a -0.0 in its summary";
    }
    return {};
}

/// Whether a height may be +inf: never on valid input (the box metrics measure in double and
/// every policy's validate() bounds the coordinates so that d fits), or, for callers that skip
/// validation on purpose, where d saturates.
enum class Overflow { forbid, saturate };

/// Checks a finished tree: validate(), finite heights (or +inf saturation where allowed; never
/// NaN), finite summaries, heights = d(children) bit for bit.
/// Heights are checked for order where D is non-decreasing and `monotone_as_computed`.
template <class D>
std::string check_tree(const ClusterTree& tree, std::span<const typename D::Element> elements,
                       Overflow overflow = Overflow::forbid, bool monotone_as_computed = true) {
    ClusterTree checked = tree;
    for (ClusterNode& node : checked.nodes) {
        if (std::isnan(node.height)) return "NaN height";
        if (std::isinf(node.height)) {
            if (overflow == Overflow::forbid || node.height < 0) return "infinite height";
            node.height = std::numeric_limits<double>::max(); // validate() refuses +inf itself
        }
    }
    if (const Validation v = validate(checked, elements.size(), monotone<D> && monotone_as_computed); !v)
        return "validate: " + v.problem;
    return check_summaries<D>(tree, elements);
}

/// Hang guards from the work counters (each provable, so a failure is a bug, never noise):
/// a cluster enters the locally-ordered chain at most once (it leaves it only when merged), so
/// chain_steps <= 2N - 1 and queries = chain_steps + merges; every heap entry comes from one
/// query; a parallel phase over R clusters queries at most 6R times (each query pushes a chain
/// cluster, at most 2R - 1; merges, at most R - 1; parks a chain, at least one new cluster of at
/// most 2R - 1; or finds its part empty, at most once per part), and a phase either merges a
/// quarter of its clusters or halves the part count (3 here), so phases <= 3 log2(N) + 8; a
/// query opens each k-d node at most once (at most 4N nodes) and evaluates d at most once per
/// other live cluster (at most 2N ids).
inline std::string check_work(const std::string& builder, const BuildStats& s, std::size_t n) {
    const std::uint64_t N = n;
    if (s.merges != N - 1) return "merges " + std::to_string(s.merges) + " != N - 1";
    if (builder == "naive") return {};
    if (s.nodes_visited > s.best_match_queries * (4 * N + 4))
        return "k-d nodes visited " + std::to_string(s.nodes_visited) + " exceed 4N+4 per query";
    if (s.distance_evaluations > s.best_match_queries * 2 * N)
        return "distance evaluations " + std::to_string(s.distance_evaluations) + " exceed 2N per query";
    if (builder == "local") {
        if (s.chain_steps > 2 * N) return "chain steps " + std::to_string(s.chain_steps) + " exceed 2N";
        if (s.best_match_queries + s.merge_decided != s.chain_steps + s.merges)
            return "queries + merge-decided answers != chain steps + merges";
    } else if (builder == "heap") {
        if (s.heap_pops > s.best_match_queries) return "more heap pops than queries";
    } else if (s.phases > 3 * std::uint64_t(std::bit_width(N)) + 8) {
        return "parallel phases " + std::to_string(s.phases) + " exceed 3 log2(N) + 8";
    } else if (s.best_match_queries > 6 * N * s.phases) {
        return "parallel queries " + std::to_string(s.best_match_queries) + " exceed 6N per phase";
    }
    return {};
}

/// Runs `build` and times it; an exception becomes the run's problem.
template <class Build>
Run timed_run(const std::string& name, Build&& build, ClusterTree& tree) {
    Run run;
    run.builder = name;
    const auto start = std::chrono::steady_clock::now();
    try {
        tree = build(&run.stats);
    } catch (const std::exception& e) {
        run.problem = std::string("threw: ") + e.what();
    }
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return run;
}

/// build(stats) for Builder over `elements`, its counters written to stats: what timed_run times.
template <class Builder, class D>
auto counted_build(std::span<const typename D::Element> elements) {
    return [elements](BuildStats* stats) {
        typename Builder::Config config;
        config.stats = stats;
        return Builder::template build<D>(elements, {}, config);
    };
}

/// Calls attempt(name, build) for every exact builder that accepts D, build() returning its tree
/// over `elements` with the default settings: naive, heap and, for a reducible D,
/// locally-ordered and parallel (in an arena of `threads` threads).
template <class D, class Attempt>
void for_each_exact_builder(std::span<const typename D::Element> elements, int threads, Attempt&& attempt) {
    attempt("naive", [&] { return NaiveBuilder::build<D>(elements); });
    attempt("heap", [&] { return HeapBuilder::build<D>(elements); });
    if constexpr (ReducibleDissimilarity<D>) {
        attempt("local", [&] { return LocallyOrderedBuilder::build<D>(elements); });
        tbb::task_arena arena(threads);
        attempt("parallel", [&] {
            ClusterTree t;
            arena.execute([&] { t = ParallelLocallyOrderedBuilder::build<D>(elements); });
            return t;
        });
    }
}

/// Runs every builder that accepts D on `elements` (N >= 1): naive (N <= naive_limit), heap,
/// locally-ordered and parallel at 1, 2 and 3 threads, each in its own tbb::task_arena. Checks
/// each tree (check_tree), its equality with the oracle (naive for small N, heap otherwise:
/// same clusters and the same linkage rows, heights included), the work bounds (check_work)
/// and that the parallel trees are bitwise_equal across thread counts. `monotone_as_computed`
/// false says that D is non-decreasing only in exact arithmetic on these elements (the hull
/// volume off small integers): heights are then not checked for order, and only the builders
/// exact for every dissimilarity (naive, heap) run.
template <class D>
CaseResult check_case(std::span<const typename D::Element> elements, bool with_naive = true,
                      Overflow overflow = Overflow::forbid, bool monotone_as_computed = true) {
    const std::size_t n = elements.size();
    CaseResult result;
    ClusterTree oracle;
    bool have_oracle = false;
    auto finish = [&](Run run, const ClusterTree& tree) {
        if (run.problem.empty()) run.problem = check_tree<D>(tree, elements, overflow, monotone_as_computed);
        if (run.problem.empty()) run.problem = check_work(run.builder.substr(0, run.builder.find(':')), run.stats, n);
        if (run.problem.empty()) {
            run.depth = max_depth(tree);
            if (!have_oracle) {
                oracle = tree;
                have_oracle = true;
            } else if (!identical(tree, oracle)) {
                run.problem = "not the greedy tree (clusters differ from " + result.runs.front().builder + ")";
            } else if (to_linkage(tree) != to_linkage(oracle)) {
                run.problem = "same clusters as the greedy tree but different heights or merge order";
            }
        }
        result.runs.push_back(std::move(run));
    };
    ClusterTree tree;
    if (with_naive && n <= naive_limit) {
        Run run = timed_run("naive", counted_build<NaiveBuilder, D>(elements), tree);
        finish(std::move(run), tree);
    }
    {
        Run run = timed_run("heap", counted_build<HeapBuilder, D>(elements), tree);
        finish(std::move(run), tree);
    }
    if constexpr (ReducibleDissimilarity<D>) {
        if (!monotone_as_computed) return result;
        Run run = timed_run("local", counted_build<LocallyOrderedBuilder, D>(elements), tree);
        finish(std::move(run), tree);
        ClusterTree first_parallel;
        for (int threads : {1, 2, 3}) {
            tbb::task_arena arena(threads);
            Run prun = timed_run(
                "parallel:" + std::to_string(threads),
                [&](BuildStats* s) {
                    ParallelLocallyOrderedBuilder::Config c;
                    c.stats = s;
                    c.parts = 3; // three parts even on small inputs and one thread: borders everywhere
                    c.min_part_clusters = 4;
                    ClusterTree t;
                    arena.execute([&] { t = ParallelLocallyOrderedBuilder::build<D>(elements, {}, c); });
                    return t;
                },
                tree);
            if (prun.problem.empty()) {
                if (threads == 1) first_parallel = tree;
                else if (!bitwise_equal(tree, first_parallel))
                    prun.problem = "not bitwise_equal to the 1-thread parallel tree";
            }
            finish(std::move(prun), tree);
        }
    }
    return result;
}

/// Calls f on every coordinate of an element (a box or a point), by reference.
template <class E, class F>
void for_each_coordinate(E& e, F&& f) {
    if constexpr (requires { e.lower; }) {
        for (int k = 0; k < 3; ++k) f(e.lower[k]), f(e.upper[k]);
    } else {
        for (std::size_t k = 0; k < PointTraits<std::remove_const_t<E>>::dimension; ++k)
            f(e[static_cast<decltype(0)>(k)]);
    }
}

/// The elements with every -0.0 made +0.0, or empty when they hold none.
template <class E>
std::vector<E> zeros_made_positive(std::span<const E> elements) {
    std::vector<E> positive(elements.begin(), elements.end());
    bool changed = false;
    for (E& e : positive)
        for_each_coordinate(e, [&](auto& c) {
            if (c == 0 && std::signbit(c)) c = 0, changed = true;
        });
    if (!changed) positive.clear();
    return positive;
}

/// When `elements` hold a -0.0: the heap, locally-ordered and parallel (2 threads) trees are
/// bitwise_equal to those of the same elements with every zero made +0.0 (a tree must not
/// depend on the sign of a zero). Returns the first problem, or empty.
template <class D>
std::string check_zero_signs(std::span<const typename D::Element> elements) {
    const auto positive = zeros_made_positive(elements);
    if (positive.empty()) return {};
    if (!bitwise_equal(HeapBuilder::build<D>(elements), HeapBuilder::build<D>(positive)))
        return "heap: the tree depends on the sign of a zero";
    if constexpr (ReducibleDissimilarity<D>) {
        if (!bitwise_equal(LocallyOrderedBuilder::build<D>(elements), LocallyOrderedBuilder::build<D>(positive)))
            return "local: the tree depends on the sign of a zero";
        tbb::task_arena arena(2);
        ParallelLocallyOrderedBuilder::Config c;
        c.parts = 3;
        c.min_part_clusters = 4;
        ClusterTree mixed, plus;
        arena.execute([&] {
            mixed = ParallelLocallyOrderedBuilder::build<D>(elements, {}, c);
            plus = ParallelLocallyOrderedBuilder::build<D>(positive, {}, c);
        });
        if (!bitwise_equal(mixed, plus)) return "parallel:2: the tree depends on the sign of a zero";
    }
    return {};
}

// ---------------------------------------------------------------------------------------------
// The named cases: geometry as double boxes, converted to each policy's element type.

/// A case generator: n boxes (double) from a seed.
using Generator = std::function<std::vector<DBox>(std::size_t n, std::uint64_t seed)>;

struct NamedCase {
    const char* group;
    const char* name;
    Generator make;
    /// Float-box policies cannot hold this case without overflow (heights would be +inf), so
    /// they run the `float_make` variant instead when it is set.
    Generator float_make = nullptr;
};

inline DBox cube(double x, double y, double z, double size) { return {{x, y, z}, {x + size, y + size, z + size}}; }

/// Uniform value in [lo, hi] spread over decades: 10^(uniform(log10 lo, log10 hi)).
inline double log_uniform(test::Rng& rng, double lo_exp, double hi_exp) {
    return std::pow(10.0, lo_exp + (hi_exp - lo_exp) * rng.uniform());
}

inline std::vector<DBox> random_boxes(std::size_t n, std::uint64_t seed, double offset, double extent, double size) {
    test::Rng rng(seed);
    std::vector<DBox> boxes(n);
    for (DBox& b : boxes)
        for (int k = 0; k < 3; ++k) {
            b.lower[k] = offset + extent * rng.uniform();
            b.upper[k] = b.lower[k] + size * rng.uniform();
        }
    return boxes;
}

/// Cubes of sizes 10^[-30, size_hi] at x = 10^[offset_lo, offset_hi] x uniform(-0.5, 0.5), y
/// and z uniform in [0, 1]: every scale at once.
inline std::vector<DBox> log_uniform_cubes(std::size_t n, std::uint64_t seed, double offset_lo, double offset_hi,
                                           double size_hi) {
    test::Rng rng(seed);
    std::vector<DBox> boxes(n);
    for (DBox& b : boxes)
        b = cube(log_uniform(rng, offset_lo, offset_hi) * (rng.uniform() - 0.5), rng.uniform(), rng.uniform(),
                 log_uniform(rng, -30, size_hi));
    return boxes;
}

/// Boxes on a lattice of pitch `step`: per axis lower = origin + step * integer(corner_lo,
/// corner_hi), upper = lower + step * integer(0, size_hi). Exact ties by construction.
inline std::vector<DBox> lattice_boxes(std::size_t n, std::uint64_t seed, double origin, double step, int corner_lo,
                                       int corner_hi, int size_hi) {
    test::Rng rng(seed);
    std::vector<DBox> boxes(n);
    for (DBox& b : boxes)
        for (int k = 0; k < 3; ++k) {
            b.lower[k] = origin + step * rng.integer(corner_lo, corner_hi);
            b.upper[k] = b.lower[k] + step * rng.integer(0, size_hi);
        }
    return boxes;
}

/// Every named case (bad input is tested separately: it must throw, not build).
inline const std::vector<NamedCase>& named_cases() {
    static const std::vector<NamedCase> cases{
        {"degenerate", "all coincident",
         [](std::size_t n, std::uint64_t) { return std::vector<DBox>(n, cube(1, 2, 3, 1)); }},
        {"degenerate", "all coincident points (zero-size)",
         [](std::size_t n, std::uint64_t) { return std::vector<DBox>(n, cube(-5, 0, 7, 0)); }},
        {"degenerate", "collinear (zero-area boxes)",
         [](std::size_t n, std::uint64_t seed) {
             test::Rng rng(seed);
             std::vector<DBox> boxes(n);
             for (DBox& b : boxes) {
                 const double x = rng.uniform();
                 b = {{x, 0, 0}, {x + 0.01 * rng.uniform(), 0, 0}};
             }
             return boxes;
         }},
        {"degenerate", "coplanar (flat boxes)",
         [](std::size_t n, std::uint64_t seed) {
             auto boxes = random_boxes(n, seed, 0, 1, 0.05);
             for (DBox& b : boxes) b.lower.z = b.upper.z = 0.5;
             return boxes;
         }},
        {"degenerate", "zero-size boxes",
         [](std::size_t n, std::uint64_t seed) { return random_boxes(n, seed, 0, 1, 0); }},
        {"degenerate", "duplicated elements",
         [](std::size_t n, std::uint64_t seed) {
             test::Rng rng(seed);
             auto base = random_boxes(std::max<std::size_t>(1, n / 5), seed, 0, 1, 0.1);
             std::vector<DBox> boxes(n);
             for (DBox& b : boxes) b = base[rng.below(base.size())];
             return boxes;
         }},
        {"degenerate", "two clumps 10^6 apart",
         [](std::size_t n, std::uint64_t seed) {
             auto boxes = random_boxes(n, seed, 0, 1, 0.1);
             for (std::size_t i = 0; i < n; i += 2) {
                 boxes[i].lower.x += 1e6;
                 boxes[i].upper.x += 1e6;
             }
             return boxes;
         }},
        {"degenerate", "one huge element among tiny ones",
         [](std::size_t n, std::uint64_t seed) {
             auto boxes = random_boxes(n, seed, 0, 1, 1e-3);
             boxes[n / 2] = {{-1e6, -1e6, -1e6}, {1e6, 1e6, 1e6}};
             return boxes;
         }},
        {"stiff", "offset 10^6, features 10^-3",
         [](std::size_t n, std::uint64_t seed) { return random_boxes(n, seed, 1e6, 1e-2, 1e-3); }},
        {"stiff", "offset 10^7, features 10^-3",
         [](std::size_t n, std::uint64_t seed) { return random_boxes(n, seed, 1e7, 1e-2, 1e-3); }},
        {"stiff", "sizes 10^-30 to 10^30",
         [](std::size_t n, std::uint64_t seed) { return log_uniform_cubes(n, seed, -30, 30, 30); },
         // float: offsets and sizes up to 10^12, so every union area (<= 6 x 10^24) fits a float
         [](std::size_t n, std::uint64_t seed) { return log_uniform_cubes(n, seed, -12, 12, 12); }},
        {"stiff", "float denormals (multiples of 2^-149)",
         [](std::size_t n, std::uint64_t seed) {
             return lattice_boxes(n, seed, 0.0, std::ldexp(1.0, -149), -20, 20, 3);
         }},
        {"stiff", "double denormals (multiples of 2^-1074)",
         [](std::size_t n, std::uint64_t seed) {
             return lattice_boxes(n, seed, 0.0, std::numeric_limits<double>::denorm_min(), -20, 20, 3);
         }},
        {"stiff", "near-ties (last-bit differences)",
         [](std::size_t n, std::uint64_t seed) {
             // Steps of one float ulp at 1 (exact in double too), so both types see last-bit ties.
             return lattice_boxes(n, seed, 1.0, std::ldexp(1.0, -23), 0, 4, 2);
         }},
        {"ties", "integer grid",
         [](std::size_t n, std::uint64_t seed) { return lattice_boxes(n, seed, 0.0, 1.0, 0, 4, 1); }},
        {"ties", "regular lattice (every distance tied)",
         [](std::size_t n, std::uint64_t) {
             std::vector<DBox> boxes(n);
             const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(double(n))));
             for (std::size_t i = 0; i < n; ++i)
                 boxes[i] = cube(double(i % side), double(i / side % side), double(i / side / side), 0);
             return boxes;
         }},
        {"random", "uniform random boxes",
         [](std::size_t n, std::uint64_t seed) { return random_boxes(n, seed, 0, 1, 0.1); }},
    };
    return cases;
}

/// Converts the case geometry to D's elements: boxes of D's scalar type, or points at the lower
/// corners (so coordinates stay exactly the generated values).
template <class D>
std::vector<typename D::Element> to_elements(const std::vector<DBox>& boxes) {
    using E = typename D::Element;
    std::vector<E> out;
    out.reserve(boxes.size());
    for (const DBox& b : boxes) {
        if constexpr (requires(E e) { e.lower; }) {
            out.push_back({decltype(E::lower)(b.lower), decltype(E::upper)(b.upper)});
        } else {
            E e{};
            for (std::size_t k = 0; k < PointTraits<E>::dimension; ++k)
                e[static_cast<decltype(0)>(k)] = static_cast<typename PointTraits<E>::Scalar>(b.lower[int(k % 3)]);
            out.push_back(e);
        }
    }
    return out;
}

template <class D>
constexpr bool float_boxes = std::is_same_v<typename D::Element, Box>;

/// The elements of `c` for policy D (the float variant where the case has one).
template <class D>
std::vector<typename D::Element> case_elements(const NamedCase& c, std::size_t n, std::uint64_t seed) {
    if (float_boxes<D> && c.float_make) return to_elements<D>(c.float_make(n, seed));
    return to_elements<D>(c.make(n, seed));
}

/// The policies every sweep covers, with a printable name; Hull and Diameter keep the exact
/// point sets, so callers keep their N small.
template <class F>
void for_each_policy(F&& f) {
    f.template operator()<SurfaceArea<float>>("area<float>");
    f.template operator()<SurfaceArea<double>>("area<double>");
    f.template operator()<Volume<float>>("volume<float>");
    f.template operator()<Volume<double>>("volume<double>");
    f.template operator()<Ward<P3>>("ward<double>");
    f.template operator()<Ward<glm::vec3>>("ward<float points>");
    f.template operator()<Centroid<P3>>("centroid");
    f.template operator()<Diameter<P3>>("diameter");
    f.template operator()<ConvexHullVolume<P3>>("hull volume");
}

/// True for the policies that keep whole point sets (O(n) summaries): small N only.
template <class D>
constexpr bool set_summaries = std::is_same_v<D, Diameter<P3>> || std::is_same_v<D, ConvexHullVolume<P3>>;

} // namespace agglo::stability
