// HeapBuilder vs LocallyOrderedBuilder (Walter et al., RT 2008) with the SurfaceArea metric, on
// random triangles of several sizes and on the default scene. Each build is timed once per
// repetition (Iterations(1)); the repetitions give the median. Inputs are generated once per
// process, outside the timed region. See perf/RESULTS.md for the command lines and results.

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>

#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace {

constexpr std::uint64_t random_seed = 1;

/// Boxes of random_triangles(n, seed 1); n == 0 means the default scene. Cached per process.
const std::vector<agglo::Box>& input_boxes(std::size_t n) {
    static std::map<std::size_t, std::vector<agglo::Box>> cache;
    auto it = cache.find(n);
    if (it == cache.end()) {
        const agglo::Scene scene = n == 0 ? agglo::default_scene() : agglo::random_triangles(n, random_seed);
        it = cache.emplace(n, agglo::triangle_boxes(scene.triangles)).first;
    }
    return it->second;
}

template <class Builder>
void bm_build(benchmark::State& state, std::size_t n_arg) {
    const std::vector<agglo::Box>& boxes = input_boxes(n_arg);
    const std::span<const agglo::Box> elements(boxes);
    agglo::BuildStats stats{};
    typename Builder::Config config{};
    config.stats = &stats; // a few integer increments per query; negligible next to the search
    for (auto _ : state) {
        agglo::ClusterTree tree = Builder::template build<agglo::SurfaceArea<>>(elements, {}, config);
        benchmark::DoNotOptimize(tree.nodes.data());
        benchmark::ClobberMemory();
    }
    const double n = double(elements.size());
    const double builds = double(state.iterations());
    const double queries = double(stats.best_match_queries);
    state.SetItemsProcessed(state.iterations() * std::int64_t(elements.size()));
    state.counters["N"] = n;
    state.counters["queries_per_elem"] = queries / (n * builds);
    state.counters["nodes_per_query"] = double(stats.nodes_visited) / queries;
    state.counters["evals_per_query"] = double(stats.distance_evaluations) / queries;
    state.counters["heap_pops_per_elem"] = double(stats.heap_pops) / (n * builds);
    state.counters["chain_steps_per_elem"] = double(stats.chain_steps) / (n * builds);
    state.counters["merge_decided_per_elem"] = double(stats.merge_decided) / (n * builds);
    state.counters["rebuilds"] = double(stats.rebuilds) / builds;
}

void bm_heap_random(benchmark::State& state) { bm_build<agglo::HeapBuilder>(state, std::size_t(state.range(0))); }
void bm_lo_random(benchmark::State& state) {
    bm_build<agglo::LocallyOrderedBuilder>(state, std::size_t(state.range(0)));
}
void bm_heap_scene(benchmark::State& state) { bm_build<agglo::HeapBuilder>(state, 0); }
void bm_lo_scene(benchmark::State& state) { bm_build<agglo::LocallyOrderedBuilder>(state, 0); }

/// One timed build per repetition; medians (and mean, stddev, cv) over the repetitions.
benchmark::internal::Benchmark* configure(benchmark::internal::Benchmark* b, int repetitions) {
    return b->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(repetitions)->ReportAggregatesOnly(true);
}

// Random triangles: heap at 10^4, 10^5, 3*10^5, 10^6 (10^6 heap takes tens of seconds per build,
// hence 3 repetitions there); locally-ordered at 10^4 ... 10^6 in half-decades, plus two families
// of sizes 4x apart (10^4 * 4^k and 10^6 / 4^k). A median-split k-d tree with leaf_size 16 fills
// its leaves with N / 2^ceil(log2(N / 16)) entries, which swings between 8 and 16 with N; within
// one family that fill is the same, so their growth exponents are free of this aliasing.
BENCHMARK(bm_heap_random)->Apply([](benchmark::internal::Benchmark* b) {
    configure(b->Arg(10000)->Arg(100000)->Arg(300000), 5);
});
BENCHMARK(bm_heap_random)->Apply([](benchmark::internal::Benchmark* b) { configure(b->Arg(1000000), 3); });
BENCHMARK(bm_lo_random)->Apply([](benchmark::internal::Benchmark* b) {
    configure(b->Arg(10000)->Arg(30000)->Arg(100000)->Arg(300000)->Arg(1000000), 5);
    b->Arg(40000)->Arg(160000)->Arg(640000); // 10^4 * 4^k: leaf fill 9.77
    b->Arg(15625)->Arg(62500)->Arg(250000);  // 10^6 / 4^k: leaf fill 15.26
});
// The default scene (tens of thousands of triangles).
BENCHMARK(bm_heap_scene)->Apply([](benchmark::internal::Benchmark* b) { configure(b, 7); });
BENCHMARK(bm_lo_scene)->Apply([](benchmark::internal::Benchmark* b) { configure(b, 7); });

} // namespace

BENCHMARK_MAIN();
