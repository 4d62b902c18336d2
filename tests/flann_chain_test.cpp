// FlannChainBuilder: the greedy tree when FLANN answers exactly (checks 0, or a budget that sees
// every cluster), a valid and repeatable tree of its own under a small budget, and FlannIndex's
// answers against brute force.

#include "builders.hpp"

#include <agglo/agglomerative/flann_chain.hpp>
#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/spatial/flann_index.hpp>

#include <doctest/doctest.h>
#include <oneapi/tbb/task_arena.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

using namespace agglo;
using agglo::test::SetKind;

namespace {

using P3 = std::array<double, 3>;

template <class D>
ClusterTree flann_chain(std::span<const typename D::Element> elements, std::uint32_t checks,
                        BuildStats* stats = nullptr) {
    FlannChainBuilder::Config config;
    config.checks = checks;
    config.stats = stats;
    return FlannChainBuilder::build<D>(elements, {}, config);
}

/// Same clusters at the same heights: the linkage matrix is canonical (greedy order).
bool same_linkage(const ClusterTree& a, const ClusterTree& b) { return to_linkage(a) == to_linkage(b); }

template <class D>
void check_exact_is_greedy(std::uint64_t seed_base) {
    test::for_each_small_case<D>(40, 300, seed_base, [](std::span<const typename D::Element> elements) {
        const ClusterTree naive = NaiveBuilder::build<D>(elements);
        const ClusterTree exact = flann_chain<D>(elements, 0);
        test::check_greedy_clusters<D>(exact, elements, naive);
        CHECK(same_linkage(exact, naive));
        // A budget of every cluster sees everything too.
        CHECK(same_linkage(flann_chain<D>(elements, static_cast<std::uint32_t>(elements.size())), naive));
    });
}

} // namespace

TEST_CASE("flann chain: checks 0 gives the naive greedy tree, ward, 2, 3 and 7 dimensions") {
    check_exact_is_greedy<Ward<test::Point<2>>>(9100);
    check_exact_is_greedy<Ward<P3>>(9200);
    check_exact_is_greedy<Ward<test::Point<7>>>(9300);
}

TEST_CASE("flann chain: checks 0 gives the heap builder's tree on 6000 points (ties, copies)") {
    for (const SetKind kind : {SetKind::random, SetKind::integer_grid, SetKind::duplicates, SetKind::clumps}) {
        CAPTURE(test::name(kind));
        const auto points = test::make_points<3>(kind, 6000, 9400 + std::uint64_t(kind));
        CHECK(same_linkage(flann_chain<Ward<P3>>(points, 0), HeapBuilder::build<Ward<P3>>(points)));
    }
}

TEST_CASE("flann chain: a small budget gives a valid tree, the same bits every run and in every arena") {
    const auto points = test::make_points<3>(SetKind::clumps, 2000, 9500);
    const ClusterTree greedy = HeapBuilder::build<Ward<P3>>(points);
    for (const std::uint32_t checks : {1u, 4u, 32u}) {
        CAPTURE(checks);
        BuildStats stats;
        const ClusterTree tree = flann_chain<Ward<P3>>(points, checks, &stats);
        CHECK(validate(tree, points.size(), false).problem == "");
        CHECK(stats.merges == points.size() - 1);
        CHECK(stats.best_match_queries >= stats.merges);
        for (const int threads : {1, 2, 3, 4, 8}) {
            tbb::task_arena arena(threads);
            ClusterTree again;
            arena.execute([&] { again = flann_chain<Ward<P3>>(points, checks); });
            CHECK(bitwise_equal(again, tree));
        }
        const double foreign = foreign_cluster_share(tree, greedy);
        CHECK(foreign >= 0.0);
        CHECK(foreign <= 1.0);
    }
    // A budget of one candidate cannot find Ward's best matches among clumps.
    CHECK(foreign_cluster_share(flann_chain<Ward<P3>>(points, 1), greedy) > 0.0);
}

TEST_CASE("flann index: exact best matches equal brute force, with removals and inserts") {
    using D = Ward<P3>;
    const auto points = test::make_points<3>(SetKind::integer_grid, 600, 9600);
    using Entry = FlannIndex<D>::Entry;
    std::vector<Entry> entries;
    for (std::uint32_t i = 0; i < points.size(); ++i) entries.push_back({D::leaf(points[i]), i, i});
    FlannIndex<D> index(entries, 2 * points.size(), {0, 4, 7});
    std::vector<Entry> live = entries;
    auto brute = [&](const Entry& q) {
        Candidate<double> best{};
        for (const Entry& e : live) {
            if (e.id == q.id) continue;
            const Candidate<double> c{D::distance(q.summary, e.summary), e.min_element, e.id};
            if (c.better_than(best)) best = c;
        }
        return best;
    };
    std::uint32_t next = static_cast<std::uint32_t>(points.size());
    for (int round = 0; round < 200; ++round) {
        const Entry& q = live[std::size_t(round * 7919) % live.size()];
        const auto got = index.best_match(q.id, q.summary);
        const auto want = brute(q);
        REQUIRE(got.partner == want.partner);
        CHECK(got.d == want.d);
        // Merge q with its best match, as a builder does.
        const Entry partner = index.entry(got.partner), self = q;
        const Entry joined{D::merge(self.summary, partner.summary), next++,
                           std::min(self.min_element, partner.min_element)};
        index.remove(self.id);
        index.remove(partner.id);
        index.insert(joined);
        std::erase_if(live, [&](const Entry& e) { return e.id == self.id || e.id == partner.id; });
        live.push_back(joined);
        CHECK(index.size() == live.size());
    }
}

TEST_CASE("flann chain: bad settings and inputs are errors that name them") {
    const auto points = test::make_points<3>(SetKind::random, 50, 9700);
    FlannChainBuilder::Config config;
    config.branching = 1;
    CHECK_THROWS_WITH_AS((void)FlannChainBuilder::build<Ward<P3>>(points, {}, config),
                         "FLANN k-means branching 1: at least 2 is needed", InputError);
    auto bad = points;
    bad[17][1] = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS((void)FlannChainBuilder::build<Ward<P3>>(bad), InputError);
    // One element: a one-node tree.
    CHECK(FlannChainBuilder::build<Ward<P3>>(std::span(points).first(1)).nodes.size() == 1);
}
