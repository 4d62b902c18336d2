#pragma once

#include <agglo/core/build_stats.hpp>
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
template <class Rule>
class CentroidRows {
public:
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
    }

    [[nodiscard]] double operator()(std::uint32_t i, std::uint32_t j) const {
        const std::size_t a = row_of_[i], b = row_of_[j];
        if (double d; from_sums(a, b, d)) return d;
        return Rule::weight(count_[a], count_[b]) *
               squared_distance(&representative_[a * dim_], &representative_[b * dim_], dim_);
    }
    /// d(x, i) for scans, eight clusters at a time where it can (detail::BatchValue). A batch
    /// stops once every lane's d over the coordinates so far reaches the bound: the rest of a
    /// sum of squares cannot lower it (DESIGN.md, "SciPy's linkage, tie for tie").
    struct From {
        static constexpr std::size_t batch = 8;
        static constexpr std::size_t coordinates_per_check = 8;
        const CentroidRows* rows;
        std::uint32_t x;
        double operator()(std::uint32_t i) const { return (*rows)(x, i); }
        void operator()(const std::uint32_t* ids, double* out, double bound) const {
            const std::size_t dim = rows->dim_, row_x = rows->row_of_[x];
            const double* b[batch];
            double weight[batch];
            double sum[batch] = {};
            for (std::size_t j = 0; j < batch; ++j) {
                const std::size_t row = rows->row_of_[ids[j]];
                b[j] = &rows->representative_[row * dim];
                weight[j] = Rule::weight(rows->count_[row_x], rows->count_[row]);
            }
            const double* a = &rows->representative_[row_x * dim];
            for (std::size_t first = 0; first < dim; first += coordinates_per_check) {
                add_squared_distances(a, b, first, std::min(dim, first + coordinates_per_check), sum);
                bool below = false;
                for (std::size_t j = 0; j < batch; ++j) below |= weight[j] * sum[j] < bound;
                if (!below) break;
            }
            for (std::size_t j = 0; j < batch; ++j) out[j] = weight[j] * sum[j];
            if (Rule::exact_on_integers && rows->integer_sums_[row_x])
                for (std::size_t j = 0; j < batch; ++j) (void)rows->from_sums(row_x, rows->row_of_[ids[j]], out[j]);
        }
    };
    [[nodiscard]] From from(std::uint32_t x) const { return {this, x}; }

    /// Cluster `kept` becomes the union of `removed` and itself (the chain loop's merge).
    void merge(std::uint32_t removed, std::uint32_t kept, double, const ActiveList&) { merge_as(removed, kept, kept); }
    /// Cluster `merged` (new, or one of the two) becomes the union of a and b, in b's row.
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
    [[nodiscard]] static const char* name() { return Rule::name; }

private:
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
            d.merge_as(x, y, merged);
            active.remove(x);
            active.remove(y);
            active.append(merged);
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
