#pragma once

#include <agglo/agglomerative/detail/linkage_core.hpp>
#include <agglo/agglomerative/detail/matrix_scan.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/point.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/dissimilarity/point_cluster_metric.hpp>

#include <array>
#include <limits>
#include <type_traits>
#include <vector>

namespace agglo {

namespace detail {

/// The clusters' summaries as a store of detail/linkage_core.hpp, for a point policy at a
/// dimension known only at run time: coordinate sums, representatives (the clamped centroid, or
/// the median linkage's midpoint) and counts, 2 n D + n doubles. d is computed on demand with
/// the policy's own steps (Rule: the policy at any dimension; only its per-coordinate rules
/// are used), so it equals the fixed-dimension policy's d bit for bit.
template <class Rule>
class CentroidRows {
public:
    /// InputError naming the observation and coordinate that is not finite or beyond the
    /// policy's range.
    CentroidRows(const PointTable& points, const parallel::Schedule& schedule)
            : schedule_(schedule), dim_(points.dimension), sum_(points.values.size()),
              representative_(points.values.size()), count_(points.rows(), 1.0) {
        for (std::size_t i = 0; i < points.rows(); ++i)
            validate_point(&points.values[i * dim_], dim_, i, Rule::max_exponent, Rule::name);
        for (std::size_t k = 0; k < sum_.size(); ++k)
            sum_[k] = representative_[k] = without_negative_zero(points.values[k]);
    }

    [[nodiscard]] double operator()(std::uint32_t i, std::uint32_t j) const {
        return Rule::weight(count_[i], count_[j]) *
               squared_distance(&representative_[i * dim_], &representative_[j * dim_], dim_);
    }
    /// d(x, i) for scans, four clusters at a time where it can (detail::BatchValue).
    struct From {
        static constexpr std::size_t batch = 8;
        const CentroidRows* rows;
        std::uint32_t x;
        double operator()(std::uint32_t i) const { return (*rows)(x, i); }
        void operator()(const std::uint32_t* ids, double* out) const {
            const double* b[batch];
            double squared[batch];
            for (std::size_t j = 0; j < batch; ++j) b[j] = &rows->representative_[ids[j] * rows->dim_];
            squared_distances(&rows->representative_[x * rows->dim_], b, rows->dim_, squared);
            for (std::size_t j = 0; j < batch; ++j)
                out[j] = Rule::weight(rows->count_[x], rows->count_[ids[j]]) * squared[j];
        }
    };
    [[nodiscard]] From from(std::uint32_t x) const { return {this, x}; }
    void merge(std::uint32_t removed, std::uint32_t kept, double, const ActiveList&) {
        const double count = count_[removed] + count_[kept];
        double *sum = &sum_[kept * dim_], *rep = &representative_[kept * dim_];
        const double *sum_removed = &sum_[removed * dim_], *rep_removed = &representative_[removed * dim_];
        for (std::size_t k = 0; k < dim_; ++k) {
            sum[k] += sum_removed[k];
            rep[k] = Rule::merged_coordinate(sum[k], count, rep_removed[k], rep[k]);
        }
        count_[kept] = count;
        count_[removed] = 0;
    }
    /// The distances from `kept` to the active clusters below it, computed in parallel.
    [[nodiscard]] const double* distances_to(std::uint32_t kept, const ActiveList& active) {
        to_kept_.resize(count_.size());
        parallel::for_chunks(0, active.slot_of(kept), schedule_, [&](std::size_t first, std::size_t last) {
            evaluate_active(active, first, last, no_cluster, from(kept),
                            [&](const std::uint32_t* ids, const double* values, std::size_t count) {
                                for (std::size_t j = 0; j < count; ++j) to_kept_[ids[j]] = values[j];
                            });
        });
        return to_kept_.data();
    }
    [[nodiscard]] static const char* name() { return Rule::name; }

private:
    parallel::Schedule schedule_;
    std::size_t dim_;
    std::vector<double> sum_;
    std::vector<double> representative_;
    std::vector<double> count_;
    std::vector<double> to_kept_;
};

} // namespace detail

/// Ward, centroid and median linkage on observation vectors of any dimension from the clusters'
/// summaries alone, with no distance matrix (Muellner 2011, as fastcluster's linkage_vector):
/// nearest-neighbour chains for reducible policies (Ward), the generic algorithm for the others.
/// Exact: the greedy tree of the policy's own d (Ward<P>, Centroid<P>, Median<P>, computed with
/// their steps, so on tie-free input it is the naive builder's tree bit for bit); ties go to the
/// chain's previous link, then to the lowest index. O(n^2 D) time for chains and typically for
/// the generic algorithm (O(n^3 D) at worst); O(n D) memory. Each scan runs in parallel in the
/// caller's task arena, the same answer for every thread count; reentrant.
struct CentroidLinkageBuilder {
    using Config = MatrixBuilderConfig;

    /// Policy is Ward, Centroid or Median (any template over a point type deriving from
    /// PointClusterMetric); `points` holds at least one observation.
    template <template <class> class Policy>
    [[nodiscard]] static ClusterTree build(const PointTable& points, const Config& config = {}) {
        using Rule = Policy<std::array<double, 1>>;
        static_assert(std::is_base_of_v<PointClusterMetric<std::array<double, 1>, Rule>, Rule>,
                      "the centroid linkage builder takes a policy of centroids or midpoints");
        check_shape(points);
        const std::size_t n = points.rows();
        check_element_count(n);
        detail::CentroidRows<Rule> store(points, config.schedule);
        if (n == 1) return ClusterTree{{ClusterNode{}}};
        if constexpr (Rule::reducible)
            return detail::tree_of_sorted_merges(n, detail::nn_chain_merges(store, n, config));
        else return detail::generic_tree(store, n, config);
    }
};

} // namespace agglo
