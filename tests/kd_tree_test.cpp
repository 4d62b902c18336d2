// The k-d tree's best-match answers against two oracles: a brute-force scan over the same live
// clusters (same D::distance, same strict pair order, so d, partner_min and partner must agree
// exactly) and FLANN's exact single k-d tree (KDTreeSingleIndex, L2<double>) on point keys, on
// static trees built once; and edge cases of tiny trees.

#include "kd_tree_support.hpp"

#include <doctest/doctest.h>

#include <cstdint>
#include <string>
#include <vector>

namespace {

using namespace agglo::test::kd;

// ---------------------------------------------------------------------------------------------
// Static trees: build once, query everything.

template <std::size_t Dim>
void static_points_case(Layout layout, std::size_t n, std::uint64_t seed, Failures& f) {
    using D = agglo::Centroid<Pt<Dim>>;
    agglo::test::Rng rng(seed);
    const auto pts = make_points<Dim>(n, layout, rng);
    std::vector<typename D::Summary> leaves;
    for (const auto& p : pts) leaves.push_back(D::leaf(p));
    const auto keys = shuffled_keys(n, rng);
    // Off-set queries (not in the tree; their id is one the tree never held).
    const auto extra = make_points<Dim>(n / 4 + 1, layout, rng);
    const auto extra_nearest = flann_nearest<Dim>(pts, extra, false, 4);
    for (std::uint32_t leaf : leaf_sizes) {
        const std::string label = "Centroid dim " + std::to_string(Dim) + ", " + name(layout) +
                                  ", n=" + std::to_string(n) + ", seed=" + std::to_string(seed) +
                                  ", leaf_size=" + std::to_string(leaf);
        Clusters<D> c(leaves, keys, n + 1);
        KdTree<D> tree(n + 1, KdTreeConfig{leaf, 0.5});
        tree.build(c.live_entries());
        check_all(tree, c, label, f);
        check_against_flann<Dim>(tree, c, label + " (FLANN)", f, int(leaf));
        for (std::size_t i = 0; i < extra.size(); ++i) {
            const auto q = D::leaf(extra[i]);
            const auto got = tree.best_match(std::uint32_t(n), q);
            const auto want = c.brute_best(std::uint32_t(n), q);
            ++f.checked;
            if (got.d != want.d || got.partner != want.partner || got.partner_min != want.partner_min)
                f.add(label + ": outside query #" + std::to_string(i) + ": got " + show(got) + ", brute force " +
                      show(want));
            if (got.d != extra_nearest[i])
                f.add(label + ": outside query #" + std::to_string(i) + ": tree d=" + show(got.d) +
                      ", FLANN nearest=" + show(extra_nearest[i]));
        }
    }
}

template <class D>
void static_boxes_case(Layout layout, std::size_t n, std::uint64_t seed, const std::string& metric, Failures& f) {
    agglo::test::Rng rng(seed);
    const auto boxes = make_boxes<typename D::Element::coordinate_type>(n, layout, rng);
    const auto keys = shuffled_keys(n, rng);
    for (std::uint32_t leaf : leaf_sizes) {
        const std::string label = metric + ", " + name(layout) + ", n=" + std::to_string(n) +
                                  ", seed=" + std::to_string(seed) + ", leaf_size=" + std::to_string(leaf);
        Clusters<D> c(boxes, keys, n);
        KdTree<D> tree(n, KdTreeConfig{leaf, 0.5});
        tree.build(c.live_entries());
        check_all(tree, c, label, f);
    }
}

} // namespace

TEST_CASE("kd_tree: best match vs brute force and FLANN, random points (dims 2, 3, 5)") {
    Failures f;
    for (std::uint64_t seed : {11u, 12u, 13u}) {
        static_points_case<2>(Layout::uniform, 2500, seed, f);
        static_points_case<3>(Layout::uniform, 2500, seed, f);
        static_points_case<5>(Layout::uniform, 2500, seed, f);
    }
    report(f);
}

TEST_CASE("kd_tree: best match vs brute force and FLANN, integer grids and duplicates (ties)") {
    Failures f;
    for (Layout layout : {Layout::grid, Layout::duplicates}) {
        static_points_case<2>(layout, 2000, 21, f);
        static_points_case<3>(layout, 2000, 22, f);
        static_points_case<5>(layout, 2000, 23, f);
    }
    static_points_case<3>(Layout::duplicates, 40, 24, f); // few distinct points, tiny tree
    report(f);
}

