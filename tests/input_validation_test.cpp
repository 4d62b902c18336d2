// Builders reject bad input with a message naming the element and the field.

#include "input_error.hpp"

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/agglomerative/precompiled.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>

using namespace agglo;

namespace {

std::vector<Box> unit_boxes(std::size_t n) {
    std::vector<Box> boxes(n);
    for (std::size_t i = 0; i < n; ++i) boxes[i] = {glm::vec3(float(i)), glm::vec3(float(i) + 1)};
    return boxes;
}

template <class Builder>
std::string error_of(const std::vector<Box>& boxes) {
    return test::input_error([&] { return Builder::template build<SurfaceArea<>>(boxes); });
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

TEST_CASE_TEMPLATE("one element gives a single leaf, two give one merge", Builder, NaiveBuilder, HeapBuilder,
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

TEST_CASE_TEMPLATE("all elements coincident: ties only, every builder terminates with the greedy tree", Builder,
                   HeapBuilder, LocallyOrderedBuilder) {
    const std::vector<Box> same(300, Box{glm::vec3(1), glm::vec3(2)});
    const auto tree = Builder::template build<SurfaceArea<>>(same);
    CHECK(validate(tree, same.size()));
    CHECK(identical(tree, NaiveBuilder::build<SurfaceArea<>>(same)));
}

TEST_CASE_TEMPLATE("float boxes whose extents overflow float keep a finite d, measured in double", Builder,
                   NaiveBuilder, HeapBuilder, LocallyOrderedBuilder) {
    // The x extent 6e38 overflows float: measured in float the area was +inf (and inf * 0 NaN
    // before saturation), which validate() refuses as a height.
    const std::vector<Box> boxes{{{-3e38f, 0, 0}, {3e38f, 0, 0}},
                                 {{0, 0, 0}, {1, 0, 0}},
                                 {{0, 0, 0}, {1, 2, 0}},
                                 {{-3e38f, -3e38f, -3e38f}, {3e38f, 3e38f, 3e38f}}};
    CHECK(SurfaceArea<>::distance(boxes[0], boxes[1]) == 0.0); // flat: 6e38 x 0
    CHECK(SurfaceArea<>::distance(boxes[0], boxes[2]) == 2.0 * (double(3e38f) * 2 * 2));
    CHECK(std::isfinite(SurfaceArea<>::distance(boxes[3], boxes[0])));
    CHECK(std::isfinite(Volume<>::distance(boxes[3], boxes[0])));
    const auto tree = Builder::template build<SurfaceArea<>>(boxes);
    CHECK(tree.nodes.size() == 7);
    CHECK(validate(tree, boxes.size()));
    for (const ClusterNode& node : tree.nodes) CHECK(std::isfinite(node.height));
    CHECK(identical(tree, NaiveBuilder::build<SurfaceArea<>>(boxes)));
    const auto volume_tree = Builder::template build<Volume<>>(boxes);
    CHECK(validate(volume_tree, boxes.size()));
}

TEST_CASE_TEMPLATE("double boxes beyond the metric's coordinate range are rejected naming element and field", Builder,
                   NaiveBuilder, HeapBuilder, LocallyOrderedBuilder) {
    // Beyond 2^508 (area) or 2^340 (volume) a union's d could overflow double; at the limit it
    // cannot, so the limit itself is accepted and every height is finite.
    const double area_limit = std::ldexp(1.0, 508), volume_limit = std::ldexp(1.0, 340);
    std::vector<DBox> boxes{{{0, 0, 0}, {1, 1, 1}},
                            {{-area_limit, -area_limit, -area_limit}, {area_limit, area_limit, area_limit}},
                            {{2, 2, 2}, {3, 3, 3}}};
    const auto tree = Builder::template build<SurfaceArea<double>>(boxes);
    CHECK(validate(tree, boxes.size()));
    CHECK(std::isfinite(tree.nodes[tree.root()].height));
    boxes[1].upper.y = std::nextafter(area_limit, 2 * area_limit);
    const std::string message = test::input_error([&] { return Builder::template build<SurfaceArea<double>>(boxes); });
    CHECK(message.starts_with("element 1: upper.y = 8.37987995621412"));
    CHECK(message.ends_with(" is out of range for the area metric (|coordinate| must be at most 2^508 = "
                            "8.379879956214123e+152, so that every union's area is finite)"));
    boxes = {{{0, 0, 0}, {1, 1, 1}}, {{-volume_limit, 0, 0}, {volume_limit, volume_limit, volume_limit}}};
    const auto volume_tree = Builder::template build<Volume<double>>(boxes);
    CHECK(std::isfinite(volume_tree.nodes[volume_tree.root()].height));
    boxes[0].lower.z = -1e103;
    CHECK(test::input_error([&] {
              return Builder::template build<Volume<double>>(boxes);
          }).starts_with("element 0: lower.z = -1e+103 is out of range for the volume metric"));
    // d evaluated directly on boxes that skipped validate() saturates to +inf, never NaN.
    const DBox wide{{-1e308, 0, 0}, {1e308, 0, 0}};
    CHECK(std::isinf(SurfaceArea<double>::distance(wide, DBox{})));
    CHECK(std::isinf(SurfaceArea<double>::lower_bound(wide, SurfaceArea<double>::bound(DBox{}))));
}
