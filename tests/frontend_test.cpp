// Front end: CSV point reader, scene generators, SAH cost, point clustering in SciPy's format.

#include <agglo/core/error.hpp>
#include <agglo/core/hash.hpp>
#include <agglo/io/csv_points.hpp>
#include <agglo/render/sah_cost.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/scene/generators.hpp>
#include <agglo/scene/scene.hpp>

#include <doctest/doctest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

namespace {

agglo::PointTable read_text(const std::string& text) {
    std::istringstream input(text);
    return agglo::read_csv_points(input, "points.csv");
}

/// The message read_text throws for `text` (fails the test when it does not throw).
std::string csv_error(const std::string& text) {
    try {
        (void)read_text(text);
    } catch (const agglo::InputError& error) {
        return error.what();
    }
    FAIL("no InputError for CSV text: " << text);
    return {};
}

std::string scene_error(const std::string& spec) {
    try {
        (void)agglo::make_scene(spec);
    } catch (const agglo::InputError& error) {
        return error.what();
    }
    FAIL("no InputError for scene spec " << spec);
    return {};
}

/// FNV-1a over the bit patterns of every vertex coordinate: pins a generator's exact output.
std::uint64_t triangle_bits_hash(const agglo::Scene& scene) {
    agglo::Fnv1a64 hash;
    for (const agglo::Triangle& t : scene.triangles)
        for (const glm::vec3& v : {t.a, t.b, t.c}) hash.add(v.x).add(v.y).add(v.z);
    return hash.value();
}

bool same_triangles(const agglo::Scene& x, const agglo::Scene& y) {
    return triangle_bits_hash(x) == triangle_bits_hash(y) && x.triangles.size() == y.triangles.size();
}

agglo::ClusterNode internal(agglo::NodeIndex left, agglo::NodeIndex right, double height) {
    return {left, right, height};
}

agglo::ClusterNode leaf() { return {}; }

} // namespace

TEST_CASE("frontend CSV: plain rows, header, spaces, CRLF, trailing blank lines") {
    const agglo::PointTable plain = read_text("1,2,3\n4,5,6\n");
    CHECK(plain.dimension == 3);
    CHECK(plain.rows() == 2);
    CHECK(plain.values == std::vector<double>{1, 2, 3, 4, 5, 6});

    const agglo::PointTable with_header = read_text("x, y\r\n 0.5 ,-2e3\r\n+7,\t8 \r\n\r\n\n");
    CHECK(with_header.dimension == 2);
    CHECK(with_header.values == std::vector<double>{0.5, -2000, 7, 8});

    const agglo::PointTable no_final_newline = read_text("1.25");
    CHECK(no_final_newline.dimension == 1);
    CHECK(no_final_newline.values == std::vector<double>{1.25});

    // Shortest round-trip text reads back exactly (from_chars, no locale).
    CHECK(read_text("0.1,2.2250738585072014e-308\n").values == std::vector<double>{0.1, 2.2250738585072014e-308});
}

