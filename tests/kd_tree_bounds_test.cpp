// The k-d tree's bounds: exhaustive checks that every policy's lower_bound(q, node) is <= the
// computed distance(q, x) for every member x of a node, on stiff inputs, and those inputs through
// whole trees; and that the frozen Bounds answer exactly for the entries they were taken with.

#include "kd_tree_support.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace {

using namespace agglo::test::kd;

// ---------------------------------------------------------------------------------------------
// Lower bounds: lower_bound(q, fold of bound/join over a subset) <= distance(q, x) for every x.

/// Folds D::bound / D::join over `members` in a random tree shape (as refits and rebuilds do).
template <class D>
typename D::NodeBound fold_bound(const std::vector<typename D::Summary>& members, agglo::test::Rng& rng) {
    std::vector<typename D::NodeBound> parts;
    for (const auto& s : members) parts.push_back(D::bound(s));
    while (parts.size() > 1) {
        const auto pick = [lo = std::size_t(0), hi = std::size_t(parts.size() - 1)](agglo::test::Rng& r) {
            return uniform_int(r, lo, hi);
        };
        const std::size_t i = pick(rng);
        std::size_t j = pick(rng);
        while (j == i) j = pick(rng);
        parts[std::min(i, j)] = D::join(parts[i], parts[j]);
        parts.erase(parts.begin() + std::ptrdiff_t(std::max(i, j)));
    }
    return parts[0];
}

/// Adds unions of random pairs (and unions of unions) to a pool of leaves: merged summaries
/// (counts > 1, rounded centroids, union boxes) are what the tree holds mid-build.
template <class D>
std::vector<typename D::Summary> with_merges(std::vector<typename D::Summary> pool, std::size_t extra,
                                             agglo::test::Rng& rng) {
    for (std::size_t k = 0; k < extra; ++k) {
        const auto pick = [lo = std::size_t(0), hi = std::size_t(pool.size() - 1)](agglo::test::Rng& r) {
            return uniform_int(r, lo, hi);
        };
        const auto a = pick(rng), b = pick(rng);
        pool.push_back(D::merge(pool[a], pool[b]));
    }
    return pool;
}

/// Exhaustive over queries: for `subsets` random subsets of `pool` and every q in the pool,
/// lower_bound(q, node) <= distance(q, x) for each member x; also distance is exactly symmetric.
template <class D>
void check_lower_bounds(const std::vector<typename D::Summary>& pool, std::size_t subsets, std::uint64_t seed,
                        const std::string& label, Failures& f) {
    agglo::test::Rng rng(seed);
    const auto size_of = [lo = std::size_t(1), hi = std::size_t(std::min<std::size_t>(pool.size(), 9))](
                             agglo::test::Rng& r) { return uniform_int(r, lo, hi); };
    const auto pick = [lo = std::size_t(0), hi = std::size_t(pool.size() - 1)](agglo::test::Rng& r) {
        return uniform_int(r, lo, hi);
    };
    for (std::size_t t = 0; t < subsets; ++t) {
        std::vector<typename D::Summary> members;
        std::vector<std::size_t> member_index;
        const std::size_t m = size_of(rng);
        for (std::size_t k = 0; k < m; ++k) {
            member_index.push_back(pick(rng));
            members.push_back(pool[member_index.back()]);
        }
        const auto nb = fold_bound<D>(members, rng);
        for (std::size_t qi = 0; qi < pool.size(); ++qi) {
            const auto& q = pool[qi];
            const auto lb = D::lower_bound(q, nb);
            for (std::size_t k = 0; k < m; ++k) {
                const auto d = D::distance(q, members[k]);
                const auto d_rev = D::distance(members[k], q);
                ++f.checked;
                if (!(lb <= d))
                    f.add(label + ", seed=" + std::to_string(seed) + ", subset " + std::to_string(t) + ": query pool[" +
                          std::to_string(qi) + "], member pool[" + std::to_string(member_index[k]) +
                          "]: lower_bound=" + show(lb) + " > distance=" + show(d));
                if (!(d == d_rev))
                    f.add(label + ", seed=" + std::to_string(seed) + ": distance not symmetric for pool[" +
                          std::to_string(qi) + "], pool[" + std::to_string(member_index[k]) + "]: " + show(d) + " vs " +
                          show(d_rev));
            }
        }
    }
}

