// ParallelLocallyOrderedBuilder at 1, 2 and 4 threads against the sequential
// LocallyOrderedBuilder, SurfaceArea on random triangles and on the default scene. Thread
// counts are oneTBB task arenas (the builders never start threads). Repetitions are
// interleaved at random so a slow phase of the shared machine hits every variant alike; ratios
// are taken from medians of 9 repetitions in one run (perf/RESULTS.md, perf/parallel_ratios.py):
// this machine is shared, and single runs spread by 5-10%.

#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/core/box.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/frontend/scene.hpp>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <map>
#include <span>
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

/// Parallel phases in an arena of range(1) threads.
void bm_parallel(benchmark::State& state) {
    const auto& boxes = input_boxes(std::size_t(state.range(0)));
    const int threads = int(state.range(1));
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    tbb::task_arena arena(threads);
    agglo::BuildStats stats;
    agglo::ParallelLocallyOrderedBuilder::Config config;
    config.stats = &stats;
    for (auto _ : state) {
        agglo::ClusterTree tree;
        arena.execute([&] { tree = agglo::ParallelLocallyOrderedBuilder::build<agglo::SurfaceArea<>>(boxes, {}, config); });
        benchmark::DoNotOptimize(tree.nodes.data());
    }
    state.counters["threads"] = threads;
    report(state, boxes.size(), stats);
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
            auto build = [](std::span<const agglo::Box> half) { return agglo::LocallyOrderedBuilder::build<agglo::SurfaceArea<>>(half); };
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

} // namespace

BENCHMARK(bm_ceiling)->ArgNames({"N", "threads"})
    ->ArgsProduct({{1000000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(bm_sequential)->ArgName("N")->Arg(0)->Arg(100000)->Arg(1000000)
    ->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(9)->ReportAggregatesOnly(true);
BENCHMARK(bm_parallel)->ArgNames({"N", "threads"})
    ->ArgsProduct({{0, 100000, 1000000}, {1, 2, 4}})
    ->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(9)->ReportAggregatesOnly(true);

BENCHMARK_MAIN();
