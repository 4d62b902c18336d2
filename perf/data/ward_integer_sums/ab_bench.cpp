// Ward's exact builders on 2 x 10^5 3-D points, float and integer coordinates, built against one
// commit's engine/include: compiled twice (before and after) and run alternately by ab.sh.
// Prints the best of 3 builds, in seconds, per column.
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/core/random.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

using P = std::array<double, 3>;
using D = agglo::Ward<P>;

template <class Build>
double best_of_3(Build&& build) {
    double best = 1e30;
    for (int r = 0; r < 3; ++r) {
        const auto start = std::chrono::steady_clock::now();
        const agglo::ClusterTree tree = build();
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        if (tree.nodes.empty()) return -1;
    }
    return best;
}

int main() {
    agglo::SplitMix64 rng(5);
    std::vector<P> integers(200000), floats(200000), small(300);
    for (auto& p : integers)
        for (auto& x : p) x = rng.integer(0, 1000);
    for (auto& p : floats)
        for (auto& x : p) x = rng.uniform();
    for (auto& p : small)
        for (auto& x : p) x = rng.integer(0, 3);
    tbb::task_arena two(2);
    const auto local = [](const std::vector<P>& s) {
        return [&] { return agglo::LocallyOrderedBuilder::build<D>(s); };
    };
    const auto parallel = [&](const std::vector<P>& s) {
        return [&] { return two.execute([&] { return agglo::ParallelLocallyOrderedBuilder::build<D>(s); }); };
    };
    std::printf("float_local %.4f integer_local %.4f float_parallel2 %.4f integer_parallel2 %.4f naive300 %.4f\n",
                best_of_3(local(floats)), best_of_3(local(integers)), best_of_3(parallel(floats)),
                best_of_3(parallel(integers)), best_of_3([&] { return agglo::NaiveBuilder::build<D>(small); }));
}