TEST_CASE("frontend CSV: every error names file, line and column") {
    CHECK(csv_error("1,2,3\n4,5,6\n7,abc,9\n") == "points.csv:3:2: 'abc' is not a number");
    CHECK(csv_error("x,y,z\n1,2,3\n1,2\n") == "points.csv:3: expected 3 columns (as in the header), found 2");
    CHECK(csv_error("1,2\n1,2,3\n") == "points.csv:2: expected 2 columns, found 3");
    CHECK(csv_error("1,2\n3,nan\n") == "points.csv:2:2: 'nan' is NaN, coordinates must be finite");
    CHECK(csv_error("1,2\n-inf,2\n") == "points.csv:2:1: '-inf' is infinite, coordinates must be finite");
    CHECK(csv_error("nan,1\n") == "points.csv:1:1: 'nan' is NaN, coordinates must be finite");
    CHECK(csv_error("1,2\n1e999,2\n") == "points.csv:2:1: '1e999' is out of the range of a double");
    CHECK(csv_error("1,,2\n") == "points.csv:1:2: empty field, expected a number");
    CHECK(csv_error("1,2\n3,4,\n") == "points.csv:2: expected 2 columns, found 3");
    CHECK(csv_error("1,2\n1 2,3\n") == "points.csv:2:1: '1 2' is not a number");
    CHECK(csv_error("") == "points.csv: empty file, expected one point per line");
    CHECK(csv_error("\n\n") == "points.csv: no data rows");
    CHECK(csv_error("x,y\n") == "points.csv: no data rows after the header");
    CHECK(csv_error("1,2\n\n3,4\n") == "points.csv:2: blank line inside the data (blank lines may only end the file)");
    // Only line 1 can be a header: text later is an error, the header check does not move.
    CHECK(csv_error("1,2\nx,y\n") == "points.csv:2:1: 'x' is not a number");
    // Hexadecimal is not a decimal number: this line 1 is text, hence a header.
    CHECK(read_text("0x10,1\n2,3\n").values == std::vector<double>{2, 3});

    std::string wide;
    for (int i = 0; i < 65; ++i) wide += (i ? ",1" : "1");
    CHECK(csv_error(wide + "\n") == "points.csv:1: more than 64 columns (at most 64 are supported)");
    std::string widest_allowed;
    for (int i = 0; i < 64; ++i) widest_allowed += (i ? ",1" : "1");
    CHECK(read_text(widest_allowed).dimension == 64);
}

TEST_CASE("frontend CSV: a file that cannot be opened is named") {
    try {
        (void)agglo::read_csv_points(std::filesystem::path("/nonexistent/agglo/points.csv"));
        FAIL("no error for a missing file");
    } catch (const agglo::InputError& error) {
        CHECK(std::string(error.what()) == "/nonexistent/agglo/points.csv: cannot open: No such file or directory");
    }
    try {
        (void)agglo::read_csv_points(std::filesystem::path("/"));
        FAIL("no error for a directory");
    } catch (const agglo::InputError& error) {
        CHECK(std::string(error.what()) == "/: cannot read: is a directory");
    }
}

TEST_CASE("frontend scene: make_scene errors name the bad part") {
    CHECK(scene_error("random:abc") == "scene 'random:abc': N 'abc' is not a positive integer");
    CHECK(scene_error("random:0") == "scene 'random:0': N '0' is not a positive integer");
    CHECK(scene_error("random:-5") == "scene 'random:-5': N '-5' is not a positive integer");
    CHECK(scene_error("random:10:x") == "scene 'random:10:x': SEED 'x' is not an unsigned 64-bit integer");
    CHECK(scene_error("random:10:1:2") == "scene 'random:10:1:2': unexpected extra field '2'");
    CHECK(scene_error("random") == "scene 'random': missing N (expected random:N[:SEED])");
    CHECK(scene_error("grid:") == "scene 'grid:': N '' is not a positive integer");
    CHECK(scene_error("grid:4:4") == "scene 'grid:4:4': unexpected extra field '4' (expected grid:N)");
    CHECK(scene_error("grid:200000000") ==
          "scene 'grid:200000000': N 200000000 exceeds the limit of 100000000 triangles");
    CHECK(scene_error("default:1") == "scene 'default:1': 'default' takes no parameters");
    CHECK(scene_error("") == "scene '': unknown scene '' (expected default, random:N[:SEED] or grid:N)");
    CHECK(scene_error("cornell") == "scene 'cornell': unknown scene 'cornell' (expected default, random:N[:SEED] or grid:N)");
}

