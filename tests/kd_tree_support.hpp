#pragma once
// The k-d tree tests' shared parts: the brute-force oracle (Clusters, check_all), FLANN's exact
// single k-d tree on point keys (only the nearest distance is compared: FLANN picks one of
// several tied neighbours arbitrarily), the seeded inputs, and merge_run, which merges a set
// down to one cluster in batches and checks every live cluster after each; with the four
// policies the tests run (Centroid, Ward, SurfaceArea, Volume).

#include "generators.hpp"

#include <agglo/core/build_stats.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/spatial/kd_tree.hpp>

#include <doctest/doctest.h>
#include <flann/flann.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

namespace agglo::test::kd {

using agglo::Candidate;
using agglo::KdTree;
using agglo::KdTreeConfig;

/// Uniform integer in [lo, hi] from the suite's generator (replayable on every platform).
template <class I>
I uniform_int(agglo::test::Rng& rng, I lo, I hi) {
    return I(lo + I(rng.below(std::uint64_t(hi - lo) + 1)));
}

template <std::size_t Dim>
using Pt = std::array<double, Dim>;

inline constexpr std::uint32_t leaf_sizes[] = {1, 2, 16};

/// Exact printing of a value (hex float plus decimal) for failure messages.
template <class T>
std::string show(T v) {
    std::ostringstream os;
    os << std::setprecision(std::numeric_limits<T>::max_digits10) << v << " (" << std::hexfloat << double(v) << ")";
    return os.str();
}

/// Collects mismatches of a whole case; the case asserts that there were none and prints the
/// first few (doctest assertions in inner loops would dominate the runtime).
struct Failures {
    std::size_t count = 0;
    std::size_t checked = 0;
    std::string first;
    void add(const std::string& what) {
        if (count++ < 5) first += what + "\n";
    }
};

// ---------------------------------------------------------------------------------------------
// Clusters tracked beside the tree: the brute-force oracle.

template <class D>
struct Clusters {
    using Summary = typename D::Summary;
    using Entry = typename KdTree<D>::Entry;
    std::vector<Summary> summary;        // by cluster id
    std::vector<std::uint32_t> min_elem; // by cluster id
    std::vector<std::uint32_t> live;     // ids of the live clusters, unordered
    std::vector<std::size_t> pos;        // id -> index in live, or npos
    static constexpr std::size_t npos = std::numeric_limits<std::size_t>::max();

