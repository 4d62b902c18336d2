// The plain-data tree: validation, canonical comparison, hashing and SciPy export.

#include <agglo/core/cluster_tree.hpp>

#include <doctest/doctest.h>

using namespace agglo;

namespace {

/// ((0 1) (2 3)) built with nodes 4 = (0,1), 5 = (2,3), 6 = (4,5).
ClusterTree balanced_four() {
    ClusterTree t;
    for (NodeIndex i = 0; i < 4; ++i) t.nodes.push_back({no_node, no_node, 0.0});
    t.nodes.push_back({0, 1, 1.0});
    t.nodes.push_back({2, 3, 2.0});
    t.nodes.push_back({4, 5, 5.0});
    return t;
}

} // namespace

TEST_CASE("validate accepts a well-formed tree and names each defect") {
    CHECK(validate(balanced_four(), 4));
    auto t = balanced_four();
    t.nodes[1] = {2, 3, 1.0};
    CHECK(validate(t, 4).problem == "node 1: internal node among the leaves (nodes below 4)");
    t = balanced_four();
    t.nodes[5] = {};
    CHECK(validate(t, 4).problem == "node 5: leaf beyond the first 4 nodes");
    t = balanced_four();
    t.nodes[6].right = 4;
    CHECK(validate(t, 4).problem == "node 4 has two parents");
    t = balanced_four();
    t.nodes[4].height = 9.0;
    CHECK(validate(t, 4).problem == "node 6: height below that of child 4");
    CHECK(validate(t, 4, false));
    t = balanced_four();
    t.nodes.pop_back();
    CHECK(validate(t, 4).problem == "expected 7 nodes, found 6");
    t = balanced_four();
    t.nodes[5].height = std::numeric_limits<double>::quiet_NaN();
    CHECK_FALSE(validate(t, 4));
}

TEST_CASE("identical ignores child order and node numbering, and the hash follows") {
    const ClusterTree a = balanced_four();
    ClusterTree b = balanced_four();
    // Swap children and renumber the two inner merges.
    std::swap(b.nodes[4], b.nodes[5]);
    b.nodes[6] = {5, 4, 5.0};
    std::swap(b.nodes[5].left, b.nodes[5].right);
    CHECK(validate(b, 4));
    CHECK(identical(a, b));
    CHECK(tree_hash(a) == tree_hash(b));
    ClusterTree c = balanced_four(); // ((0 2) (1 3)) is a different tree
    c.nodes[4] = {0, 2, 1.0};
    c.nodes[5] = {1, 3, 2.0};
    CHECK_FALSE(identical(a, c));
    CHECK(tree_hash(a) != tree_hash(c));
    CHECK(canonical_form(a) == std::vector<std::int64_t>{-1, -1, 0, 1, -1, 2, 3});
}

TEST_CASE("SciPy linkage: merge order, children first, id1 < id2, sizes") {
    ClusterTree t = balanced_four();
    // Create the higher merge first: export must still list (0,1) at height 1 first.
    std::swap(t.nodes[4], t.nodes[5]);
    t.nodes[6] = {5, 4, 5.0};
    const auto rows = to_linkage(t);
    REQUIRE(rows.size() == 3);
    CHECK(rows[0].id1 == 0);
    CHECK(rows[0].id2 == 1);
    CHECK(rows[0].height == 1.0);
    CHECK(rows[0].size == 2);
    CHECK(rows[1].id1 == 2);
    CHECK(rows[1].id2 == 3);
    CHECK(rows[2].id1 == 4);
    CHECK(rows[2].id2 == 5);
    CHECK(rows[2].size == 4);
    const std::vector<double> scaled{0, 0, 0, 0, 10, 20, 50};
    CHECK(to_linkage(balanced_four(), scaled)[2].height == 50);
    CHECK(max_depth(t) == 2);
}

TEST_CASE("bitwise_equal sees numbering, child order and height bits") {
    const ClusterTree a = balanced_four();
    CHECK(bitwise_equal(a, balanced_four()));
    ClusterTree b = balanced_four();
    std::swap(b.nodes[6].left, b.nodes[6].right);
    CHECK(identical(a, b));
    CHECK_FALSE(bitwise_equal(a, b));
    ClusterTree c = balanced_four();
    c.nodes[0].height = -0.0; // == 0.0, but not the same bits
    CHECK(c == a);
    CHECK_FALSE(bitwise_equal(a, c));
}
