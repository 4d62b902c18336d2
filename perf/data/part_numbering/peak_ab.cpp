// perf/peak_memory.cpp's parallel case without the precompiled builders, so that it compiles
// against any commit's engine/include alone (perf/ab_compile.sh): the peak resident memory of
// one ParallelLocallyOrderedBuilder build of 10^6 random boxes (those of agglo_peak_memory) in
// a 2-thread arena, input included, in bytes per element.
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/core/box.hpp>
#include <agglo/dissimilarity/surface_area.hpp>

#include "../../peak_boxes.hpp"

#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <vector>

int main() {
    const std::size_t n = 1000000;
    const std::vector<agglo::Box> boxes = peak_memory_boxes(n);
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    tbb::task_arena arena(2);
    agglo::ClusterTree tree;
    arena.execute([&] { tree = agglo::ParallelLocallyOrderedBuilder::build<agglo::SurfaceArea<>>(boxes); });
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    std::printf("%zu nodes, peak %.1f B per element\n", tree.nodes.size(),
                double(usage.ru_maxrss) * 1024.0 / double(n));
}
