// Builders reject bad input with a message naming the element and the field.

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <doctest/doctest.h>

#include <limits>

using namespace agglo;

namespace {

std::vector<Box> unit_boxes(std::size_t n) {
    std::vector<Box> boxes(n);
    for (std::size_t i = 0; i < n; ++i) boxes[i] = {glm::vec3(float(i)), glm::vec3(float(i) + 1)};
    return boxes;
}

template <class Builder>
std::string error_of(const std::vector<Box>& boxes) {
    try {
        (void)Builder::template build<SurfaceArea<>>(boxes);
    } catch (const InputError& e) {
        return e.what();
    }
    return "no error";
}

} // namespace

TEST_CASE_TEMPLATE("bad boxes are rejected naming element and field", Builder, NaiveBuilder, HeapBuilder,
                   LocallyOrderedBuilder) {
    constexpr float nan = std::numeric_limits<float>::quiet_NaN();
    constexpr float inf = std::numeric_limits<float>::infinity();
    auto boxes = unit_boxes(8);
    boxes[3].lower.y = nan;
    CHECK(error_of<Builder>(boxes) == "element 3: lower.y is NaN");
    boxes = unit_boxes(8);
    boxes[5].upper.z = inf;
    CHECK(error_of<Builder>(boxes) == "element 5: upper.z is infinite");
    boxes = unit_boxes(8);
    boxes[7].lower.x = -inf;
    CHECK(error_of<Builder>(boxes) == "element 7: lower.x is infinite");
    boxes = unit_boxes(8);
    boxes[2].lower.x = 10;
    CHECK(error_of<Builder>(boxes).starts_with("element 2: inverted box: lower.x = 10"));
    CHECK(error_of<Builder>({}) == "empty input: N = 0, at least one element is needed");
}

TEST_CASE("bad points are rejected naming element and coordinate") {
    std::vector<std::array<double, 3>> points{{0, 0, 0}, {1, 2, std::numeric_limits<double>::quiet_NaN()}};
    using Ward3 = Ward<std::array<double, 3>>;
    CHECK_THROWS_WITH_AS((void)HeapBuilder::build<Ward3>(points), "element 1: coordinate 2 is NaN", InputError);
}

TEST_CASE_TEMPLATE("one element gives a single leaf; two give one merge", Builder, NaiveBuilder, HeapBuilder,
                   LocallyOrderedBuilder) {
    const auto one = Builder::template build<SurfaceArea<>>(unit_boxes(1));
    REQUIRE(one.nodes.size() == 1);
    CHECK(one.nodes[0].is_leaf());
    CHECK(validate(one, 1));
    const auto two = Builder::template build<SurfaceArea<>>(unit_boxes(2));
    REQUIRE(two.nodes.size() == 3);
    CHECK(validate(two, 2));
    CHECK(two.nodes[2].height == doctest::Approx(2.0 * 3 * 4));
}

TEST_CASE_TEMPLATE("all elements coincident: ties only, every builder terminates with the greedy tree",
                   Builder, HeapBuilder, LocallyOrderedBuilder) {
    const std::vector<Box> same(300, Box{glm::vec3(1), glm::vec3(2)});
    const auto tree = Builder::template build<SurfaceArea<>>(same);
    CHECK(validate(tree, same.size()));
    CHECK(identical(tree, NaiveBuilder::build<SurfaceArea<>>(same)));
}

TEST_CASE_TEMPLATE("an overflowing union extent saturates to +inf instead of NaN", Builder, NaiveBuilder,
                   HeapBuilder, LocallyOrderedBuilder) {
    // Found by the k-d tree tests: the x extent overflows float, inf * 0 used to give NaN.
    const std::vector<Box> boxes{{{-3e38f, 0, 0}, {3e38f, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}};
    CHECK(std::isinf(SurfaceArea<>::distance(boxes[0], boxes[1])));
    const auto tree = Builder::template build<SurfaceArea<>>(boxes);
    CHECK(tree.nodes.size() == 5);
    CHECK(identical(tree, NaiveBuilder::build<SurfaceArea<>>(boxes)));
}
