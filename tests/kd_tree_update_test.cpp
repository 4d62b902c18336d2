// The k-d tree's updates: merges in batches with every live cluster checked against brute force
// after each (and the automatic rebuilds on the way), replace_pair and remove_pair against the
// updates they stand for, number_in_leaf_order, and trees grown by inserts and shrunk by removes;
// after each step, that the incremental refits left each node as a refit from scratch (validate()).

#include "kd_tree_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace agglo::test::kd;

/// A tree built on a tenth of the clusters and grown by inserts to all of them (leaves far over
/// leaf_size, bounds only widened), then shrunk by removals without a rebuild; checked at each
/// stage against brute force.
template <class D>
void grow_and_shrink(const std::vector<typename D::Summary>& all, std::uint32_t leaf, std::uint64_t seed,
                     const std::string& label, Failures& f) {
    agglo::test::Rng rng(seed);
    const auto keys = shuffled_keys(all.size(), rng);
    const std::size_t first = all.size() / 10 + 1;
    Clusters<D> c(std::vector<typename D::Summary>(all.begin(), all.begin() + std::ptrdiff_t(first)),
                  std::vector<std::uint32_t>(keys.begin(), keys.begin() + std::ptrdiff_t(first)), all.size());
    KdTree<D> tree(all.size(), KdTreeConfig{leaf, 0.0});
    tree.build(c.live_entries());
    for (std::size_t i = first; i < all.size(); ++i) {
        tree.insert(c.entry(c.add(all[i], keys[i])));
        if (i == all.size() / 2) check_all(tree, c, label + ", grown to " + std::to_string(i + 1), f);
    }
    check_all(tree, c, label + ", grown to all", f);
    while (c.live.size() > all.size() / 5) {
        const auto pick = [lo = std::size_t(0), hi = std::size_t(c.live.size() - 1)](agglo::test::Rng& r) {
            return uniform_int(r, lo, hi);
        };
        const std::uint32_t id = c.live[pick(rng)];
        tree.remove(id);
        c.kill(id);
    }
    check_all(tree, c, label + ", shrunk to a fifth", f);
}

/// Runs body(layout, leaf_size, rng, tag) for every leaf size and each of `layouts`: one
/// generator per leaf size, seeded base_seed + leaf_size and drawn on across the layouts, and a
/// label naming both.
template <class Body>
void for_each_leaf_and_layout(std::uint64_t base_seed, std::initializer_list<Layout> layouts, Body&& body) {
    for (std::uint32_t leaf : leaf_sizes) {
        agglo::test::Rng rng(base_seed + leaf);
        for (Layout layout : layouts)
            body(layout, leaf, rng, "leaf_size=" + std::to_string(leaf) + ", " + name(layout));
    }
}

/// One of the two copies twin_merges updates: the clusters, their tree and its counters.
template <class D>
struct Twin {
    Clusters<D> clusters;
    KdTree<D> tree;
    agglo::BuildStats stats;
};

/// Runs the same merges on two copies of the clusters, each with its own tree, updated the
/// `first` and the `second` way: each merge joins a random cluster with its brute-force best
/// match (usually in its leaf) or, one time in `any_one_in`, with any other cluster, drawn from
/// a generator seeded with `seed`. After every merge, check(merges, generator, first twin,
/// second twin) may report a difference; it returns false to stop.
template <class D, class Check>
void twin_merges(const std::vector<typename D::Summary>& leaves, KdTreeConfig config, std::uint64_t seed,
                 typename Clusters<D>::Update first, typename Clusters<D>::Update second, std::uint32_t any_one_in,
                 Check&& check) {
    agglo::test::Rng rng(seed);
    const std::size_t n = leaves.size();
    Twin<D> one{Clusters<D>(leaves, shuffled_keys(n, rng), 2 * n - 1), KdTree<D>(2 * n - 1, config), {}};
    Twin<D> two{one.clusters, KdTree<D>(2 * n - 1, config), {}};
    one.tree.build(one.clusters.live_entries());
    two.tree.build(two.clusters.live_entries());
    const Clusters<D>& c = one.clusters;
    for (std::size_t merges = 0; c.live.size() > 1; ++merges) {
        const std::uint32_t a = c.live[uniform_int(rng, std::size_t(0), c.live.size() - 1)];
        std::uint32_t b = c.brute_best(a, c.summary[a]).partner;
        if (rng.below(any_one_in) == 0) {
            do {
                b = c.live[uniform_int(rng, std::size_t(0), c.live.size() - 1)];
            } while (b == a);
        }
        one.clusters.merge(one.tree, a, b, &one.stats, first);
        two.clusters.merge(two.tree, a, b, &two.stats, second);
        if (!check(merges, rng, std::as_const(one), std::as_const(two))) return;
    }
}

