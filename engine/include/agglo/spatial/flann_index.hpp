#pragma once
// Best-match index over cluster keys answered by FLANN's k-means tree with a checks budget.

#include <agglo/core/build_stats.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/pair_order.hpp>
#include <agglo/dissimilarity/concept.hpp>
#include <agglo/spatial/flann_kmeans_tree.hpp>
#include <agglo/spatial/kd_tree.hpp>

#include <algorithm>
#include <array>
#include <concepts>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace agglo {

/// Dissimilarities whose k-d key is a point in Euclidean space that bounds d from below: the
/// policy's lower_bound_beyond(q, g) is <= distance(q, s), as computed, for every summary s
/// whose key lies at a squared Euclidean distance of at least g from q's key, as FLANN computes
/// it. What FlannIndex needs to certify an answer.
template <class D>
concept KeyGapBound = Dissimilarity<D> && requires(const typename D::Summary& s, double gap) {
    { D::lower_bound_beyond(s, gap) } -> std::same_as<typename D::Scalar>;
};

/// Settings of FlannIndex.
struct FlannIndexConfig {
    std::uint32_t checks = 32;    ///< points FLANN examines per query, also the most candidates; 0: all (exact)
    std::uint32_t branching = 16; ///< fan-out of FLANN's k-means tree; >= 2
    std::uint32_t seed = 1;       ///< seeds FLANN's centre choice: the same seed, the same tree
};

/// The active clusters of an agglomerative build in FLANN's k-means tree over their keys, with
/// best_match as the k-d tree has it: k key-nearest clusters evaluated under D, k growing until
/// lower_bound_beyond shows that no other can be better or k reaches `checks` (DESIGN.md,
/// "FLANN's answers, certified"): exact at checks = 0, else approximate. insert() takes the next
/// id after the highest so far. Deterministic; O(capacity) memory; sequential (scratch buffers).
template <KeyGapBound D>
class FlannIndex {
public:
    using Summary = typename D::Summary;
    using Scalar = typename D::Scalar;
    using Metric = D;
    using Entry = typename KdTree<D>::Entry;
    /// Answers may be approximate: a nearest-neighbour chain also weighs its previous cluster.
    static constexpr bool exact_best_match = false;

    /// Holds `leaves` (ids 0, 1, ... in order); `capacity` bounds the ids ever inserted.
    FlannIndex(std::span<const Entry> leaves, std::size_t capacity, const FlannIndexConfig& config)
            : config_(config), entries_(capacity), live_(capacity, 0), keys_(capacity * dims) {
        if (leaves.size() > capacity) throw InputError("FLANN index: more leaves than its capacity");
        for (std::size_t i = 0; i < leaves.size(); ++i) {
            if (leaves[i].id != i) throw InternalError("FLANN index: leaf " + std::to_string(i) + " has another id");
            store(leaves[i]);
        }
        next_id_ = static_cast<std::uint32_t>(leaves.size());
        if (!leaves.empty()) tree_.emplace(keys_.data(), leaves.size(), dims, config.branching, config.seed);
    }

    [[nodiscard]] std::size_t size() const { return live_count_; }
    [[nodiscard]] bool contains(std::uint32_t id) const { return id < live_.size() && live_[id]; }
    [[nodiscard]] const Entry& entry(std::uint32_t id) const { return entries_[id]; }

    void insert(const Entry& entry) {
        if (entry.id != next_id_ || entry.id >= entries_.size())
            throw InternalError("FLANN index: inserted id " + std::to_string(entry.id) + ", expected " +
                                std::to_string(next_id_));
        store(entry);
        ++next_id_;
        tree_->insert(&keys_[std::size_t(entry.id) * dims]);
    }

    void remove(std::uint32_t id, BuildStats* = nullptr) {
        if (!contains(id)) throw InternalError("FLANN index: removed id " + std::to_string(id) + " is not held");
        live_[id] = 0;
        --live_count_;
        tree_->remove(id);
    }
    void remove_pair(std::uint32_t a, std::uint32_t b, BuildStats* stats = nullptr) {
        remove(a, stats);
        remove(b, stats);
    }
    /// A merge: remove_pair(a, b), then insert(joined).
    void replace_pair(std::uint32_t a, std::uint32_t b, const Entry& joined, BuildStats* stats = nullptr) {
        remove_pair(a, b, stats);
        insert(joined);
    }

    /// The best match of `query` (cluster `query_id`, skipped) among the held clusters, in the
    /// strict pair order: exact when checks is 0, else the best of at most `checks` candidates.
    [[nodiscard]] Candidate<Scalar> best_match(std::uint32_t query_id, const Summary& query,
                                               BuildStats* stats = nullptr) {
        Candidate<Scalar> best{};
        const std::size_t others = live_count_ - (contains(query_id) ? 1 : 0);
        if (others == 0) return best;
        const std::size_t budget = config_.checks == 0 ? others : std::min<std::size_t>(others, config_.checks);
        std::array<double, dims> key;
        for (std::size_t k = 0; k < dims; ++k) key[k] = double(D::key(query, k));
        std::uint64_t evaluations = 0;
        for (std::size_t wanted = std::min<std::size_t>(budget, first_candidates);;
             wanted = std::min(budget, 4 * wanted)) {
            tree_->nearest(key.data(), wanted + 1, config_.checks, ids_, gaps_); // + 1: the query itself
            best = {};
            std::size_t seen = 0;
            for (const std::size_t id : ids_) {
                if (id == query_id || !contains(static_cast<std::uint32_t>(id))) continue;
                ++seen;
                ++evaluations;
                const Entry& e = entries_[id];
                const Candidate<Scalar> c{D::distance(query, e.summary), e.min_element, e.id};
                if (c.better_than(best)) best = c;
            }
            // Done when every cluster was seen, the budget is spent, or no unseen cluster, whose
            // key is at least the farthest answer's distance away, can beat the best.
            if (seen >= others || wanted >= budget ||
                (!gaps_.empty() && best.d < D::lower_bound_beyond(query, gaps_.back())))
                break;
        }
        if (stats) {
            ++stats->best_match_queries;
            stats->distance_evaluations += evaluations;
        }
        return best;
    }

private:
    static constexpr std::size_t dims = D::key_dimension;
    /// Candidates of a first query: enough that most answers certify at once.
    static constexpr std::size_t first_candidates = 8;

    void store(const Entry& entry) {
        entries_[entry.id] = entry;
        live_[entry.id] = 1;
        ++live_count_;
        for (std::size_t k = 0; k < dims; ++k)
            keys_[std::size_t(entry.id) * dims + k] = double(D::key(entry.summary, k));
    }

    FlannIndexConfig config_;
    std::vector<Entry> entries_;
    std::vector<std::uint8_t> live_;
    std::vector<double> keys_; ///< capacity x dims, rows that FLANN holds by pointer
    std::size_t live_count_ = 0;
    std::uint32_t next_id_ = 0;
    std::optional<detail::FlannKMeansTree> tree_; ///< none for no leaves
    std::vector<std::size_t> ids_;                ///< scratch of best_match
    std::vector<double> gaps_;                    ///< scratch of best_match: squared key distances
};

} // namespace agglo
