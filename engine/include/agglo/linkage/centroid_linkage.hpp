#pragma once

#include <agglo/core/build_stats.hpp>
#include <agglo/core/lanes.hpp>
#include <agglo/core/point.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/dissimilarity/point_cluster_metric.hpp>
#include <agglo/linkage/detail/linkage_core.hpp>
#include <agglo/linkage/detail/matrix_scan.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <type_traits>
#include <vector>

namespace agglo {

namespace detail {

/// The clusters' summaries for a point policy at a dimension known only at run time: coordinate
/// sums, representatives (the clamped centroid, or the median linkage's midpoint) and counts,
/// 2 n D + n doubles, one row per active cluster (a merged cluster reuses a part's row).
/// Cluster ids may go up to 2n - 2 (merge_as). A store of detail/linkage_core.hpp's chain
/// loop. d is computed on demand with the policy's own steps (Rule: the policy at any
/// dimension; only its per-coordinate rules and its distance from sums are used), so it equals
/// the fixed-dimension policy's d bit for bit.
///
/// Scans read a mirror of the representatives in the ActiveList's slot order, blocks of
/// `slot_block` slots with each coordinate's lanes side by side, so that a scan's eight sums
/// load contiguous lanes (vector loads) rather than eight rows; about n D more doubles. The
/// mirror follows every merge (merge, merge_as) and is rebuilt when the list compacts.
template <class Rule>
class CentroidRows {
public:
    static constexpr std::size_t slot_block = 8;

    /// InputError naming the observation and coordinate that is not finite or beyond the
    /// policy's range.
    template <RowsOfPoints Points>
    explicit CentroidRows(const Points& points)
            : dim_(points.dimension), sum_(points.values.size()), representative_(points.values.size()),
              count_(points.rows(), 1.0), row_of_(2 * points.rows()) {
        for (std::size_t i = 0; i < points.rows(); ++i)
            validate_point(points.row(i), dim_, i, Rule::max_exponent, Rule::name);
        for (std::size_t k = 0; k < sum_.size(); ++k)
            sum_[k] = representative_[k] = without_negative_zero(double(points.values[k]));
        std::iota(row_of_.begin(), row_of_.begin() + std::ptrdiff_t(points.rows()), 0u);
        if constexpr (Rule::exact_on_integers) {
            integer_sums_.resize(points.rows());
            for (std::size_t r = 0; r < points.rows(); ++r) integer_sums_[r] = row_of_integers(r);
        }
        resize_mirror(points.rows());
        for (std::uint32_t i = 0; i < points.rows(); ++i) mirror(i, i);
    }

