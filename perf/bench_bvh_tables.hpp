#pragma once
// agglo_bench_bvh's output: its tables (Markdown, as perf/RESULTS.md holds them) and its JSON lines.

#include "bench_bvh_harness.hpp"

#include <string>
#include <vector>

namespace agglo_bench {

/// Every table, on stdout: build times, SAH costs, the approximate builders, ray casting, the
/// leaf collapse, greedy + pass, greedy + hybrid, Embree with spatial splits, then the checks.
void print_tables(const std::vector<SceneResult>& results, const Options& o);

/// One scene's measurements as one line of JSON.
[[nodiscard]] std::string json_line(const SceneResult& r, const Options& o);

} // namespace agglo_bench