TEST_CASE("frontend scene: generators are deterministic and pinned") {
    const agglo::Scene random = agglo::make_scene("random:1000:5");
    CHECK(random.triangles.size() == 1000);
    CHECK(same_triangles(random, agglo::random_triangles(1000, 5)));
    CHECK(!same_triangles(random, agglo::random_triangles(1000, 6)));
    CHECK(same_triangles(agglo::make_scene("random:1000"), agglo::random_triangles(1000, 1)));
    // Bit patterns pinned: a change of generator or float mapping shows up here on any platform.
    CHECK(triangle_bits_hash(random) == 0xd05eeda137e05db7ull);
    CHECK(triangle_bits_hash(agglo::make_scene("grid:1000")) == 0x78b6b691b5331535ull);

    for (const agglo::Triangle& t : random.triangles)
        for (const glm::vec3& v : {t.a, t.b, t.c})
            for (int k = 0; k < 3; ++k) REQUIRE((v[k] >= 0.0f && v[k] <= 1.0f));
    // Edges shrink with the count so a million triangles stay about as sparse as ten thousand.
    const std::vector<agglo::Box> small = agglo::triangle_boxes(agglo::random_triangles(100, 3).triangles);
    const std::vector<agglo::Box> large = agglo::triangle_boxes(agglo::random_triangles(1'000'000, 3).triangles);
    auto widest = [](const std::vector<agglo::Box>& boxes) {
        float w = 0;
        for (const agglo::Box& b : boxes) w = std::max({w, b.upper.x - b.lower.x, b.upper.y - b.lower.y, b.upper.z - b.lower.z});
        return w;
    };
    CHECK(widest(small) <= 0.06f);
    CHECK(widest(large) <= 0.06f * 0.22f);

    const agglo::Scene grid = agglo::make_scene("grid:1000");
    REQUIRE(grid.triangles.size() == 1000);
    for (const agglo::Box& box : agglo::triangle_boxes(grid.triangles)) {
        const glm::vec3 extent = box.upper - box.lower;
        CHECK(extent.x + extent.y + extent.z == 2.0f); // unit legs along two axes
        CHECK(box.lower == glm::floor(box.lower));     // integer coordinates
    }

    const agglo::Scene room = agglo::default_scene();
    CHECK(room.triangles.size() >= 30'000);
    CHECK(room.triangles.size() <= 60'000);
    CHECK(same_triangles(room, agglo::make_scene("default")));
    for (const agglo::Triangle& t : room.triangles) {
        const glm::vec3 normal = glm::cross(t.b - t.a, t.c - t.a);
        REQUIRE(glm::dot(normal, normal) > 0.0f); // no degenerate triangle
    }
}

TEST_CASE("frontend scene: triangle_boxes bounds each triangle") {
    const agglo::Triangle t{{1, 5, -2}, {3, 0, 4}, {2, 2, 2}};
    const std::vector<agglo::Box> boxes = agglo::triangle_boxes(std::span(&t, 1));
    REQUIRE(boxes.size() == 1);
    CHECK(boxes[0] == agglo::Box{{1, 0, -2}, {3, 5, 4}});
}

TEST_CASE("frontend sah_cost: a hand-built tree") {
    // Three unit cubes; node 3 joins 0 and 1 (box 3 x 1 x 1, SA 14), the root adds 2 (box
    // 3 x 1 x 3, SA 30). Cost = (0.5 * (14 + 30) + 3 * 6) / 30 = 4/3.
    const std::vector<agglo::Box> boxes{{{0, 0, 0}, {1, 1, 1}}, {{2, 0, 0}, {3, 1, 1}}, {{0, 0, 2}, {1, 1, 3}}};
    agglo::ClusterTree tree;
    tree.nodes = {leaf(), leaf(), leaf(), internal(0, 1, 14), internal(3, 2, 30)};
    CHECK(agglo::sah_cost(tree, boxes) == doctest::Approx(4.0 / 3.0).epsilon(1e-15));

    // The same clusters with the children swapped cost bit-for-bit the same.
    agglo::ClusterTree swapped;
    swapped.nodes = {leaf(), leaf(), leaf(), internal(1, 0, 14), internal(2, 3, 30)};
    CHECK(agglo::sah_cost(swapped, boxes) == agglo::sah_cost(tree, boxes));

    // Zero root area: every term is zero, reported as 0.
    const std::vector<agglo::Box> points{{{1, 1, 1}, {1, 1, 1}}, {{1, 1, 1}, {1, 1, 1}}};
    agglo::ClusterTree pair;
    pair.nodes = {leaf(), leaf(), internal(0, 1, 0)};
    CHECK(agglo::sah_cost(pair, points) == 0.0);

    CHECK_THROWS_AS((void)agglo::sah_cost(tree, std::span(boxes).first(2)), agglo::InputError);
    CHECK_THROWS_AS((void)agglo::sah_cost(agglo::ClusterTree{}, {}), agglo::InputError);
}

TEST_CASE("frontend sah_cost: a very deep chain, walked without recursion") {
    // A caterpillar tree of 300k elements: depth N - 1, which would overflow a recursive walk.
    const std::size_t n = 300'000;
    std::vector<agglo::Box> boxes(n, agglo::Box{{0, 0, 0}, {1, 1, 1}});
    agglo::ClusterTree tree;
    for (std::size_t i = 0; i < n; ++i) tree.nodes.push_back(leaf());
    tree.nodes.push_back(internal(0, 1, 1));
    for (std::size_t i = 2; i < n; ++i) tree.nodes.push_back(internal(agglo::NodeIndex(n + i - 2), agglo::NodeIndex(i), 1));
    // All boxes equal: (0.5 * (n - 1) * 6 + n * 6) / 6.
    CHECK(agglo::sah_cost(tree, boxes) == doctest::Approx(0.5 * double(n - 1) + double(n)));
}

TEST_CASE("frontend build_boxes: every builder gives the same tree") {
    const std::vector<agglo::Box> boxes = agglo::triangle_boxes(agglo::make_scene("random:400:11").triangles);
    for (const agglo::BoxMetric metric : {agglo::BoxMetric::area, agglo::BoxMetric::volume}) {
        agglo::BuildStats stats;
        const agglo::ClusterTree naive = agglo::build_boxes(agglo::BuilderKind::naive, metric, boxes);
        const agglo::ClusterTree heap = agglo::build_boxes(agglo::BuilderKind::heap, metric, boxes);
        const agglo::ClusterTree local = agglo::build_boxes(agglo::BuilderKind::local, metric, boxes, &stats);
        CHECK(agglo::validate(naive, boxes.size()));
        CHECK(agglo::identical(naive, heap));
        CHECK(agglo::identical(naive, local));
        CHECK(stats.merges == boxes.size() - 1);
        CHECK(stats.best_match_queries > 0);
    }
}

TEST_CASE("frontend names: builder, metric and linkage parse and print back") {
    CHECK(agglo::parse_builder("heap") == agglo::BuilderKind::heap);
    CHECK(agglo::name_of(agglo::parse_builder("local")) == "local");
    CHECK(agglo::parse_box_metric("volume") == agglo::BoxMetric::volume);
    CHECK(agglo::parse_linkage("centroid") == agglo::Linkage::centroid);
    CHECK_THROWS_WITH_AS((void)agglo::parse_builder("fast"), "unknown builder 'fast' (expected naive, heap, local or parallel)",
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::parse_box_metric("sah"), "unknown metric 'sah' (expected area or volume)",
                         agglo::InputError);
    CHECK_THROWS_WITH_AS((void)agglo::parse_linkage("single"), "unknown linkage 'single' (expected ward or centroid)",
                         agglo::InputError);
}

TEST_CASE("frontend cluster_points + scipy_linkage: Ward on 4 points of a line, by hand") {
    // x = 10, 0, 4, 1 (elements 0..3). Ward d = nA nB / (nA + nB) (cA - cB)^2:
    //   {0}+{1} (elements 1, 3): d = 1/2,           height sqrt(2 d) = 1             -> id 4
    //   {4}+{4} (element 2 with cluster 4, centroid 0.5): d = 2/3 * 3.5^2 = 49/6,
    //                                               height sqrt(49/3)                -> id 5
    //   {10}+{0,1,4} (centroid 5/3): d = 3/4 * (25/3)^2 = 625/12, height sqrt(625/6)
    const agglo::PointTable points = read_text("x\n10\n0\n4\n1\n");
    for (const agglo::BuilderKind builder : {agglo::BuilderKind::naive, agglo::BuilderKind::heap, agglo::BuilderKind::local}) {
        const agglo::ClusterTree tree = agglo::cluster_points(builder, agglo::Linkage::ward, points);
        const std::vector<agglo::LinkageRow> z = agglo::scipy_linkage(agglo::Linkage::ward, tree);
        REQUIRE(z.size() == 3);
        CHECK(z[0].id1 == 1);
        CHECK(z[0].id2 == 3);
        CHECK(z[0].height == doctest::Approx(1.0).epsilon(1e-15));
        CHECK(z[0].size == 2);
        CHECK(z[1].id1 == 2);
        CHECK(z[1].id2 == 4);
        CHECK(z[1].height == doctest::Approx(std::sqrt(49.0 / 3.0)).epsilon(1e-15));
        CHECK(z[1].size == 3);
        CHECK(z[2].id1 == 0);
        CHECK(z[2].id2 == 5);
        CHECK(z[2].height == doctest::Approx(std::sqrt(625.0 / 6.0)).epsilon(1e-15));
        CHECK(z[2].size == 4);
    }
}

TEST_CASE("frontend cluster_points + scipy_linkage: centroid heights are centroid distances") {
    // Points (0,0), (0,1), (3,0.5): merge 0+1 at distance 1 (centroid (0, 0.5)), then at 3.
    const agglo::PointTable points = read_text("0,0\n0,1\n3,0.5\n");
    for (const agglo::BuilderKind builder : {agglo::BuilderKind::naive, agglo::BuilderKind::heap}) {
        const std::vector<agglo::LinkageRow> z = agglo::scipy_linkage(
            agglo::Linkage::centroid, agglo::cluster_points(builder, agglo::Linkage::centroid, points));
        REQUIRE(z.size() == 2);
        CHECK((z[0].id1 == 0 && z[0].id2 == 1 && z[0].size == 2));
        CHECK(z[0].height == 1.0);
        CHECK((z[1].id1 == 2 && z[1].id2 == 3 && z[1].size == 3));
        CHECK(z[1].height == 3.0);
    }
}

TEST_CASE("frontend cluster_points: refusals name the problem") {
    const agglo::PointTable points = read_text("0,0\n0,1\n3,0.5\n");
    CHECK_THROWS_WITH_AS((void)agglo::cluster_points(agglo::BuilderKind::local, agglo::Linkage::centroid, points),
                         "centroid linkage is not reducible: use --builder naive or heap", agglo::InputError);
    agglo::PointTable wide;
    wide.dimension = 17;
    wide.values.assign(34, 0.0);
    CHECK_THROWS_WITH_AS((void)agglo::cluster_points(agglo::BuilderKind::heap, agglo::Linkage::ward, wide),
                         "points have 17 coordinates; 1 to 16 are supported", agglo::InputError);
    agglo::PointTable ragged;
    ragged.dimension = 2;
    ragged.values.assign(3, 0.0);
    CHECK_THROWS_AS((void)agglo::cluster_points(agglo::BuilderKind::heap, agglo::Linkage::ward, ragged),
                    agglo::InputError);

    // The largest dimension runs, and the builders agree there too.
    agglo::PointTable sixteen;
    sixteen.dimension = 16;
    for (int i = 0; i < 16 * 40; ++i) sixteen.values.push_back(double((i * 7919) % 101));
    const agglo::ClusterTree heap = agglo::cluster_points(agglo::BuilderKind::heap, agglo::Linkage::ward, sixteen);
    const agglo::ClusterTree naive = agglo::cluster_points(agglo::BuilderKind::naive, agglo::Linkage::ward, sixteen);
    CHECK(agglo::validate(heap, 40, false));
    CHECK(agglo::identical(heap, naive));
}
