#pragma once
// Every metric of scipy.spatial.distance.pdist (SciPy 1.10): the condensed distance matrix of
// the rows of a point table, as the matrix linkage builders take it.

#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/point_table.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace agglo {

/// The canonical metric names of SciPy 1.10's _METRIC_INFOS (kulsinski included, deprecated
/// there but still accepted).
enum class PdistMetric {
    braycurtis,
    canberra,
    chebyshev,
    cityblock,
    correlation,
    cosine,
    dice,
    euclidean,
    hamming,
    jaccard,
    jensenshannon,
    kulczynski1,
    kulsinski,
    mahalanobis,
    minkowski,
    rogerstanimoto,
    russellrao,
    seuclidean,
    sokalmichener,
    sokalsneath,
    sqeuclidean,
    yule,
};

/// The parameters pdist takes as keyword arguments. Absent ones take SciPy's defaults where
/// the engine can compute them (p = 2, no weights; hamming's weights are then all 1); V and VI
/// have data-dependent defaults (np.var(X, axis=0, ddof=1) and inv(cov(X.T)).T), which the
/// caller computes (the Python module does it with NumPy, as SciPy does) and must pass.
struct PdistOptions {
    std::optional<double> p;               ///< minkowski's exponent, > 0 (inf: chebyshev)
    std::optional<std::vector<double>> w;  ///< one non-negative weight per coordinate
    std::optional<std::vector<double>> V;  ///< seuclidean: one variance per coordinate
    std::optional<std::vector<double>> VI; ///< mahalanobis: D x D inverse covariance, row-major
};

/// Every name SciPy's _METRIC_ALIAS accepts (lower case, aliases included) with its metric.
[[nodiscard]] const std::vector<std::pair<std::string, PdistMetric>>& pdist_metric_aliases();

/// The metric of `name`, looked up lower-cased in pdist_metric_aliases() as pdist does;
/// InputError "Unknown Distance Metric: name" (SciPy's message) otherwise.
[[nodiscard]] PdistMetric parse_pdist_metric(std::string_view name);

/// SciPy's canonical name of `metric`.
[[nodiscard]] std::string_view pdist_metric_name(PdistMetric metric);

/// pdist(X, metric, **options) for the rows of `points`: entry condensed_index(n, i, j) is
/// d(row i, row j). Each metric follows the operation order of SciPy 1.10's C kernels
/// (distance_metrics.h; distance_impl.h as Debian's x86-64 binary evaluates it, with sums in
/// two SSE2 lanes), so the unweighted metrics give pdist's bits; the weighted metrics
/// that SciPy evaluates in Python with NumPy's pairwise sums (cosine, correlation, jaccard and
/// the boolean ones with w) and correlation's row means (pairwise summation, replicated) agree
/// to rounding. Boolean metrics read a coordinate as true when it is non-zero (NaN included),
/// as SciPy's conversion to bool does. Non-finite coordinates are not refused: they give what
/// pdist gives (NaN, inf, or for chebyshev an ignored NaN). O(n^2 D) time (mahalanobis
/// O(n^2 D^2)), n (n - 1) / 2 doubles; rows in parallel in the caller's task arena, the same
/// bits for every thread count. InputError for a parameter the metric does not take, a
/// missing V or VI, a wrong parameter length, a negative weight or p <= 0.
[[nodiscard]] CondensedMatrix pdist(const PointTable& points, PdistMetric metric, const PdistOptions& options = {});
/// The same from rows in a caller's buffer (a NumPy array), read in place.
[[nodiscard]] CondensedMatrix pdist(PointRows<double> points, PdistMetric metric, const PdistOptions& options = {});

/// The same with the metric given by name (parse_pdist_metric).
[[nodiscard]] CondensedMatrix pdist(const PointTable& points, std::string_view metric,
                                    const PdistOptions& options = {});

} // namespace agglo