/// The same merges with one remove_pair and with two removes: after every merge both trees must
/// list the same entries in the same order and pass validate().
template <class D>
void same_as_two_removes(const std::vector<typename D::Summary>& leaves, KdTreeConfig config, std::uint64_t seed,
                         const std::string& label, Failures& f) {
    twin_merges<D>(leaves, config, seed, Clusters<D>::Update::remove_pair, Clusters<D>::Update::two_removes, 4,
                   [&](std::size_t, agglo::test::Rng&, const Twin<D>& paired, const Twin<D>& single) {
                       std::vector<std::uint32_t> order_paired, order_single;
                       paired.tree.for_each([&](const auto& e) { order_paired.push_back(e.id); });
                       single.tree.for_each([&](const auto& e) { order_single.push_back(e.id); });
                       ++f.checked;
                       if (order_paired != order_single || paired.stats.rebuilds != single.stats.rebuilds) {
                           f.add(label + ": remove_pair and two removes differ at " +
                                 std::to_string(paired.clusters.live.size()) + " live");
                           return false;
                       }
                       return validated(paired.tree, label, f);
                   });
}

/// The same merges with replace_pair (the union in a's leaf) and with remove_pair and insert
/// (the union where its key leads): every 7 merges the first tree must pass validate() and both
/// give every live cluster the same answer, with and without a first guess.
template <class D>
void replace_answers_as_insert(const std::vector<typename D::Summary>& leaves, KdTreeConfig config, std::uint64_t seed,
                               const std::string& label, Failures& f) {
    twin_merges<D>(
        leaves, config, seed, Clusters<D>::Update::replace, Clusters<D>::Update::remove_pair, 3,
        [&](std::size_t merges, agglo::test::Rng& rng, const Twin<D>& replaced, const Twin<D>& inserted) {
            const Clusters<D>& one = replaced.clusters;
            if (merges % 7 != 0 && one.live.size() > 1) return true;
            if (!validated(replaced.tree, label, f)) return false;
            for (std::uint32_t id : one.live) {
                const auto guess = one.entry(one.live[uniform_int(rng, std::size_t(0), one.live.size() - 1)]);
                for (const auto* g : {static_cast<const typename KdTree<D>::Entry*>(nullptr), &guess}) {
                    const auto got = replaced.tree.best_match(id, one.summary[id], nullptr, g);
                    const auto want = inserted.tree.best_match(id, inserted.clusters.summary[id], nullptr, g);
                    ++f.checked;
                    if (got.d != want.d || got.partner != want.partner || got.partner_min != want.partner_min) {
                        f.add(label + ": query id " + std::to_string(id) + " at " + std::to_string(one.live.size()) +
                              " live: replace_pair gives " + show(got) + ", remove_pair and insert " + show(want));
                        return false;
                    }
                }
            }
            return true;
        });
}

} // namespace

TEST_CASE("kd_tree: merges (remove two, insert the union) and automatic rebuilds, points") {
    Failures f;
    for_each_layout_and_leaf(100, [&](Layout layout, std::uint32_t leaf, std::uint64_t seed, agglo::test::Rng& rng,
                                      const std::string& tag) {
        {
            using D = agglo::Centroid<Pt<3>>;
            const auto leaves = leaves_of<D>(make_points<3>(1500, layout, rng));
            const auto stats = merge_run<D>(leaves, seed, KdTreeConfig{leaf, 0.5}, "Centroid dim 3, " + tag, f,
                                            [&](const KdTree<D>& tree, const Clusters<D>& c, const std::string& at) {
                                                check_against_flann<3>(tree, c, at + " (FLANN)", f, 10);
                                            });
            CHECK(stats.rebuilds > 0); // the automatic rebuild was exercised
        }
        {
            using D = agglo::Ward<Pt<2>>;
            merge_run<D>(leaves_of<D>(make_points<2>(1200, layout, rng)), seed, KdTreeConfig{leaf, 0.5},
                         "Ward dim 2, " + tag, f);
        }
        {
            using D = agglo::Ward<Pt<5>>;
            merge_run<D>(leaves_of<D>(make_points<5>(800, layout, rng)), seed, KdTreeConfig{leaf, 0.5},
                         "Ward dim 5, " + tag, f);
        }
    });
    report(f);
}

TEST_CASE("kd_tree: replace_pair gives the answers of remove_pair and insert") {
    Failures f;
    for_each_leaf_and_layout(190, {Layout::uniform, Layout::grid, Layout::duplicates},
                             [&](Layout layout, std::uint32_t leaf, agglo::test::Rng& rng, const std::string& tag) {
                                 replace_answers_as_insert<agglo::SurfaceArea<float>>(
                                     make_boxes<float>(500, layout, rng), {leaf, 0.5}, 13, "SurfaceArea<float>, " + tag,
                                     f);
                                 replace_answers_as_insert<agglo::Ward<Pt<3>>>(
                                     leaves_of<agglo::Ward<Pt<3>>>(make_points<3>(400, layout, rng)), {leaf, 0.8}, 14,
                                     "Ward dim 3, " + tag, f);
                             });
    report(f);
}