    [[nodiscard]] double operator()(std::uint32_t i, std::uint32_t j) const {
        const std::size_t a = row_of_[i], b = row_of_[j];
        if (double d; from_sums(a, b, d)) return d;
        return Rule::weight(count_[a], count_[b]) *
               squared_distance(&representative_[a * dim_], &representative_[b * dim_], dim_);
    }
    /// d(x, i) for scans, a block of slots at a time (detail::SlotBlockValue). A block stops
    /// once every lane's d over the coordinates so far reaches the bound: the rest of a sum of
    /// squares cannot lower it (DESIGN.md, "SciPy's linkage, tie for tie").
    struct From {
        static constexpr std::size_t slot_block = CentroidRows::slot_block;
        static constexpr std::size_t coordinates_per_check = 8;
        const CentroidRows* rows;
        std::uint32_t x;
        double operator()(std::uint32_t i) const { return (*rows)(x, i); }
        bool block(std::size_t b, double* out, double bound) const {
            constexpr std::size_t lanes = slot_block;
            const std::size_t dim = rows->dim_, row_x = rows->row_of_[x];
            const double* a = &rows->representative_[row_x * dim];
            const double* lane = &rows->lanes_[b * dim * lanes];
            double weight[lanes];
            double sum[lanes] = {};
            for (std::size_t j = 0; j < lanes; ++j)
                weight[j] = Rule::weight(rows->count_[row_x], rows->lane_count_[b * lanes + j]);
            constexpr std::size_t pairs = lanes / 2;
            DoublePair pair_sum[pairs];
            for (DoublePair& p : pair_sum) p = both_lanes(0.0);
            bool below = false;
            for (std::size_t first = 0; first < dim; first += coordinates_per_check) {
                const std::size_t last = std::min(dim, first + coordinates_per_check);
                for (std::size_t k = first; k < last; ++k) {
                    const DoublePair ak = both_lanes(a[k]);
                    for (std::size_t q = 0; q < pairs; ++q) {
                        const DoublePair diff = ak - load_pair(lane + k * lanes + 2 * q);
                        pair_sum[q] += diff * diff;
                    }
                }
                for (std::size_t q = 0; q < pairs; ++q) {
                    sum[2 * q] = pair_sum[q][0];
                    sum[2 * q + 1] = pair_sum[q][1];
                }
                below = false;
                for (std::size_t j = 0; j < lanes; ++j) below |= weight[j] * sum[j] < bound;
                if (!below) break;
            }
            // The integer sums' d may be lower than the sums of squares': those lanes always count.
            bool exact_sums = false;
            if constexpr (Rule::exact_on_integers) exact_sums = rows->integer_sums_[row_x] != 0;
            if (!below && !exact_sums) return false;
            for (std::size_t j = 0; j < lanes; ++j) out[j] = weight[j] * sum[j];
            if (exact_sums)
                for (std::size_t j = 0; j < lanes; ++j)
                    if (const std::uint32_t row = rows->lane_row_[b * lanes + j]; row != no_cluster)
                        (void)rows->from_sums(row_x, row, out[j]);
            return true;
        }
    };
    [[nodiscard]] From from(std::uint32_t x) const { return {this, x}; }

    /// Cluster `kept` becomes the union of `removed` and itself (the chain loop's merge), after
    /// `removed` left `active`.
    void merge(std::uint32_t removed, std::uint32_t kept, double, const ActiveList& active) {
        merge_as(removed, kept, kept);
        follow(active, removed, no_cluster, kept);
    }
    /// Cluster `merged` (new, or one of the two) becomes the union of a and b, in b's row; with
    /// `active`, after a and b left it and a new `merged` joined it.
    void merge_as(std::uint32_t a, std::uint32_t b, std::uint32_t merged, const ActiveList& active) {
        merge_as(a, b, merged);
        follow(active, a, b, merged);
    }
    [[nodiscard]] static const char* name() { return Rule::name; }

private:
    void merge_as(std::uint32_t a, std::uint32_t b, std::uint32_t merged) {
        const std::size_t row_a = row_of_[a], row_b = row_of_[b];
        const double count = count_[row_a] + count_[row_b];
        double *sum = &sum_[row_b * dim_], *rep = &representative_[row_b * dim_];
        const double *sum_a = &sum_[row_a * dim_], *rep_a = &representative_[row_a * dim_];
        for (std::size_t k = 0; k < dim_; ++k) {
            sum[k] += sum_a[k];
            rep[k] = Rule::merged_coordinate(sum[k], count, rep_a[k], rep[k]);
        }
        count_[row_b] = count;
        count_[row_a] = 0;
        if constexpr (Rule::exact_on_integers)
            integer_sums_[row_b] = integer_sums_[row_a] && integer_sums_[row_b] && row_of_integers(row_b);
        row_of_[merged] = static_cast<std::uint32_t>(row_b);
    }

