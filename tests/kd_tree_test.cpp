// The k-d tree's best-match answers against two oracles: a brute-force scan over the same live
// clusters (same D::distance, same strict pair order, so d, partner_min and partner must agree
// exactly) and FLANN's exact single k-d tree (KDTreeSingleIndex, L2<double>) on point keys,
// where only the nearest distance is compared (FLANN picks one of several tied neighbours
// arbitrarily). Also: exhaustive checks that every policy's lower_bound(q, node) is <= the
// computed distance(q, x) for every member x of a node, on stiff inputs; and after every batch
// of merges, that the incremental refits left each node as a refit from scratch (validate());
// and the median cuts' helpers: ordered_bits against the floating-point order, select_nth
// against a sort.

#include "generators.hpp"

#include <agglo/core/build_stats.hpp>
#include <agglo/core/float.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/core/select.hpp>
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
#include <functional>
#include <iomanip>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

namespace {

/// Uniform integer in [lo, hi] from the suite's generator (replayable on every platform).
template <class I>
I uniform_int(agglo::test::Rng& rng, I lo, I hi) {
    return I(lo + I(rng.below(std::uint64_t(hi - lo) + 1)));
}

using agglo::Candidate;
using agglo::KdTree;
using agglo::KdTreeConfig;

template <std::size_t Dim>
using Pt = std::array<double, Dim>;

constexpr std::uint32_t leaf_sizes[] = {1, 2, 16};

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

void report(const Failures& f) {
    INFO("queries checked: " << f.checked);
    CHECK(f.checked > 0);
    CHECK_MESSAGE(f.count == 0, f.count << " mismatches; first:\n" << f.first);
}

// ---------------------------------------------------------------------------------------------
// Inputs.

enum class Layout { uniform, grid, duplicates };
const char* name(Layout l) {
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
std::vector<std::uint32_t> shuffled_keys(std::size_t n, agglo::test::Rng& rng) {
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

} // namespace

// =============================================================================================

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

/// Runs the same merges on two copies of the clusters, each with its own tree, updated the
/// `first` and the `second` way: each merge joins a random cluster with its brute-force best
/// match (usually in its leaf) or, one time in `any_one_in`, with any other cluster. After every
/// merge, check(merges, one, first_tree, first_stats, two, second_tree, second_stats) may report
/// a difference; it returns false to stop.
template <class D, class Check>
void twin_merges(const std::vector<typename D::Summary>& leaves, KdTreeConfig config, agglo::test::Rng& rng,
                 typename Clusters<D>::Update first, typename Clusters<D>::Update second, std::uint32_t any_one_in,
                 Check&& check) {
    const std::size_t n = leaves.size();
    Clusters<D> one(leaves, shuffled_keys(n, rng), 2 * n - 1), two = one;
    KdTree<D> first_tree(2 * n - 1, config), second_tree(2 * n - 1, config);
    first_tree.build(one.live_entries());
    second_tree.build(two.live_entries());
    agglo::BuildStats first_stats, second_stats;
    for (std::size_t merges = 0; one.live.size() > 1; ++merges) {
        const std::uint32_t a = one.live[uniform_int(rng, std::size_t(0), one.live.size() - 1)];
        std::uint32_t b = one.brute_best(a, one.summary[a]).partner;
        if (rng.below(any_one_in) == 0) {
            do {
                b = one.live[uniform_int(rng, std::size_t(0), one.live.size() - 1)];
            } while (b == a);
        }
        one.merge(first_tree, a, b, &first_stats, first);
        two.merge(second_tree, a, b, &second_stats, second);
        if (!check(merges, one, first_tree, first_stats, two, second_tree, second_stats)) return;
    }
}

/// The same merges with one remove_pair and with two removes: after every merge both trees must
/// list the same entries in the same order and pass validate().
template <class D>
void same_as_two_removes(const std::vector<typename D::Summary>& leaves, KdTreeConfig config, std::uint64_t seed,
                         const std::string& label, Failures& f) {
    using Update = typename Clusters<D>::Update;
    agglo::test::Rng rng(seed);
    twin_merges<D>(
        leaves, config, rng, Update::remove_pair, Update::two_removes, 4,
        [&](std::size_t, const Clusters<D>& one, const KdTree<D>& paired, const agglo::BuildStats& paired_stats,
            const Clusters<D>&, const KdTree<D>& single, const agglo::BuildStats& single_stats) {
            std::vector<std::uint32_t> order_paired, order_single;
            paired.for_each([&](const auto& e) { order_paired.push_back(e.id); });
            single.for_each([&](const auto& e) { order_single.push_back(e.id); });
            ++f.checked;
            if (order_paired != order_single || paired_stats.rebuilds != single_stats.rebuilds) {
                f.add(label + ": remove_pair and two removes differ at " + std::to_string(one.live.size()) + " live");
                return false;
            }
            return validated(paired, label, f);
        });
}

/// The same merges with replace_pair (the union in a's leaf) and with remove_pair and insert
/// (the union where its key leads): every 7 merges the first tree must pass validate() and both
/// give every live cluster the same answer, with and without a first guess.
template <class D>
void replace_answers_as_insert(const std::vector<typename D::Summary>& leaves, KdTreeConfig config, std::uint64_t seed,
                               const std::string& label, Failures& f) {
    using Update = typename Clusters<D>::Update;
    agglo::test::Rng rng(seed);
    twin_merges<D>(
        leaves, config, rng, Update::replace, Update::remove_pair, 3,
        [&](std::size_t merges, const Clusters<D>& one, const KdTree<D>& replaced, const agglo::BuildStats&,
            const Clusters<D>& two, const KdTree<D>& inserted, const agglo::BuildStats&) {
            if (merges % 7 != 0 && one.live.size() > 1) return true;
            if (!validated(replaced, label, f)) return false;
            for (std::uint32_t id : one.live) {
                const auto guess = one.entry(one.live[uniform_int(rng, std::size_t(0), one.live.size() - 1)]);
                for (const auto* g : {static_cast<const typename KdTree<D>::Entry*>(nullptr), &guess}) {
                    const auto got = replaced.best_match(id, one.summary[id], nullptr, g);
                    const auto want = inserted.best_match(id, two.summary[id], nullptr, g);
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

TEST_CASE("kd_tree: replace_pair gives the answers of remove_pair and insert") {
    Failures f;
    for (std::uint32_t leaf : leaf_sizes) {
        agglo::test::Rng rng(190 + leaf);
        for (Layout layout : {Layout::uniform, Layout::grid, Layout::duplicates}) {
            const std::string tag = "leaf_size=" + std::to_string(leaf) + ", " + name(layout);
            replace_answers_as_insert<agglo::SurfaceArea<float>>(make_boxes<float>(500, layout, rng), {leaf, 0.5}, 13,
                                                                 "SurfaceArea<float>, " + tag, f);
            replace_answers_as_insert<agglo::Ward<Pt<3>>>(
                leaves_of<agglo::Ward<Pt<3>>>(make_points<3>(400, layout, rng)), {leaf, 0.8}, 14, "Ward dim 3, " + tag,
                f);
        }
    }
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
    for (std::uint32_t leaf : leaf_sizes) {
        agglo::test::Rng rng(230 + leaf);
        for (Layout layout : {Layout::uniform, Layout::grid, Layout::duplicates}) {
            const std::string tag = "leaf_size=" + std::to_string(leaf) + ", " + name(layout);
            numbered_in_leaf_order<agglo::SurfaceArea<float>>(make_boxes<float>(300, layout, rng), {leaf, 0.5}, rng,
                                                              "SurfaceArea<float>, " + tag, f);
            numbered_in_leaf_order<agglo::Ward<Pt<3>>>(leaves_of<agglo::Ward<Pt<3>>>(make_points<3>(300, layout, rng)),
                                                       {leaf, 0.8}, rng, "Ward dim 3, " + tag, f);
        }
    }
    report(f);
    // Only a tree that holds exactly the ids 0..size()-1 can be renamed.
    using D = agglo::SurfaceArea<float>;
    KdTree<D> tree(8);
    tree.build({{D::leaf({{0, 0, 0}, {1, 1, 1}}), 0, 0}, {D::leaf({{2, 0, 0}, {3, 1, 1}}), 5, 1}});
    CHECK_THROWS_AS(tree.number_in_leaf_order([](std::uint32_t, std::uint32_t) {}), agglo::InternalError);
}

TEST_CASE("kd_tree: remove_pair leaves the tree that two removes leave") {
    Failures f;
    for (std::uint32_t leaf : leaf_sizes) {
        agglo::test::Rng rng(90 + leaf);
        for (Layout layout : {Layout::uniform, Layout::grid}) {
            const std::string tag = "leaf_size=" + std::to_string(leaf) + ", " + name(layout);
            same_as_two_removes<agglo::SurfaceArea<float>>(make_boxes<float>(700, layout, rng), {leaf, 0.5}, 11,
                                                           "SurfaceArea<float>, " + tag, f);
            same_as_two_removes<agglo::Ward<Pt<3>>>(leaves_of<agglo::Ward<Pt<3>>>(make_points<3>(500, layout, rng)),
                                                    {leaf, 0.8}, 12, "Ward dim 3, " + tag, f);
        }
    }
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

namespace {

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

TEST_CASE("kd_tree: ordered_bits orders keys as they compare and inverts exactly") {
    auto check = [](auto type_tag) {
        using T = decltype(type_tag);
        using L = std::numeric_limits<T>;
        std::vector<T> values = {-L::infinity(), -L::max(),       T(-1),    -L::min(), -L::denorm_min(),    T(-0.0),
                                 T(0.0),         L::denorm_min(), L::min(), T(1),      T(1) + L::epsilon(), L::max(),
                                 L::infinity()};
        agglo::test::Rng rng(7);
        for (int i = 0; i < 500; ++i)
            values.push_back(
                T(std::ldexp(rng.uniform() - 0.5, rng.integer(L::min_exponent - 10, L::max_exponent - 1))));
        std::size_t wrong_order = 0;
        for (T a : values) {
            const T back = agglo::from_ordered_bits<T>(agglo::ordered_bits(a));
            CHECK(back == a);
            CHECK(std::signbit(back) == (a < 0)); // -0.0 comes back as +0.0
            for (T b : values)
                wrong_order += (agglo::ordered_bits(a) < agglo::ordered_bits(b)) != (a < b) ||
                               (agglo::ordered_bits(a) == agglo::ordered_bits(b)) != (a == b);
        }
        CHECK(wrong_order == 0);
    };
    check(0.0f);
    check(0.0);
}

TEST_CASE("kd_tree: select_nth partitions as std::nth_element, runs and equal keys included") {
    agglo::test::Rng rng(11);
    auto check = [&](std::vector<std::uint64_t> values, const std::string& what) {
        std::vector<std::uint64_t> sorted = values;
        std::sort(sorted.begin(), sorted.end());
        for (std::size_t nth : {std::size_t(0), values.size() / 2, values.size() / 3, values.size() - 1}) {
            if (nth >= values.size()) continue;
            std::vector<std::uint64_t> v = values;
            agglo::select_nth(v.data(), v.data() + nth, v.data() + v.size(), std::less<>{});
            INFO(what << ", n = " << v.size() << ", nth = " << nth);
            CHECK(v[nth] == sorted[nth]);
            CHECK(std::all_of(v.begin(), v.begin() + std::ptrdiff_t(nth), [&](auto x) { return x <= v[nth]; }));
            CHECK(std::all_of(v.begin() + std::ptrdiff_t(nth), v.end(), [&](auto x) { return x >= v[nth]; }));
            std::sort(v.begin(), v.end());
            CHECK(v == sorted); // a permutation of the input
        }
    };
    for (std::size_t n : {1, 2, 5, 9, 10, 31, 129, 130, 1000, 4097}) {
        std::vector<std::uint64_t> random(n), ascending(n), descending(n), runs(n), equal(n, 42), organ(n);
        for (std::size_t i = 0; i < n; ++i) {
            random[i] = rng.next();
            ascending[i] = i;
            descending[i] = n - i;
            runs[i] = (i / 37) * 1000 + rng.below(3);
            organ[i] = std::min(i, n - i);
        }
        check(random, "random");
        check(ascending, "ascending");
        check(descending, "descending");
        check(runs, "runs of near-equal keys");
        check(equal, "all equal (the fallback)");
        check(organ, "organ pipe");
    }
}