    /// Leaves 0..n-1 with the given tie keys; room for `capacity` ids.
    Clusters(const std::vector<Summary>& leaves, const std::vector<std::uint32_t>& keys, std::size_t capacity)
            : summary(leaves), min_elem(keys), pos(capacity, npos) {
        summary.reserve(capacity);
        min_elem.reserve(capacity);
        for (std::uint32_t i = 0; i < leaves.size(); ++i) add_live(i);
    }
    void add_live(std::uint32_t id) {
        pos[id] = live.size();
        live.push_back(id);
    }
    void kill(std::uint32_t id) {
        const std::size_t p = pos[id];
        live[p] = live.back();
        pos[live[p]] = p;
        live.pop_back();
        pos[id] = npos;
    }
    /// A new live cluster (not yet in any tree); returns its id.
    std::uint32_t add(const Summary& s, std::uint32_t key) {
        const auto id = static_cast<std::uint32_t>(summary.size());
        summary.push_back(s);
        min_elem.push_back(key);
        add_live(id);
        return id;
    }
    Entry entry(std::uint32_t id) const { return {summary[id], id, min_elem[id]}; }
    std::vector<Entry> live_entries() const {
        std::vector<Entry> e;
        for (std::uint32_t id : live) e.push_back(entry(id));
        return e;
    }
    /// Brute force: minimum of (d, partner_min) over the live clusters other than `self`.
    Candidate<typename D::Scalar> brute_best(std::uint32_t self, const Summary& q) const {
        Candidate<typename D::Scalar> best;
        for (std::uint32_t id : live) {
            if (id == self) continue;
            const Candidate<typename D::Scalar> c{D::distance(q, summary[id]), min_elem[id], id};
            if (c.better_than(best)) best = c;
        }
        return best;
    }
    /// How a merge updates the tree: replace_pair (as the builders do), or remove_pair or two
    /// removes (which must give the same tree), then insert.
    enum class Update { replace, remove_pair, two_removes };
    /// Merges two live clusters as a builder would; returns the union's id.
    std::uint32_t merge(KdTree<D>& tree, std::uint32_t a, std::uint32_t b, agglo::BuildStats* stats,
                        Update update = Update::replace) {
        const auto id = static_cast<std::uint32_t>(summary.size());
        summary.push_back(D::merge(summary[a], summary[b]));
        min_elem.push_back(std::min(min_elem[a], min_elem[b]));
        kill(a);
        kill(b);
        add_live(id);
        if (update == Update::replace) {
            tree.replace_pair(a, b, entry(id), stats);
            return id;
        }
        if (update == Update::remove_pair) {
            tree.remove_pair(a, b, stats);
        } else {
            tree.remove(a, stats);
            tree.remove(b, stats);
        }
        tree.insert(entry(id));
        return id;
    }
};

template <class Scalar>
std::string show(const Candidate<Scalar>& c) {
    std::ostringstream os;
    os << "{d=" << show(c.d) << ", partner_min=" << c.partner_min << ", partner=" << c.partner << "}";
    return os.str();
}

/// validate() of `tree`, a failure in f if it throws; whether it passed.
template <class D>
bool validated(const KdTree<D>& tree, const std::string& label, Failures& f) {
    try {
        tree.validate();
        return true;
    } catch (const agglo::InternalError& e) {
        f.add(label + ": " + e.what());
        return false;
    }
}

/// Every live cluster's best match from the tree must equal brute force exactly; also checks the
/// tree's size and content.
template <class D>
void check_all(const KdTree<D>& tree, const Clusters<D>& c, const std::string& label, Failures& f) {
    if (tree.size() != c.live.size())
        f.add(label + ": tree.size()=" + std::to_string(tree.size()) + " but live=" + std::to_string(c.live.size()));
    std::vector<std::uint8_t> seen(c.pos.size(), 0);
    std::size_t listed = 0;
    tree.for_each([&](const auto& e) {
        ++listed;
        if (e.id >= seen.size() || c.pos[e.id] == Clusters<D>::npos || seen[e.id]++)
            f.add(label + ": for_each lists dead or repeated id " + std::to_string(e.id));
        else if (e.min_element != c.min_elem[e.id])
            f.add(label + ": wrong min_element stored for id " + std::to_string(e.id));
    });
    if (listed != c.live.size()) f.add(label + ": for_each lists " + std::to_string(listed) + " entries");
    (void)validated(tree, label, f); // the refits that stop early left every node as a full refit would
    std::size_t i = 0;
    for (std::uint32_t id : c.live) {
        const auto want = c.brute_best(id, c.summary[id]);
        const auto check = [&](const Candidate<typename D::Scalar>& got, const std::string& how) {
            ++f.checked;
            if (got.d != want.d || got.partner_min != want.partner_min || got.partner != want.partner ||
                got.found() != want.found())
                f.add(label + ": query id " + std::to_string(id) + " (min_element " + std::to_string(c.min_elem[id]) +
                      ")" + how + ": got " + show(got) + ", brute force " + show(want));
        };
        check(tree.best_match(id, c.summary[id]), "");
        // A first guess never changes the answer: a far one (some other live cluster), the
        // answer itself, and the query (ignored).
        const std::uint32_t other = c.live[(i++ * 7919 + 1) % c.live.size()];
        check(tree.best_match(id, c.summary[id], nullptr, &tree.entry(other)),
              " with first guess " + std::to_string(other));
        if (want.found())
            check(tree.best_match(id, c.summary[id], nullptr, &tree.entry(want.partner)), " guessing the answer");
    }
}

inline void report(const Failures& f) {
    INFO("queries checked: " << f.checked);
    CHECK(f.checked > 0);
    CHECK_MESSAGE(f.count == 0, f.count << " mismatches; first:\n" << f.first);
}

// ---------------------------------------------------------------------------------------------
// Inputs.

enum class Layout { uniform, grid, duplicates };
inline const char* name(Layout l) {
    return l == Layout::uniform ? "uniform" : l == Layout::grid ? "integer grid" : "duplicates";
}

/// Runs body(layout, leaf_size, seed, rng, tag) for every layout and leaf size, with the seed
/// base_seed + 10 * leaf_size + layout, a generator seeded with it and a label naming all three.
template <class Body>
void for_each_layout_and_leaf(std::uint64_t base_seed, Body&& body) {
    for (std::uint32_t leaf : leaf_sizes)
        for (Layout layout : {Layout::uniform, Layout::grid, Layout::duplicates}) {
            const std::uint64_t seed = base_seed + leaf * 10 + std::uint64_t(layout);
            agglo::test::Rng rng(seed);
            const std::string tag =
                std::string(name(layout)) + ", leaf_size=" + std::to_string(leaf) + ", seed=" + std::to_string(seed);
            body(layout, leaf, seed, rng, tag);
        }
}

/// n points: uniform in [0,1)^Dim; integers on a small grid (many exact ties); or draws with
/// repetition from a pool of n/4 points (exact duplicates: distance 0).
template <std::size_t Dim>
std::vector<Pt<Dim>> make_points(std::size_t n, Layout layout, agglo::test::Rng& rng) {
    const auto u = [](agglo::test::Rng& r) { return r.uniform(); };
    std::vector<Pt<Dim>> pts(n);
    if (layout == Layout::uniform) {
        for (auto& p : pts)
            for (auto& x : p) x = u(rng);
    } else if (layout == Layout::grid) {
        const auto g = [lo = int(0), hi = int(Dim <= 2   ? 15
                                              : Dim == 3 ? 6
                                                         : 3)](agglo::test::Rng& r) { return uniform_int(r, lo, hi); };
        for (auto& p : pts)
            for (auto& x : p) x = g(rng);
    } else {
        std::vector<Pt<Dim>> pool(std::max<std::size_t>(1, n / 4));
        for (auto& p : pool)
            for (auto& x : p) x = std::floor(u(rng) * 64) / 8;
        const auto pick = [lo = std::size_t(0), hi = std::size_t(pool.size() - 1)](agglo::test::Rng& r) {
            return uniform_int(r, lo, hi);
        };
        for (auto& p : pts) p = pool[pick(rng)];
    }
    return pts;
}

/// A random permutation of 0..n-1: tie keys unrelated to ids and to positions.
inline std::vector<std::uint32_t> shuffled_keys(std::size_t n, agglo::test::Rng& rng) {
    std::vector<std::uint32_t> k(n);
    std::iota(k.begin(), k.end(), 0u);
    for (std::size_t i = k.size(); i > 1; --i) std::swap(k[i - 1], k[rng.below(i)]); // Fisher-Yates
    return k;
}

template <class T>
std::vector<agglo::BasicBox<T>> make_boxes(std::size_t n, Layout layout, agglo::test::Rng& rng) {
    const auto u = [](agglo::test::Rng& r) { return r.uniform(); };
    std::vector<agglo::BasicBox<T>> boxes(n);
    if (layout == Layout::uniform) {
        for (auto& b : boxes) {
            const glm::vec<3, T> c(T(u(rng)), T(u(rng)), T(u(rng)));
            b = {c, c + glm::vec<3, T>(T(u(rng)), T(u(rng)), T(u(rng))) * T(0.05)};
        }
    } else if (layout == Layout::grid) {
        // Integer corners, extents 0..2 on each axis: flat boxes, equal areas and volumes.
        const auto g = [lo = int(0), hi = int(7)](agglo::test::Rng& r) { return uniform_int(r, lo, hi); };
        const auto e = [lo = int(0), hi = int(2)](agglo::test::Rng& r) { return uniform_int(r, lo, hi); };
        for (auto& b : boxes) {
            const glm::vec<3, T> lo(T(g(rng)), T(g(rng)), T(g(rng)));
            b = {lo, lo + glm::vec<3, T>(T(e(rng)), T(e(rng)), T(e(rng)))};
        }
    } else {
        const auto pool = make_boxes<T>(std::max<std::size_t>(1, n / 4), Layout::grid, rng);
        const auto pick = [lo = std::size_t(0), hi = std::size_t(pool.size() - 1)](agglo::test::Rng& r) {
            return uniform_int(r, lo, hi);
        };
        for (auto& b : boxes) b = pool[pick(rng)];
    }
    return boxes;
}

// ---------------------------------------------------------------------------------------------
// FLANN oracle on point keys.

/// Nearest distance from each query to the dataset by FLANN's exact single k-d tree. With
/// `self_included` the queries are dataset rows: k = 2 and the second distance is taken (the
/// query itself contributes exactly one 0).
template <std::size_t Dim>
std::vector<double> flann_nearest(const std::vector<Pt<Dim>>& data, const std::vector<Pt<Dim>>& queries,
                                  bool self_included, int flann_leaf) {
    std::vector<double> d_flat(data.size() * Dim), q_flat(queries.size() * Dim);
    for (std::size_t i = 0; i < data.size(); ++i)
        std::copy(data[i].begin(), data[i].end(), d_flat.begin() + std::ptrdiff_t(i * Dim));
    for (std::size_t i = 0; i < queries.size(); ++i)
        std::copy(queries[i].begin(), queries[i].end(), q_flat.begin() + std::ptrdiff_t(i * Dim));
    flann::Matrix<double> dataset(d_flat.data(), data.size(), Dim);
    flann::Matrix<double> query(q_flat.data(), queries.size(), Dim);
    flann::KDTreeSingleIndex<flann::L2<double>> index(dataset, flann::KDTreeSingleIndexParams(flann_leaf));
    index.buildIndex();
    const std::size_t k = self_included ? 2 : 1;
    std::vector<std::size_t> idx(queries.size() * k);
    std::vector<double> dist(queries.size() * k);
    flann::Matrix<std::size_t> indices(idx.data(), queries.size(), k);
    flann::Matrix<double> dists(dist.data(), queries.size(), k);
    flann::SearchParams params(flann::FLANN_CHECKS_UNLIMITED, 0.0f, true);
    index.knnSearch(query, indices, dists, k, params);
    std::vector<double> nearest(queries.size());
    for (std::size_t i = 0; i < queries.size(); ++i) {
        // With the query in the data set its own distance, 0, must be the first of the two.
        if (self_included && dist[i * k] != 0.0) nearest[i] = -1; // reported as a mismatch
        else nearest[i] = dist[i * k + (k - 1)];
    }
    return nearest;
}

template <std::size_t Dim, bool TracksIntegers>
Pt<Dim> centroid_of(const agglo::PointCluster<Dim, TracksIntegers>& s) {
    return s.centroid;
}

/// The tree's d against FLANN's nearest distance, for every live cluster (Centroid: d is the
/// squared L2 distance between centroids, FLANN's L2 on the same doubles in the same order).
template <std::size_t Dim, class D>
void check_against_flann(const KdTree<D>& tree, const Clusters<D>& c, const std::string& label, Failures& f,
                         int flann_leaf) {
    if (c.live.size() < 2) return;
    std::vector<Pt<Dim>> keys;
    for (std::uint32_t id : c.live) keys.push_back(centroid_of(c.summary[id]));
    const auto nearest = flann_nearest<Dim>(keys, keys, true, flann_leaf);
    for (std::size_t i = 0; i < c.live.size(); ++i) {
        const auto got = tree.best_match(c.live[i], c.summary[c.live[i]]);
        ++f.checked;
        if (got.d != nearest[i])
            f.add(label + ": query id " + std::to_string(c.live[i]) + ": tree d=" + show(got.d) +
                  ", FLANN nearest=" + show(nearest[i]));
    }
}

// ---------------------------------------------------------------------------------------------
// Dynamic trees: merges (remove two, insert the union) in batches, every live cluster checked
// after each batch; the automatic rebuild happens on the way.

/// Half the merges join a random cluster with its brute-force best match (as a builder would),
/// half join two random clusters (stress for the eager removal and bound refits, and for a
/// union placed in a leaf far from the one its key names); replace_pair updates the tree, or
/// remove_pair and insert when `update` says so.
template <class D, class CheckExtra>
agglo::BuildStats merge_run(const std::vector<typename D::Summary>& leaves, std::uint64_t seed, KdTreeConfig config,
                            const std::string& label, Failures& f, CheckExtra&& check_extra,
                            typename Clusters<D>::Update update = Clusters<D>::Update::replace) {
    const std::size_t n = leaves.size();
    agglo::test::Rng rng(seed);
    Clusters<D> c(leaves, shuffled_keys(n, rng), 2 * n - 1);
    KdTree<D> tree(2 * n - 1, config);
    tree.build(c.live_entries());
    agglo::BuildStats stats;
    std::size_t batch_no = 0;
    check_all(tree, c, label + ", initial", f);
    while (c.live.size() > 1) {
        const std::size_t batch = std::max<std::size_t>(1, c.live.size() / 6);
        for (std::size_t m = 0; m < batch && c.live.size() > 1; ++m) {
            const auto pick = [lo = std::size_t(0), hi = std::size_t(c.live.size() - 1)](agglo::test::Rng& r) {
                return uniform_int(r, lo, hi);
            };
            const std::uint32_t a = c.live[pick(rng)];
            std::uint32_t b;
            if (rng.next() & 1) {
                b = c.brute_best(a, c.summary[a]).partner;
            } else {
                do b = c.live[pick(rng)];
                while (b == a);
            }
            c.merge(tree, a, b, &stats, update);
        }
        const std::string at = label + ", after batch " + std::to_string(++batch_no) + " (" +
                               std::to_string(c.live.size()) + " live, " + std::to_string(stats.rebuilds) +
                               " rebuilds so far)";
        check_all(tree, c, at, f);
        check_extra(tree, c, at);
    }
    // The last cluster alone: no partner.
    const auto last = tree.best_match(c.live[0], c.summary[c.live[0]]);
    if (last.found()) f.add(label + ": a single live cluster found partner " + std::to_string(last.partner));
    return stats;
}

template <class D>
agglo::BuildStats merge_run(const std::vector<typename D::Summary>& leaves, std::uint64_t seed, KdTreeConfig config,
                            const std::string& label, Failures& f) {
    return merge_run<D>(leaves, seed, config, label, f, [](const auto&, const auto&, const auto&) {});
}

template <class D, class P>
std::vector<typename D::Summary> leaves_of(const std::vector<P>& elements) {
    std::vector<typename D::Summary> s;
    for (const auto& e : elements) s.push_back(D::leaf(e));
    return s;
}

} // namespace agglo::test::kd