    /// The mirror after `gone` (one or two ids, or no_cluster) left `active` and `changed`
    /// (alive) took new values: the whole of it again after a compaction.
    void follow(const ActiveList& active, std::uint32_t gone, std::uint32_t also_gone, std::uint32_t changed) {
        if (active.compactions() != compactions_) {
            compactions_ = active.compactions();
            mirrored_ = 0; // every slot moved: all vacant, then the alive ones written again
            resize_mirror(active.slots());
            for (std::size_t p = 0; p < active.slots(); ++p)
                if (const std::uint32_t id = active.at(p); id != no_cluster) mirror(p, row_of_[id]);
            return;
        }
        for (const std::uint32_t id : {gone, also_gone})
            if (id != no_cluster && id != changed) vacate(active.slot_of(id));
        if (active.slots() > mirrored_) resize_mirror(active.slots());
        mirror(active.slot_of(changed), row_of_[changed]);
    }
    /// Room for `slots` slots, the new ones (and the last block's padding) vacant.
    void resize_mirror(std::size_t slots) {
        const std::size_t blocks = (slots + slot_block - 1) / slot_block;
        lanes_.resize(blocks * slot_block * dim_);
        lane_count_.resize(blocks * slot_block);
        lane_row_.resize(blocks * slot_block);
        for (std::size_t p = mirrored_; p < blocks * slot_block; ++p) vacate(p);
        mirrored_ = slots;
    }
    /// Slot p holds the cluster in `row`.
    void mirror(std::size_t p, std::size_t row) {
        double* lane = &lanes_[(p / slot_block) * dim_ * slot_block + p % slot_block];
        for (std::size_t k = 0; k < dim_; ++k) lane[k * slot_block] = representative_[row * dim_ + k];
        lane_count_[p] = count_[row];
        lane_row_[p] = static_cast<std::uint32_t>(row);
    }
    /// Slot p holds no cluster: infinite coordinates, so that its d never keeps a block going.
    void vacate(std::size_t p) {
        double* lane = &lanes_[(p / slot_block) * dim_ * slot_block + p % slot_block];
        for (std::size_t k = 0; k < dim_; ++k) lane[k * slot_block] = std::numeric_limits<double>::infinity();
        lane_count_[p] = 1;
        lane_row_[p] = no_cluster;
    }

    /// The policy's d from the integer sums of rows a and b, where it has that path and it applies.
    bool from_sums(std::size_t a, std::size_t b, double& d) const {
        if constexpr (Rule::exact_on_integers)
            return integer_sums_[a] && integer_sums_[b] &&
                   Rule::distance_from_integer_sums(&sum_[a * dim_], count_[a], &sum_[b * dim_], count_[b], dim_, d);
        return false;
    }
    /// Whether row r's sums are all integers below 2^52 (PointCluster::integer_sums per row).
    bool row_of_integers(std::size_t r) const {
        const double* sum = &sum_[r * dim_];
        return std::all_of(sum, sum + dim_, is_small_integer);
    }

    std::size_t dim_;
    std::vector<double> sum_;
    std::vector<double> representative_;
    std::vector<double> count_;
    std::vector<std::uint32_t> row_of_;
    std::vector<unsigned char> integer_sums_; // empty unless Rule::exact_on_integers
    std::vector<double> lanes_;               // the mirror: block b, coordinate k, lane j at (b D + k) slot_block + j
    std::vector<double> lane_count_;          // the count of each slot's cluster (1 where vacant)
    std::vector<std::uint32_t> lane_row_;     // each slot's row, no_cluster where vacant
    std::size_t mirrored_ = 0;                // slots the mirror follows
    std::size_t compactions_ = 0;             // the list's compactions when last rebuilt
};

} // namespace detail

/// Settings of CentroidLinkageBuilder.
struct CentroidLinkageConfig {
    parallel::Schedule schedule{0}; ///< clusters per task in each scan; grain 0: 8192 coordinates of work per task
    BuildStats* stats = nullptr;    ///< where to add work counters; null to skip
};

/// Ward, centroid and median linkage of observation vectors of any dimension from the clusters'
/// summaries alone, with no distance matrix (Muellner 2011, as fastcluster's linkage_vector):
/// nearest-neighbour chains for Ward, the generic algorithm with new ids for centroid and median.
/// Exact: the greedy tree of the policy's own d, on tie-free input the naive builder's bit for
/// bit (DESIGN.md, "Linkage from the clusters' summaries"). O(n^2 D) time typically (O(n^3 D) at
/// worst), O(n D) memory; scans in parallel in the caller's arena, the same answer for every
/// thread count; reentrant.
struct CentroidLinkageBuilder {
    using Config = CentroidLinkageConfig;

