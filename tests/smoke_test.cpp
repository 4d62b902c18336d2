#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <doctest/doctest.h>
#include <random>

TEST_CASE("smoke") {
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<agglo::Box> boxes(300);
    for (auto& b : boxes) { glm::vec3 c(u(rng), u(rng), u(rng)); b = {c, c + glm::vec3(u(rng), u(rng), u(rng)) * 0.05f}; }
    auto naive = agglo::NaiveBuilder::build<agglo::SurfaceArea<>>(boxes);
    auto heap = agglo::HeapBuilder::build<agglo::SurfaceArea<>>(boxes);
    auto local = agglo::LocallyOrderedBuilder::build<agglo::SurfaceArea<>>(boxes);
    CHECK(agglo::validate(naive, boxes.size()));
    CHECK(agglo::identical(naive, heap));
    CHECK(agglo::identical(naive, local));
}
