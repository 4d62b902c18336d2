#pragma once
// What the parts of agglo_bench_bvh share: its options, its failure and its clock.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/runtime/build.hpp>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

namespace agglo_bench {

using agglo::Box;
using agglo::BuilderKind;
using agglo::ClusterTree;

struct Options {
    std::vector<std::string> scenes;
    int reps = 5;
    int width = 320;
    int height = 240;
    int spp = 4;
    int render_threads = 2;
    bool skip_heap = false;
    std::string json_path;
};

/// A broken check or a bad argument: main prints it and exits with 1.
[[noreturn]] inline void fail(const std::string& message) { throw std::runtime_error(message); }

/// The median of `values`; 0 when there are none.
inline double median(std::vector<double> values) {
    if (values.empty()) return 0;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

inline double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace agglo_bench