/// A tree built over `leaves` (tie keys shuffled) and a twin renumbered by number_in_leaf_order:
/// the twin must name its entries 0..n-1 in for_each order, each in the leaf it had, by old id
/// within a leaf, as the callback reports; pass validate(); give every cluster the original's
/// answer under the renaming; and merge on from there.
template <class D>
void numbered_in_leaf_order(const std::vector<typename D::Summary>& leaves, KdTreeConfig config, agglo::test::Rng& rng,
                            const std::string& label, Failures& f) {
    const Clusters<D> c(leaves, shuffled_keys(leaves.size(), rng), 2 * leaves.size());
    KdTree<D> original(2 * leaves.size(), config), renamed(2 * leaves.size(), config);
    original.build(c.live_entries());
    renamed.build(c.live_entries());
    std::vector<std::uint32_t> old_id; // by new id
    renamed.number_in_leaf_order([&](std::uint32_t id, std::uint32_t old) {
        if (id != old_id.size()) f.add(label + ": new id " + std::to_string(id) + " out of turn");
        old_id.push_back(old);
    });
    std::vector<std::uint32_t> new_id(leaves.size(), ~0u);
    for (std::uint32_t id = 0; id < old_id.size(); ++id)
        if (old_id[id] < new_id.size()) new_id[old_id[id]] = id;
    ++f.checked;
    if (old_id.size() != leaves.size() || std::count(new_id.begin(), new_id.end(), ~0u) != 0) {
        f.add(label + ": the renaming is not a permutation");
        return;
    }
    std::uint32_t position = 0;
    renamed.for_each([&](const auto& e) {
        const std::uint32_t old = old_id[position];
        const bool same_leaf_in_order =
            renamed.leaf_of(position) == original.leaf_of(old) &&
            (position == 0 || renamed.leaf_of(position - 1) != renamed.leaf_of(position) || old_id[position - 1] < old);
        if (e.id != position || e.min_element != c.min_elem[old] || !same_leaf_in_order)
            f.add(label + ": entry " + std::to_string(position) + " is cluster " + std::to_string(e.id) +
                  ", from cluster " + std::to_string(old));
        ++position;
    });
    if (position != leaves.size() || !validated(renamed, label, f)) return;
    for (std::uint32_t id = 0; id < leaves.size(); ++id) {
        const auto want = original.best_match(id, c.summary[id]);
        const auto got = renamed.best_match(new_id[id], c.summary[id]);
        ++f.checked;
        if (got.d != want.d || got.partner != new_id[want.partner] || got.partner_min != want.partner_min)
            f.add(label + ": cluster " + std::to_string(id) + " renamed gives " + show(got) + ", before " + show(want));
    }
    // Merging goes on under the new ids: every answer still that of a brute-force scan.
    Clusters<D> after(std::vector<typename D::Summary>(leaves.size()), std::vector<std::uint32_t>(leaves.size()),
                      2 * leaves.size());
    for (std::uint32_t id = 0; id < leaves.size(); ++id) {
        after.summary[new_id[id]] = c.summary[id];
        after.min_elem[new_id[id]] = c.min_elem[id];
    }
    while (after.live.size() > 1) {
        const std::uint32_t a = after.live[0];
        const auto want = after.brute_best(a, after.summary[a]);
        const auto got = renamed.best_match(a, after.summary[a]);
        ++f.checked;
        if (got.d != want.d || got.partner != want.partner) {
            f.add(label + ": after renaming, cluster " + std::to_string(a) + " gets " + show(got) + ", brute force " +
                  show(want));
            return;
        }
        after.merge(renamed, a, got.partner, nullptr);
    }
    validated(renamed, label, f);
}

TEST_CASE("kd_tree: number_in_leaf_order renames the clusters, the answers stay") {
    Failures f;
    for_each_leaf_and_layout(
        230, {Layout::uniform, Layout::grid, Layout::duplicates},
        [&](Layout layout, std::uint32_t leaf, agglo::test::Rng& rng, const std::string& tag) {
            numbered_in_leaf_order<agglo::SurfaceArea<float>>(make_boxes<float>(300, layout, rng), {leaf, 0.5}, rng,
                                                              "SurfaceArea<float>, " + tag, f);
            numbered_in_leaf_order<agglo::Ward<Pt<3>>>(leaves_of<agglo::Ward<Pt<3>>>(make_points<3>(300, layout, rng)),
                                                       {leaf, 0.8}, rng, "Ward dim 3, " + tag, f);
        });
    report(f);
    // Only a tree that holds exactly the ids 0..size()-1 can be renamed.
    using D = agglo::SurfaceArea<float>;
    KdTree<D> tree(8);
    tree.build({{D::leaf({{0, 0, 0}, {1, 1, 1}}), 0, 0}, {D::leaf({{2, 0, 0}, {3, 1, 1}}), 5, 1}});
    CHECK_THROWS_AS(tree.number_in_leaf_order([](std::uint32_t, std::uint32_t) {}), agglo::InternalError);
}

