// The exact BVH builders on the boxes of dump_boxes.cpp, built against one commit's
// engine/include: compiled once per commit and run alternately by ab.sh. Prints, per file, the
// best of R builds in seconds for the locally-ordered builder (1 thread) and the parallel
// builder (2 threads), and the hash of each tree, which must not change. Environment: REPS=R
// (default 3); ONLY=local, parallel2 or heap runs one builder (for callgrind); HEAP=1 adds the
// heap builder; LEAF=n and REBUILD=f set the k-d leaf size and rebuild fraction; T=t runs the
// parallel builder in an arena of t threads instead, named parallel<t>.
#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/hash.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <oneapi/tbb/task_arena.h>

#include "boxes_file.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using D = agglo::SurfaceArea<float>;

// The project's hash over the node arrays' bytes: enough to see that two commits give the same
// tree (tree_hash, the canonical one, is in the library, which this program does not link).
static std::uint64_t nodes_hash(const agglo::ClusterTree& tree) {
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(tree.nodes.data());
    return agglo::Fnv1a64().add_bytes({bytes, tree.nodes.size() * sizeof(tree.nodes[0])}).value();
}

template <class Build>
void best_of(const char* name, int reps, Build&& build) {
    // ONLY=NAME runs one builder (for callgrind).
    if (const char* only = std::getenv("ONLY"); only && std::string(only) != name) return;
    double best = 1e30;
    std::uint64_t hash = 0;
    for (int r = 0; r < reps; ++r) {
        const auto start = std::chrono::steady_clock::now();
        const agglo::ClusterTree tree = build();
        best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        hash = nodes_hash(tree);
    }
    std::printf(" %s %.5f %016llx", name, best, static_cast<unsigned long long>(hash));
}

int main(int argc, char** argv) {
    const int reps = std::atoi(std::getenv("REPS") ? std::getenv("REPS") : "3");
    const bool heap = std::getenv("HEAP") != nullptr;
    const int threads = std::getenv("T") ? std::atoi(std::getenv("T")) : 2;
    const std::string parallel_name = "parallel" + std::to_string(threads);
    tbb::task_arena arena(threads);
    for (int i = 1; i < argc; ++i) {
        const std::vector<agglo::Box> boxes = read_boxes(argv[i]);
        const std::span<const agglo::Box> elements(boxes);
        std::printf("%s", argv[i]);
        agglo::KdBuilderConfig config;
        agglo::ParallelLocallyOrderedBuilder::Config parallel_config;
        if (const char* leaf = std::getenv("LEAF")) // the k-d leaf size, for tuning runs
            config.index.leaf_size = parallel_config.index.leaf_size = std::uint32_t(std::atoi(leaf));
        if (const char* fraction = std::getenv("REBUILD")) // the k-d rebuild fraction, for tuning runs
            config.index.rebuild_fraction = parallel_config.index.rebuild_fraction = std::atof(fraction);
        best_of("local", reps, [&] { return agglo::LocallyOrderedBuilder::build<D>(elements, {}, config); });
        best_of(parallel_name.c_str(), reps, [&] {
            return arena.execute(
                [&] { return agglo::ParallelLocallyOrderedBuilder::build<D>(elements, {}, parallel_config); });
        });
        if (heap) best_of("heap", reps, [&] { return agglo::HeapBuilder::build<D>(elements, {}, config); });
        std::printf("\n");
        std::fflush(stdout);
    }
}
