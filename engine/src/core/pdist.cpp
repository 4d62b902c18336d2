// pdist's metrics: the checks of their parameters and one branch per metric to its kernel
// (pdist_kernels.hpp, pdist_boolean.hpp), so no metric switch runs inside the loop over the
// pairs.

#include "pdist_boolean.hpp"
#include "pdist_kernels.hpp"

#include <agglo/core/error.hpp>
#include <agglo/core/pdist.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

namespace agglo {

namespace {

using namespace detail;

/// fill with the CoordinateSum of `term`, weighted by w where there are weights.
template <class Term>
CondensedMatrix fill_sum(std::size_t n, const Rows& rows, const double* w, const Term& term = {}) {
    if (w) return fill(n, [&] { return CoordinateSum<Weights, Term>{rows, {w}, term}; });
    return fill(n, [&] { return CoordinateSum<NoWeights, Term>{rows, {}, term}; });
}

/// fill with Weighted{rows, w} where there are weights, Plain{rows} otherwise: the metrics whose
/// weighted form is a kernel of its own.
template <class Plain, class Weighted>
CondensedMatrix fill_weighted_or_not(std::size_t n, const Rows& rows, const double* w) {
    if (w) return fill(n, [&] { return Weighted{rows, w}; });
    return fill(n, [&] { return Plain{rows}; });
}

/// Throws unless `values` has `expected` entries.
void check_length(const std::vector<double>& values, std::size_t expected, const char* what) {
    if (values.size() != expected)
        throw InputError(std::string(what) + " has " + std::to_string(values.size()) + " entries, expected " +
                         std::to_string(expected));
}

void check_weights(const std::vector<double>& w, std::size_t dim) {
    check_length(w, dim, "the weight vector w (one weight per coordinate)");
    for (std::size_t k = 0; k < w.size(); ++k)
        if (!(w[k] >= 0))
            throw InputError("weight w[" + std::to_string(k) + "] = " + std::to_string(w[k]) +
                             ": Input weights should be all non-negative");
}

bool takes_weights(PdistMetric metric) {
    return metric != PdistMetric::jensenshannon && metric != PdistMetric::mahalanobis &&
           metric != PdistMetric::seuclidean;
}

} // namespace

const std::vector<std::pair<std::string, PdistMetric>>& pdist_metric_aliases() {
    using M = PdistMetric;
    // SciPy 1.10's MetricInfo.aka sets, verbatim.
    static const std::vector<std::pair<std::string, PdistMetric>> aliases = {
        {"braycurtis", M::braycurtis},
        {"canberra", M::canberra},
        {"chebychev", M::chebyshev},
        {"chebyshev", M::chebyshev},
        {"cheby", M::chebyshev},
        {"cheb", M::chebyshev},
        {"ch", M::chebyshev},
        {"cityblock", M::cityblock},
        {"cblock", M::cityblock},
        {"cb", M::cityblock},
        {"c", M::cityblock},
        {"correlation", M::correlation},
        {"co", M::correlation},
        {"cosine", M::cosine},
        {"cos", M::cosine},
        {"dice", M::dice},
        {"euclidean", M::euclidean},
        {"euclid", M::euclidean},
        {"eu", M::euclidean},
        {"e", M::euclidean},
        {"matching", M::hamming},
        {"hamming", M::hamming},
        {"hamm", M::hamming},
        {"ha", M::hamming},
        {"h", M::hamming},
        {"jaccard", M::jaccard},
        {"jacc", M::jaccard},
        {"ja", M::jaccard},
        {"j", M::jaccard},
        {"jensenshannon", M::jensenshannon},
        {"js", M::jensenshannon},
        {"kulsinski", M::kulsinski},
        {"kulczynski1", M::kulczynski1},
        {"mahalanobis", M::mahalanobis},
        {"mahal", M::mahalanobis},
        {"mah", M::mahalanobis},
        {"minkowski", M::minkowski},
        {"mi", M::minkowski},
        {"m", M::minkowski},
        {"pnorm", M::minkowski},
        {"rogerstanimoto", M::rogerstanimoto},
        {"russellrao", M::russellrao},
        {"seuclidean", M::seuclidean},
        {"se", M::seuclidean},
        {"s", M::seuclidean},
        {"sokalmichener", M::sokalmichener},
        {"sokalsneath", M::sokalsneath},
        {"sqeuclidean", M::sqeuclidean},
        {"sqe", M::sqeuclidean},
        {"sqeuclid", M::sqeuclidean},
        {"yule", M::yule},
    };
    return aliases;
}

PdistMetric parse_pdist_metric(std::string_view name) {
    std::string lower(name);
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    for (const auto& [alias, metric] : pdist_metric_aliases())
        if (alias == lower) return metric;
    throw InputError("Unknown Distance Metric: " + lower);
}

std::string_view pdist_metric_name(PdistMetric metric) {
    static constexpr std::string_view names[] = {
        "braycurtis", "canberra",       "chebyshev",  "cityblock",     "correlation",   "cosine",      "dice",
        "euclidean",  "hamming",        "jaccard",    "jensenshannon", "kulczynski1",   "kulsinski",   "mahalanobis",
        "minkowski",  "rogerstanimoto", "russellrao", "seuclidean",    "sokalmichener", "sokalsneath", "sqeuclidean",
        "yule"};
    return names[static_cast<std::size_t>(metric)];
}

CondensedMatrix pdist(const PointTable& points, std::string_view metric, const PdistOptions& options) {
    return pdist(points, parse_pdist_metric(metric), options);
}

CondensedMatrix pdist(const PointTable& points, PdistMetric metric, const PdistOptions& options) {
    return pdist(rows_of(points), metric, options);
}

CondensedMatrix pdist(PointRows<double> points, PdistMetric metric, const PdistOptions& options) {
    using M = PdistMetric;
    check_shape(points);
    const std::size_t n = points.rows(), dim = points.dimension;
    const std::string name(pdist_metric_name(metric));
    if (options.p && metric != M::minkowski)
        throw InputError("metric '" + name + "' takes no parameter p (only minkowski does)");
    if (options.V && metric != M::seuclidean)
        throw InputError("metric '" + name + "' takes no variance vector V (only seuclidean does)");
    if (options.VI && metric != M::mahalanobis)
        throw InputError("metric '" + name + "' takes no inverse covariance VI (only mahalanobis does)");
    if (options.w && !takes_weights(metric)) throw InputError("metric '" + name + "' takes no weights w");
    if (options.w) check_weights(*options.w, dim);
    const double* w = options.w ? options.w->data() : nullptr;
    const Rows rows{points.values.data(), dim};

    // One branch per metric here, never inside fill's loop.
    switch (metric) {
    case M::braycurtis:
        if (w) return fill(n, [&] { return Braycurtis<Weights>{rows, {w}}; });
        return fill(n, [&] { return Braycurtis<NoWeights>{rows, {}}; });
    case M::canberra: return fill_sum<CanberraTerm>(n, rows, w);
    case M::chebyshev: return fill_weighted_or_not<Chebyshev, WeightedChebyshev>(n, rows, w);
    case M::cityblock: return fill_sum<CityblockTerm>(n, rows, w);
    case M::euclidean:
        if (w) return fill(n, [&] { return CoordinateSum<Weights, EuclideanTerm>{rows, {w}, {}}; });
        return fill(n, [&] { return Euclidean{rows}; });
    case M::sqeuclidean: return fill_sum<SqeuclideanTerm>(n, rows, w);
    case M::minkowski: {
        const double p = options.p.value_or(2.0);
        if (!(p > 0)) throw InputError("minkowski's p = " + std::to_string(p) + ": p must be greater than 0");
        // pdist_minkowski's own dispatch: p = 1, 2 and inf are cityblock, euclidean, chebyshev.
        if (p == 1.0) return pdist(points, M::cityblock, {std::nullopt, options.w, std::nullopt, std::nullopt});
        if (p == 2.0) return pdist(points, M::euclidean, {std::nullopt, options.w, std::nullopt, std::nullopt});
        if (std::isinf(p)) return pdist(points, M::chebyshev, {std::nullopt, options.w, std::nullopt, std::nullopt});
        return fill_sum(n, rows, w, MinkowskiTerm{p, 1.0 / p});
    }
    case M::cosine:
    case M::correlation: {
        if (w) {
            if (metric == M::cosine) return fill(n, [&] { return WeightedCorrelation<false>{rows, w}; });
            return fill(n, [&] { return WeightedCorrelation<true>{rows, w}; });
        }
        if (metric == M::cosine) {
            const std::vector<double> norms = row_norms(rows, n);
            return fill(n, [&] { return Cosine{rows, norms.data()}; });
        }
        // _correlation_pdist_wrap: X - X.mean(axis=1, keepdims=True), then cosine.
        std::vector<double> centred(points.values.begin(), points.values.end());
        for (std::size_t i = 0; i < n; ++i) {
            double* x = &centred[i * dim];
            const double mean = (0.0 + numpy_pairwise_sum(x, dim)) / double(dim);
            for (std::size_t k = 0; k < dim; ++k) x[k] -= mean;
        }
        const Rows centred_rows{centred.data(), dim};
        const std::vector<double> norms = row_norms(centred_rows, n);
        return fill(n, [&] { return Cosine{centred_rows, norms.data()}; });
    }
    case M::hamming: {
        const std::vector<double> ones(w ? 0 : dim, 1.0);
        const double* weights = w ? w : ones.data();
        return fill(n, [&] { return Hamming{rows, weights}; });
    }
    case M::jaccard: return fill_weighted_or_not<Jaccard, WeightedJaccard>(n, rows, w);
    case M::jensenshannon: return fill(n, [&] { return Jensenshannon{rows}; });
    case M::seuclidean: {
        if (!options.V)
            throw InputError("seuclidean needs the variance vector V (SciPy's default: np.var(X, axis=0, ddof=1))");
        check_length(*options.V, dim, "the variance vector V (one variance per coordinate)");
        const double* var = options.V->data();
        return fill(n, [&] { return Seuclidean{rows, var}; });
    }
    case M::mahalanobis: {
        if (!options.VI)
            throw InputError("mahalanobis needs the inverse covariance VI (SciPy's default: inv(cov(X.T)).T)");
        check_length(*options.VI, dim * dim, "the inverse covariance VI (D x D, row-major)");
        const double* vi = options.VI->data();
        return fill(n, [&] { return Mahalanobis{rows, vi, std::vector<double>(dim), std::vector<double>(dim)}; });
    }
    default: break;
    }
    if (!is_boolean(metric)) throw InternalError("pdist: metric without a kernel");
    const BoolRows bool_rows = to_bool(points);
    return w ? weighted_boolean(metric, n, bool_rows, w) : unweighted_boolean(metric, n, bool_rows);
}

} // namespace agglo