TEST_CASE("kd_tree: remove_pair leaves the tree that two removes leave") {
    Failures f;
    for_each_leaf_and_layout(
        90, {Layout::uniform, Layout::grid},
        [&](Layout layout, std::uint32_t leaf, agglo::test::Rng& rng, const std::string& tag) {
            same_as_two_removes<agglo::SurfaceArea<float>>(make_boxes<float>(700, layout, rng), {leaf, 0.5}, 11,
                                                           "SurfaceArea<float>, " + tag, f);
            same_as_two_removes<agglo::Ward<Pt<3>>>(leaves_of<agglo::Ward<Pt<3>>>(make_points<3>(500, layout, rng)),
                                                    {leaf, 0.8}, 12, "Ward dim 3, " + tag, f);
        });
    report(f);
}

TEST_CASE("kd_tree: merges with no rebuild and with frequent rebuilds") {
    Failures f;
    using D = agglo::Ward<glm::dvec3>;
    agglo::test::Rng rng(7);
    std::vector<glm::dvec3> pts;
    for (const auto& p : make_points<3>(1200, Layout::grid, rng)) pts.emplace_back(p[0], p[1], p[2]);
    const auto leaves = leaves_of<D>(pts);
    for (std::uint32_t leaf : leaf_sizes) {
        const auto never = merge_run<D>(leaves, 71, KdTreeConfig{leaf, 0.0},
                                        "Ward dvec3, rebuild_fraction=0, leaf_size=" + std::to_string(leaf), f);
        CHECK(never.rebuilds == 0);
        const auto often = merge_run<D>(leaves, 72, KdTreeConfig{leaf, 0.95},
                                        "Ward dvec3, rebuild_fraction=0.95, leaf_size=" + std::to_string(leaf), f);
        CHECK(often.rebuilds > 10);
    }
    report(f);
}

TEST_CASE("kd_tree: merges and rebuilds, box metrics") {
    Failures f;
    for_each_layout_and_leaf(200, [&](Layout layout, std::uint32_t leaf, std::uint64_t seed, agglo::test::Rng& rng,
                                      const std::string& tag) {
        const auto sa = merge_run<agglo::SurfaceArea<float>>(make_boxes<float>(1200, layout, rng), seed,
                                                             KdTreeConfig{leaf, 0.5}, "SurfaceArea<float>, " + tag, f);
        CHECK(sa.rebuilds > 0);
        merge_run<agglo::Volume<float>>(make_boxes<float>(1200, layout, rng), seed, KdTreeConfig{leaf, 0.5},
                                        "Volume<float>, " + tag, f);
        merge_run<agglo::SurfaceArea<double>>(make_boxes<double>(600, layout, rng), seed, KdTreeConfig{leaf, 0.7},
                                              "SurfaceArea<double>, " + tag, f);
        merge_run<agglo::Volume<double>>(make_boxes<double>(600, layout, rng), seed, KdTreeConfig{leaf, 0.7},
                                         "Volume<double>, " + tag, f);
    });
    report(f);
}

TEST_CASE("kd_tree: trees grown by inserts, then shrunk without rebuild") {
    Failures f;
    for_each_layout_and_leaf(600, [&](Layout layout, std::uint32_t leaf, std::uint64_t seed, agglo::test::Rng& rng,
                                      const std::string& tag) {
        grow_and_shrink<agglo::Centroid<Pt<3>>>(leaves_of<agglo::Centroid<Pt<3>>>(make_points<3>(1500, layout, rng)),
                                                leaf, seed, "Centroid dim 3, " + tag, f);
        grow_and_shrink<agglo::Ward<Pt<5>>>(leaves_of<agglo::Ward<Pt<5>>>(make_points<5>(1000, layout, rng)), leaf,
                                            seed, "Ward dim 5, " + tag, f);
        grow_and_shrink<agglo::SurfaceArea<float>>(make_boxes<float>(1500, layout, rng), leaf, seed,
                                                   "SurfaceArea<float>, " + tag, f);
        grow_and_shrink<agglo::Volume<double>>(make_boxes<double>(1000, layout, rng), leaf, seed,
                                               "Volume<double>, " + tag, f);
    });
    report(f);
}