/// Stiff point sets: large offsets with tiny features, tiny and huge magnitudes, last-bit
/// neighbours (std::nextafter), each as leaves plus merged clusters.
template <std::size_t Dim>
std::vector<std::pair<std::string, std::vector<Pt<Dim>>>> stiff_points(agglo::test::Rng& rng) {
    const auto u = [](agglo::test::Rng& r) { return r.uniform(); };
    const auto small = [lo = int(0), hi = int(3)](agglo::test::Rng& r) { return uniform_int(r, lo, hi); };
    std::vector<std::pair<std::string, std::vector<Pt<Dim>>>> sets;
    const std::size_t n = 40;
    {
        Pt<Dim> base;
        for (auto& x : base) x = 1e6 + u(rng) * 9e6;
        std::vector<Pt<Dim>> s(n);
        for (auto& p : s)
            for (std::size_t k = 0; k < Dim; ++k) p[k] = base[k] + small(rng) * 1e-3;
        sets.emplace_back("offset 1e6..1e7, 1e-3 features", s);
    }
    for (double scale : {1e-30, 1e30}) {
        std::vector<Pt<Dim>> s(n);
        for (auto& p : s)
            for (auto& x : p) x = (u(rng) - 0.5) * scale;
        sets.emplace_back("magnitude " + show(scale), s);
    }
    for (double base : {1.0, 1e7, -3.5e-3, 1e30, 0.0}) {
        std::vector<Pt<Dim>> s(n);
        for (auto& p : s)
            for (auto& x : p) {
                x = base;
                const int steps = small(rng) - 1; // -1..2 ulps
                for (int i = 0; i < steps; ++i) x = std::nextafter(x, HUGE_VAL);
                if (steps < 0) x = std::nextafter(x, -HUGE_VAL);
            }
        sets.emplace_back("last-bit neighbours of " + show(base), s);
    }
    return sets;
}

template <class T>
std::vector<std::pair<std::string, std::vector<agglo::BasicBox<T>>>> stiff_boxes(agglo::test::Rng& rng) {
    using V = glm::vec<3, T>;
    const auto u = [](agglo::test::Rng& r) { return r.uniform(); };
    const auto small = [lo = int(0), hi = int(3)](agglo::test::Rng& r) { return uniform_int(r, lo, hi); };
    std::vector<std::pair<std::string, std::vector<agglo::BasicBox<T>>>> sets;
    const std::size_t n = 40;
    auto box = [](V a, V b) { return agglo::BasicBox<T>{glm::min(a, b), glm::max(a, b)}; };
    {
        const V base(T(1e6 + u(rng) * 9e6), T(1e6 + u(rng) * 9e6), T(1e6 + u(rng) * 9e6));
        std::vector<agglo::BasicBox<T>> s;
        for (std::size_t i = 0; i < n; ++i) {
            const V lo = base + V(T(small(rng) * 1e-3), T(small(rng) * 1e-3), T(small(rng) * 1e-3));
            s.push_back(box(lo, lo + V(T(small(rng) * 1e-3), T(small(rng) * 1e-3), T(small(rng) * 1e-3))));
        }
        sets.emplace_back("offset 1e6..1e7, 1e-3 features", s);
    }
    // Huge sizes only where the measure stays finite: 1e30 for double, 1e12 for float.
    const double huge = std::is_same_v<T, double> ? 1e30 : 1e12;
    for (double scale : {1e-30, huge}) {
        for (double centre : {0.0, 1.0}) {
            std::vector<agglo::BasicBox<T>> s;
            for (std::size_t i = 0; i < n; ++i) {
                const V c(T(centre + (u(rng) - 0.5) * scale), T(centre + (u(rng) - 0.5) * scale),
                          T(centre + (u(rng) - 0.5) * scale));
                s.push_back(box(c, c + V(T(u(rng) * scale), T(u(rng) * scale), T(u(rng) * scale))));
            }
            sets.emplace_back("sizes " + show(scale) + " around " + show(centre), s);
        }
    }
    for (double base : {1.0, 1e7, -3.5e-3, 0.0}) {
        std::vector<agglo::BasicBox<T>> s;
        for (std::size_t i = 0; i < n; ++i) {
            V lo, hi;
            for (int k = 0; k < 3; ++k) {
                T x = T(base);
                const int steps = small(rng) - 1;
                for (int j = 0; j < steps; ++j) x = std::nextafter(x, std::numeric_limits<T>::infinity());
                if (steps < 0) x = std::nextafter(x, -std::numeric_limits<T>::infinity());
                lo[k] = x;
                T y = x;
                for (int j = small(rng); j > 0; --j) y = std::nextafter(y, std::numeric_limits<T>::infinity());
                hi[k] = y;
            }
            s.push_back({lo, hi});
        }
        sets.emplace_back("last-bit boxes at " + show(base), s);
    }
    return sets;
}

