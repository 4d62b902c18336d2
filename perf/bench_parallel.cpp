// ParallelLocallyOrderedBuilder at 1, 2 and 4 threads against the sequential
// LocallyOrderedBuilder, SurfaceArea on random triangles and on the default scene; volume and
// Ward (on the boxes' centres) at 1 and 2 threads on 10^5 of those triangles; Ward on normal
// points in 3 to 8 coordinates, the spatial parts against the chain rounds. Thread
// counts are oneTBB task arenas (the builders never start threads). Repetitions are
// interleaved at random so a slow phase of the shared machine hits every variant alike; ratios
// are taken from medians of 9 repetitions in one run (perf/RESULTS.md, perf/parallel_ratios.py):
// this machine is shared, and single runs spread by 5-10%.

#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/core/box.hpp>
#include <agglo/core/random.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <span>
#include <type_traits>
#include <vector>

namespace {

/// Boxes of random_triangles(n, seed 1); n == 0 means the default scene. Cached per process.
const std::vector<agglo::Box>& input_boxes(std::size_t n) {
    static std::map<std::size_t, std::vector<agglo::Box>> cache;
    auto it = cache.find(n);
    if (it == cache.end()) {
        const agglo::Scene scene = n == 0 ? agglo::default_scene() : agglo::random_triangles(n, 1);
        it = cache.emplace(n, agglo::triangle_boxes(scene.triangles)).first;
    }
    return it->second;
}

void report(benchmark::State& state, std::size_t n, const agglo::BuildStats& stats) {
    state.SetItemsProcessed(state.iterations() * std::int64_t(n));
    state.counters["N"] = double(n);
    state.counters["queries_per_elem"] = double(stats.best_match_queries) / (double(n) * double(state.iterations()));
}

/// Sequential locally-ordered (Walter et al. Sec. 3.3): the 1-thread reference.
void bm_sequential(benchmark::State& state) {
    const auto& boxes = input_boxes(std::size_t(state.range(0)));
    agglo::BuildStats stats;
    agglo::LocallyOrderedBuilder::Config config;
    config.stats = &stats;
    for (auto _ : state) {
        auto tree = agglo::LocallyOrderedBuilder::build<agglo::SurfaceArea<>>(boxes, {}, config);
        benchmark::DoNotOptimize(tree.nodes.data());
    }
    report(state, boxes.size(), stats);
}

using Point3 = std::array<double, 3>;

/// The centres of input_boxes(n), for the point metrics. Cached per process.
const std::vector<Point3>& input_centres(std::size_t n) {
    static std::map<std::size_t, std::vector<Point3>> cache;
    auto it = cache.find(n);
    if (it == cache.end()) {
        const auto& boxes = input_boxes(n);
        std::vector<Point3> centres(boxes.size());
        for (std::size_t i = 0; i < boxes.size(); ++i)
            for (int k = 0; k < 3; ++k) centres[i][k] = 0.5 * (double(boxes[i].lower[k]) + double(boxes[i].upper[k]));
        it = cache.emplace(n, std::move(centres)).first;
    }
    return it->second;
}

/// ParallelLocallyOrderedBuilder with dissimilarity D and `config` over `elements`, in an arena
/// of range(1) threads: what every parallel case times.
template <class D>
void time_parallel(benchmark::State& state, std::span<const typename D::Element> elements,
                   agglo::ParallelLocallyOrderedBuilder::Config config) {
    const int threads = int(state.range(1));
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    tbb::task_arena arena(threads);
    agglo::BuildStats stats;
    config.stats = &stats;
    for (auto _ : state) {
        agglo::ClusterTree tree;
        arena.execute([&] { tree = agglo::ParallelLocallyOrderedBuilder::build<D>(elements, {}, config); });
        benchmark::DoNotOptimize(tree.nodes.data());
    }
    state.counters["threads"] = threads;
    state.counters["rounds"] = double(stats.rounds) / double(state.iterations());
    report(state, elements.size(), stats);
}

/// Parallel phases with dissimilarity D in an arena of range(1) threads: surface area for the
/// main ratios, volume and Ward for how the speed-up depends on the metric (a best match across
/// a part border parks the chain).
template <class D>
void bm_parallel(benchmark::State& state) {
    const std::size_t n = std::size_t(state.range(0));
    std::span<const typename D::Element> elements;
    if constexpr (std::is_same_v<typename D::Element, agglo::Box>) elements = input_boxes(n);
    else elements = input_centres(n);
    time_parallel<D>(state, elements, {});
}

/// n standard normal points in Dim coordinates (Box-Muller over SplitMix64, seed 1). Cached.
template <std::size_t Dim>
const std::vector<std::array<double, Dim>>& normal_points(std::size_t n) {
    static std::map<std::size_t, std::vector<std::array<double, Dim>>> cache;
    auto it = cache.find(n);
    if (it == cache.end()) {
        agglo::SplitMix64 random(1);
        std::vector<std::array<double, Dim>> points(n);
        for (auto& point : points)
            for (double& c : point) {
                const double u = 1.0 - random.uniform(), v = random.uniform();
                c = std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
            }
        it = cache.emplace(n, std::move(points)).first;
    }
    return it->second;
}

/// Ward on normal points in Dim coordinates, range(1) threads: the parallel builder's spatial
/// parts (range(2) = 0) against its chain rounds (1), whichever its sample would choose:
/// where best matches cross every cut, which of the two pays. One thread runs one chain.
template <std::size_t Dim>
void bm_normal_ward(benchmark::State& state) {
    agglo::ParallelLocallyOrderedBuilder::Config config;
    config.rounds_from_evaluations = state.range(2) == 0 ? std::numeric_limits<double>::infinity() : 0.0;
    config.rounds_from_crossing = 0;
    time_parallel<agglo::Ward<std::array<double, Dim>>>(state, normal_points<Dim>(std::size_t(state.range(0))), config);
}

/// The machine's own ceiling for this workload: the sequential builder on the two halves of the
/// input, one after the other (range(1) = 1) or at once in a 2-thread arena. Nothing is shared
/// between the halves, so 2T/1T here is what two threads of this machine give on the same
/// memory traffic at that moment; the parallel builder's 2T/1T is read against it.
void bm_ceiling(benchmark::State& state) {
    const auto& boxes = input_boxes(std::size_t(state.range(0)));
    const int threads = int(state.range(1));
    const std::span<const agglo::Box> all(boxes);
    const auto first = all.first(all.size() / 2), second = all.subspan(all.size() / 2);
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    tbb::task_arena arena(threads);
    for (auto _ : state) {
        agglo::ClusterTree a, b;
        arena.execute([&] {
            auto build = [](std::span<const agglo::Box> half) {
                return agglo::LocallyOrderedBuilder::build<agglo::SurfaceArea<>>(half);
            };
            if (threads == 1) {
                a = build(first);
                b = build(second);
            } else {
                tbb::parallel_invoke([&] { a = build(first); }, [&] { b = build(second); });
            }
        });
        benchmark::DoNotOptimize(a.nodes.data());
        benchmark::DoNotOptimize(b.nodes.data());
    }
    state.counters["threads"] = threads;
}

/// Every case: one build per repetition, nine repetitions, their aggregates only (the
/// median is what perf/ reads).
void nine_builds(benchmark::internal::Benchmark* b) {
    b->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(9)->ReportAggregatesOnly(true);
}

} // namespace