    /// Policy is Ward, Centroid or Median (any template over a point type deriving from
    /// PointClusterMetric); `points` (a PointTable or PointRows) holds at least one observation.
    template <template <class> class Policy, RowsOfPoints Points>
    [[nodiscard]] static ClusterTree build(const Points& points, const Config& config = {}) {
        using Rule = Policy<std::array<double, 1>>;
        static_assert(std::is_base_of_v<PointClusterMetric<std::array<double, 1>, Rule, Rule::exact_on_integers>, Rule>,
                      "the centroid linkage builder takes a policy of centroids or midpoints");
        check_shape(points);
        const std::size_t n = points.rows();
        check_element_count(n);
        detail::CentroidRows<Rule> store(points);
        if (n == 1) return ClusterTree{{ClusterNode{}}};
        // A cluster costs a scan `dimension` coordinates: a fixed count of clusters per task
        // would leave the second thread idle below thousands of clusters at low dimensions.
        MatrixBuilderConfig scans{config.schedule, config.stats};
        if (scans.schedule.grain == 0)
            scans.schedule.grain = std::clamp<std::size_t>(8192 / points.dimension, 64, 4096);
        if constexpr (Rule::reducible)
            return detail::tree_of_sorted_merges(n, detail::nn_chain_merges(store, n, scans));
        else return generic_with_new_ids(store, n, scans);
    }

private:
    template <class Store>
    static ClusterTree generic_with_new_ids(Store& d, std::size_t n, const MatrixBuilderConfig& config) {
        const std::size_t ids = 2 * n - 1;
        detail::ActiveList active(n, ids);
        std::vector<std::uint32_t> neighbor(ids, detail::no_cluster);
        std::vector<double> min_dist(ids, std::numeric_limits<double>::infinity());
        // Each observation's nearest lower one, the rows in parallel, each scan on one thread.
        parallel::for_chunks(
            1, n, parallel::Schedule{16, config.schedule.perturb_seed}, [&](std::size_t first, std::size_t last) {
                for (std::size_t x = first; x < last; ++x) {
                    detail::ScanBest best;
                    detail::scan_slots(active, 0, x, detail::no_cluster, d.from(std::uint32_t(x)), best);
                    neighbor[x] = best.id;
                    min_dist[x] = best.value;
                }
            });
        detail::KeyedMinHeap heap(min_dist);
        const auto nearest_below = [&](std::uint32_t x) {
            const detail::ScanBest best =
                detail::scan_minimum(active, config.schedule, {}, d.from(x), 0, x, active.slot_of(x));
            neighbor[x] = best.id;
            min_dist[x] = best.value;
            heap.change_value(x, best.value);
        };
        ClusterTree tree;
        tree.nodes.resize(ids);
        std::uint64_t rescans = 0;
        const double infinity = std::numeric_limits<double>::infinity();
        for (std::size_t k = 0; k + 1 < n; ++k) {
            std::uint32_t x = heap.min_key();
            for (std::size_t attempt = 0; neighbor[x] == detail::no_cluster || !active.alive(neighbor[x]); ++attempt) {
                if (attempt == ids) detail::check_candidate({}, d.name());
                nearest_below(x);
                ++rescans;
                x = heap.min_key();
            }
            const std::uint32_t y = neighbor[x];
            const double dist = heap.min_value();
            if (!(dist < infinity)) detail::check_candidate({}, d.name());
            const auto merged = static_cast<std::uint32_t>(n + k);
            tree.nodes[merged] = {std::min(x, y), std::max(x, y), dist};
            heap.change_value(x, infinity);
            heap.change_value(y, infinity);
            active.remove(x);
            active.remove(y);
            active.append(merged);
            d.merge_as(x, y, merged, active);
            if (k + 2 < n) {
                nearest_below(merged);
                ++rescans;
            }
        }
        if (config.stats) {
            config.stats->best_match_queries += rescans;
            config.stats->merges += n - 1;
        }
        return tree;
    }
};

} // namespace agglo