template <class D, class T>
void box_lower_bound_case(const std::string& metric, std::uint64_t seed, Failures& f) {
    agglo::test::Rng rng(seed);
    auto sets = stiff_boxes<T>(rng);
    sets.emplace_back("uniform", make_boxes<T>(24, Layout::uniform, rng));
    sets.emplace_back("integer grid", make_boxes<T>(24, Layout::grid, rng));
    for (const auto& [what, boxes] : sets) {
        const auto pool = with_merges<D>(boxes, 12, rng);
        check_lower_bounds<D>(pool, 3000, seed, metric + ", " + what, f);
    }
}

template <template <class> class Policy, std::size_t Dim>
void point_lower_bound_case(const std::string& metric, std::uint64_t seed, Failures& f) {
    using D = Policy<Pt<Dim>>;
    agglo::test::Rng rng(seed);
    auto sets = stiff_points<Dim>(rng);
    sets.emplace_back("uniform", make_points<Dim>(24, Layout::uniform, rng));
    sets.emplace_back("integer grid", make_points<Dim>(24, Layout::grid, rng));
    for (const auto& [what, pts] : sets) {
        const auto pool = with_merges<D>(leaves_of<D>(pts), 16, rng);
        check_lower_bounds<D>(pool, 3000, seed, metric + " dim " + std::to_string(Dim) + ", " + what, f);
    }
}

/// Bounds taken from `tree` must say "could beat" exactly when one of the entries it held then
/// beats the candidate: a brute-force scan of those entries, even after the tree has merged
/// most of them away.
template <class D>
void check_frozen_bounds(const std::vector<typename D::Summary>& leaves, std::uint32_t leaf_size, std::uint64_t seed,
                         const std::string& what, Failures& f) {
    std::vector<std::uint32_t> keys(leaves.size());
    std::iota(keys.begin(), keys.end(), 0u);
    Clusters<D> clusters(leaves, keys, 2 * leaves.size());
    KdTree<D> tree(2 * leaves.size(), KdTreeConfig{leaf_size, 0.5});
    tree.build(clusters.live_entries());
    const typename KdTree<D>::Bounds frozen = tree.bounds();
    std::vector<typename KdTree<D>::Entry> held;
    tree.for_each([&](const auto& e) { held.push_back(e); });
    agglo::test::Rng rng(seed);
    // Merge away most clusters, so the live tree and the frozen one differ.
    while (clusters.live.size() > leaves.size() / 4 + 1) {
        const std::uint32_t a = clusters.live[rng.next() % clusters.live.size()];
        const auto best = tree.best_match(a, clusters.summary[a]);
        clusters.merge(tree, a, best.partner, nullptr);
    }
    for (int q = 0; q < 300; ++q) {
        const std::uint32_t query = clusters.live[rng.next() % clusters.live.size()];
        const auto& summary = clusters.summary[query];
        // A threshold taken from a real pair, so that ties in d and in the index are tried.
        const auto& other = held[rng.next() % held.size()];
        const std::uint32_t min_element =
            rng.next() % 3 == 0 ? other.min_element : std::uint32_t(rng.next() % (leaves.size() + 1));
        const Candidate<typename D::Scalar> best{D::distance(summary, other.summary), min_element};
        bool brute = false;
        for (const auto& e : held)
            brute = brute ||
                    Candidate<typename D::Scalar>{D::distance(summary, e.summary), e.min_element}.better_than(best);
        const bool answer = frozen.may_hold_better(summary, best, [&](std::uint32_t k) {
            return Candidate<typename D::Scalar>{D::distance(summary, held[k].summary), held[k].min_element}
                .better_than(best);
        });
        ++f.checked;
        if (answer != brute)
            f.add(what + ": query " + std::to_string(query) + " may_hold_better " + std::to_string(answer));
    }
}

} // namespace