BENCHMARK(bm_ceiling)->ArgNames({"N", "threads"})->ArgsProduct({{1000000}, {1, 2}})->Apply(nine_builds);
BENCHMARK(bm_sequential)->ArgName("N")->Arg(0)->Arg(100000)->Arg(1000000)->Apply(nine_builds);
BENCHMARK(bm_parallel<agglo::SurfaceArea<>>)
    ->Name("bm_parallel")
    ->ArgNames({"N", "threads"})
    ->ArgsProduct({{0, 100000, 1000000}, {1, 2, 4}})
    ->Apply(nine_builds);
BENCHMARK(bm_parallel<agglo::Volume<>>)
    ->Name("bm_metric_volume")
    ->ArgNames({"N", "threads"})
    ->ArgsProduct({{100000}, {1, 2}})
    ->Apply(nine_builds);
BENCHMARK(bm_parallel<agglo::Ward<Point3>>)
    ->Name("bm_metric_ward")
    ->ArgNames({"N", "threads"})
    ->ArgsProduct({{100000}, {1, 2}})
    ->Apply(nine_builds);
/// One chain at 1 thread, the parts and the rounds at 2, on 40,000 points.
void normal_ward_args(benchmark::internal::Benchmark* b) {
    b->ArgNames({"N", "threads", "rounds"})->Args({40000, 1, 0})->Args({40000, 2, 0})->Args({40000, 2, 1});
    nine_builds(b);
}
BENCHMARK(bm_normal_ward<3>)->Name("bm_normal_ward_d3")->Apply(normal_ward_args);
BENCHMARK(bm_normal_ward<4>)->Name("bm_normal_ward_d4")->Apply(normal_ward_args);
BENCHMARK(bm_normal_ward<5>)->Name("bm_normal_ward_d5")->Apply(normal_ward_args);
BENCHMARK(bm_normal_ward<6>)->Name("bm_normal_ward_d6")->Apply(normal_ward_args);
BENCHMARK(bm_normal_ward<8>)->Name("bm_normal_ward_d8")->Apply(normal_ward_args);

BENCHMARK_MAIN();
