// Built against an installed agglo: the heap and locally-ordered builders must give the same,
// valid tree on a few boxes (with ties: repeated sizes on an integer lattice).
#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/dissimilarity/surface_area.hpp>

#include <cstdio>
#include <vector>

int main() {
    std::vector<agglo::Box> boxes;
    for (int i = 0; i < 24; ++i) {
        const glm::vec3 lower(float((i * 7) % 5), float((i * 3) % 4), float(i % 2));
        const glm::vec3 size(1.0f + float(i % 3) * 0.5f, 1.0f, 0.25f);
        boxes.push_back({lower, lower + size});
    }
    const agglo::ClusterTree heap = agglo::HeapBuilder::build<agglo::SurfaceArea<>>(boxes);
    const agglo::ClusterTree local = agglo::LocallyOrderedBuilder::build<agglo::SurfaceArea<>>(boxes);

    int failures = 0;
    for (const auto* tree : {&heap, &local}) {
        const agglo::Validation v = agglo::validate(*tree, boxes.size());
        if (!v) {
            std::fprintf(stderr, "%s tree invalid: %s\n", tree == &heap ? "heap" : "locally-ordered",
                         v.problem.c_str());
            ++failures;
        }
    }
    if (heap.nodes.size() != 2 * boxes.size() - 1) {
        std::fprintf(stderr, "heap tree has %zu nodes, expected %zu\n", heap.nodes.size(), 2 * boxes.size() - 1);
        ++failures;
    }
    if (!agglo::identical(heap, local)) {
        std::fprintf(stderr, "heap and locally-ordered trees differ\n");
        ++failures;
    }
    if (failures == 0)
        std::printf("consumer ok: %zu boxes, root height %g\n", boxes.size(), heap.nodes[heap.root()].height);
    return failures == 0 ? 0 : 1;
}