TEST_CASE("kd_tree: lower_bound <= distance for every member, point policies, stiff inputs") {
    Failures f;
    point_lower_bound_case<agglo::Centroid, 2>("Centroid", 301, f);
    point_lower_bound_case<agglo::Centroid, 3>("Centroid", 302, f);
    point_lower_bound_case<agglo::Centroid, 5>("Centroid", 303, f);
    point_lower_bound_case<agglo::Ward, 2>("Ward", 304, f);
    point_lower_bound_case<agglo::Ward, 3>("Ward", 305, f);
    point_lower_bound_case<agglo::Ward, 5>("Ward", 306, f);
    report(f);
}

TEST_CASE("kd_tree: lower_bound <= distance for every member, box policies, stiff inputs") {
    Failures f;
    box_lower_bound_case<agglo::SurfaceArea<float>, float>("SurfaceArea<float>", 401, f);
    box_lower_bound_case<agglo::SurfaceArea<double>, double>("SurfaceArea<double>", 402, f);
    box_lower_bound_case<agglo::Volume<float>, float>("Volume<float>", 403, f);
    box_lower_bound_case<agglo::Volume<double>, double>("Volume<double>", 404, f);
    report(f);
}

TEST_CASE("kd_tree: best match on stiff inputs vs brute force, with merges") {
    // The stiff sets of the lower-bound checks, now through whole trees (small leaves: every
    // bound is used), merged down to one cluster.
    Failures f;
    agglo::test::Rng rng(501);
    for (const auto& [what, pts] : stiff_points<3>(rng))
        for (std::uint32_t leaf : {1u, 2u}) {
            merge_run<agglo::Ward<Pt<3>>>(leaves_of<agglo::Ward<Pt<3>>>(pts), 502, KdTreeConfig{leaf, 0.5},
                                          "Ward dim 3, " + what, f);
            merge_run<agglo::Centroid<Pt<3>>>(leaves_of<agglo::Centroid<Pt<3>>>(pts), 503, KdTreeConfig{leaf, 0.5},
                                              "Centroid dim 3, " + what, f);
        }
    for (const auto& [what, boxes] : stiff_boxes<float>(rng))
        for (std::uint32_t leaf : {1u, 2u}) {
            merge_run<agglo::SurfaceArea<float>>(boxes, 504, KdTreeConfig{leaf, 0.5}, "SurfaceArea<float>, " + what, f);
            merge_run<agglo::Volume<float>>(boxes, 505, KdTreeConfig{leaf, 0.5}, "Volume<float>, " + what, f);
        }
    for (const auto& [what, boxes] : stiff_boxes<double>(rng))
        for (std::uint32_t leaf : {1u, 2u}) {
            merge_run<agglo::SurfaceArea<double>>(boxes, 506, KdTreeConfig{leaf, 0.5}, "SurfaceArea<double>, " + what,
                                                  f);
            merge_run<agglo::Volume<double>>(boxes, 507, KdTreeConfig{leaf, 0.5}, "Volume<double>, " + what, f);
        }
    report(f);
}

TEST_CASE("kd_tree: frozen bounds answer exactly for the entries they were taken with") {
    Failures f;
    for_each_layout_and_leaf(
        700, [&](Layout layout, std::uint32_t leaf, std::uint64_t seed, agglo::test::Rng& rng, const std::string& tag) {
            check_frozen_bounds<agglo::SurfaceArea<float>>(make_boxes<float>(800, layout, rng), leaf, seed,
                                                           "SurfaceArea<float>, " + tag, f);
            check_frozen_bounds<agglo::Volume<double>>(make_boxes<double>(500, layout, rng), leaf, seed,
                                                       "Volume<double>, " + tag, f);
            check_frozen_bounds<agglo::Ward<Pt<3>>>(leaves_of<agglo::Ward<Pt<3>>>(make_points<3>(600, layout, rng)),
                                                    leaf, seed, "Ward dim 3, " + tag, f);
        });
    CHECK(f.checked == 3 * 3 * 3 * 300);
    report(f);
}
