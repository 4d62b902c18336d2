// Peak resident memory of one build per element: `agglo_peak_memory N THREADS [sequential]`
// generates N random boxes (24 bytes each, the input), builds the tree with the parallel
// locally-ordered builder in an arena of THREADS threads (or the sequential builder), and
// prints getrusage's peak RSS of the whole process, input included, in bytes per element.

#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/core/box.hpp>
#include <agglo/dissimilarity/surface_area.hpp>

#include "peak_boxes.hpp"

#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: agglo_peak_memory N THREADS [sequential]\n");
        return 2;
    }
    const std::size_t n = std::stoul(argv[1]);
    const int threads = std::stoi(argv[2]);
    const bool sequential = argc > 3 && std::string(argv[3]) == "sequential";
    const std::vector<agglo::Box> boxes = peak_memory_boxes(n);
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    tbb::task_arena arena(threads);
    agglo::ClusterTree tree;
    arena.execute([&] {
        tree = sequential ? agglo::LocallyOrderedBuilder::build<agglo::SurfaceArea<>>(boxes)
                          : agglo::ParallelLocallyOrderedBuilder::build<agglo::SurfaceArea<>>(boxes);
    });
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const double peak = double(usage.ru_maxrss) * 1024.0;
    std::printf("{\"elements\":%zu,\"threads\":%d,\"builder\":\"%s\",\"nodes\":%zu,\"peak_rss_bytes\":%.0f,\"bytes_per_"
                "element\":%.1f}\n",
                n, threads, sequential ? "sequential" : "parallel", tree.nodes.size(), peak, peak / double(n));
    return 0;
}
