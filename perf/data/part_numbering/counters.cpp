// The counters of the locally-ordered and heap builders (BuildStats) on the boxes that
// dump_boxes.cpp writes: queries per element, k-d nodes and distances per query, rebuilds.
// Header-only: compiled against any commit with perf/ab_compile.sh's flags.
#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/dissimilarity/surface_area.hpp>

#include "../kd_hot_path/boxes_file.hpp"

#include <cstdio>
#include <vector>
using D = agglo::SurfaceArea<float>;

int main(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::vector<agglo::Box> boxes = read_boxes(argv[i]);
        for (const bool heap : {false, true}) {
            agglo::BuildStats stats;
            agglo::KdBuilderConfig config;
            config.stats = &stats;
            if (heap) (void)agglo::HeapBuilder::build<D>(boxes, {}, config);
            else (void)agglo::LocallyOrderedBuilder::build<D>(boxes, {}, config);
            const double queries = double(stats.best_match_queries);
            std::printf("%-22s %s q/e %.3f nodes/q %.2f dist/q %.2f rebuilds %llu\n", argv[i], heap ? "heap " : "local",
                        queries / double(boxes.size()), double(stats.nodes_visited) / queries,
                        double(stats.distance_evaluations) / queries, static_cast<unsigned long long>(stats.rebuilds));
        }
    }
}