TEST_CASE("kd_tree: glm::dvec3 keys vs FLANN") {
    // The same check on glm points (the type the apps use), against FLANN only.
    using D = agglo::Centroid<glm::dvec3>;
    Failures f;
    for (Layout layout : {Layout::uniform, Layout::grid, Layout::duplicates}) {
        agglo::test::Rng rng(31);
        const auto pts = make_points<3>(3000, layout, rng);
        std::vector<glm::dvec3> g;
        for (const auto& p : pts) g.emplace_back(p[0], p[1], p[2]);
        std::vector<D::Summary> leaves;
        for (const auto& p : g) leaves.push_back(D::leaf(p));
        const auto nearest = flann_nearest<3>(pts, pts, true, 10);
        for (std::uint32_t leaf : leaf_sizes) {
            KdTree<D> tree(g.size(), KdTreeConfig{leaf, 0.5});
            std::vector<KdTree<D>::Entry> entries;
            for (std::uint32_t i = 0; i < g.size(); ++i) entries.push_back({leaves[i], i, i});
            tree.build(entries);
            for (std::uint32_t i = 0; i < g.size(); ++i) {
                const auto got = tree.best_match(i, leaves[i]);
                ++f.checked;
                if (got.d != nearest[i])
                    f.add(std::string(name(layout)) + ", leaf_size=" + std::to_string(leaf) + ", point " +
                          std::to_string(i) + ": tree d=" + show(got.d) + ", FLANN " + show(nearest[i]));
            }
        }
    }
    report(f);
}

TEST_CASE("kd_tree: box metrics vs brute force (SurfaceArea, Volume)") {
    Failures f;
    for (Layout layout : {Layout::uniform, Layout::grid, Layout::duplicates}) {
        static_boxes_case<agglo::SurfaceArea<float>>(layout, 2000, 41, "SurfaceArea<float>", f);
        static_boxes_case<agglo::SurfaceArea<double>>(layout, 1200, 42, "SurfaceArea<double>", f);
        static_boxes_case<agglo::Volume<float>>(layout, 2000, 43, "Volume<float>", f);
        static_boxes_case<agglo::Volume<double>>(layout, 1200, 44, "Volume<double>", f);
    }
    report(f);
}

TEST_CASE("kd_tree: tiny trees and edge cases") {
    using D = agglo::Centroid<Pt<2>>;
    KdTree<D> tree(8, KdTreeConfig{1, 0.5});
    CHECK_FALSE(tree.best_match(0, D::leaf({0, 0})).found()); // never built
    tree.build({});
    CHECK(tree.size() == 0);
    CHECK_FALSE(tree.best_match(0, D::leaf({0, 0})).found());
    tree.insert({D::leaf({1, 1}), 3, 5});
    CHECK(tree.size() == 1);
    CHECK_FALSE(tree.best_match(3, D::leaf({1, 1})).found()); // only itself
    const auto outside = tree.best_match(7, D::leaf({1, 2}));
    CHECK(outside.found());
    CHECK(outside.partner == 3);
    CHECK(outside.partner_min == 5);
    CHECK(outside.d == 1.0);
    // Equidistant partners: the smaller partner_min wins, whatever the ids and insertion order.
    tree.insert({D::leaf({1, 3}), 1, 2});
    tree.insert({D::leaf({1, 3}), 6, 0}); // a duplicate of id 1, smaller tie key
    const auto tie = tree.best_match(7, D::leaf({1, 2}));
    CHECK(tie.d == 1.0);
    CHECK(tie.partner == 6);
    CHECK(tie.partner_min == 0);
    const auto dup = tree.best_match(1, D::leaf({1, 3}));
    CHECK(dup.d == 0.0);
    CHECK(dup.partner == 6);
    tree.remove(6);
    tree.remove(1);
    CHECK(tree.size() == 1);
    CHECK(tree.best_match(7, D::leaf({1, 2})).partner == 3);
    tree.remove(3);
    CHECK(tree.size() == 0);
    CHECK_FALSE(tree.best_match(7, D::leaf({1, 2})).found());
    tree.insert({D::leaf({4, 4}), 2, 2}); // into a tree whose nodes are all empty
    CHECK(tree.best_match(7, D::leaf({0, 0})).partner == 2);
    CHECK_THROWS(KdTree<D>(4, KdTreeConfig{0, 0.5}));
}
