// pdist's metrics. Every kernel below is one metric's formula with SciPy 1.10's operation order
// (scipy/spatial/src/distance_impl.h and distance_metrics.h for the C ones, distance.py for the
// weighted ones SciPy evaluates in Python), so that the bits agree: the order of a
// floating-point sum is part of the result. The sums of _distance_wrap (distance_impl.h) are
// in the order of the binary Debian ships, whose compiler vectorised them in two SSE2 lanes
// (lane_sum) and turned divisions by loop invariants into products with their reciprocals
// (found by disassembly and checked against pdist), not in the source's order. The
// loop over the pairs is written once (fill) and instantiated per kernel, so no metric switch
// runs inside it.

#include <agglo/core/error.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/core/pdist.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <string>

namespace agglo {

namespace {

/// The rows of the table, which every kernel reads: row i is x[i * dim .. + dim).
struct Rows {
    const double* x = nullptr;
    std::size_t dim = 0;
    [[nodiscard]] const double* row(std::size_t i) const { return x + i * dim; }
};

/// The rows as booleans (non-zero, NaN included, is true: NumPy's astype(bool)), what SciPy's
/// boolean metrics convert X to.
struct BoolRows {
    std::vector<unsigned char> x;
    std::size_t dim = 0;
    [[nodiscard]] const unsigned char* row(std::size_t i) const { return x.data() + i * dim; }
};

BoolRows to_bool(PointRows<double> points) {
    BoolRows rows{std::vector<unsigned char>(points.values.size()), points.dimension};
    for (std::size_t k = 0; k < points.values.size(); ++k) rows.x[k] = points.values[k] != 0.0 ? 1 : 0;
    return rows;
}

/// Runs kernel(i, j) for every pair i < j into pdist's order. make_kernel() gives each chunk
/// its own kernel, so a kernel may keep scratch space (mahalanobis). Row i costs n - 1 - i
/// pairs: small chunks keep the triangle balanced. Each entry is written by one task from its
/// own inputs, so the bits do not depend on the schedule.
template <class MakeKernel>
CondensedMatrix fill(std::size_t n, MakeKernel&& make_kernel) {
    check_condensed_fits(n);
    CondensedMatrix matrix{n, std::vector<double>(n < 2 ? 0 : condensed_size(n))};
    if (n < 2) return matrix;
    parallel::for_chunks(0, n - 1, parallel::Schedule{16}, [&](std::size_t first, std::size_t last) {
        auto kernel = make_kernel();
        for (std::size_t i = first; i < last; ++i) {
            double* out = &matrix.values[condensed_index(n, i, i + 1)];
            for (std::size_t j = i + 1; j < n; ++j) *out++ = kernel(i, j);
        }
    });
    return matrix;
}

/// fill with Weighted{rows, w} where there are weights, Plain{rows} otherwise: the metrics whose
/// weighted form is a kernel of its own.
template <class Plain, class Weighted>
CondensedMatrix fill_weighted_or_not(std::size_t n, const Rows& rows, const double* w) {
    if (w) return fill(n, [&] { return Weighted{rows, w}; });
    return fill(n, [&] { return Plain{rows}; });
}

/// term(0) + ... + term(n - 1) in the order of a reduction loop of distance_impl.h as SciPy's
/// x86-64 build runs it: two SSE2 lanes, one over the even and one over the odd terms of the
/// largest even prefix, then even + odd, then the last term when n is odd.
template <class Term>
inline double lane_sum(std::size_t n, Term&& term) {
    double even = 0.0, odd = 0.0;
    const std::size_t pairs = n - n % 2;
    for (std::size_t k = 0; k < pairs; k += 2) {
        even += term(k);
        odd += term(k + 1);
    }
    double s = even + odd;
    if (pairs < n) s += term(pairs);
    return s;
}

/// std::max as distance_metrics.h reduces chebyshev: (a < b) ? b : a, which keeps a when b is
/// NaN, so a NaN coordinate difference is skipped as SciPy skips it.
inline double max_keep(double a, double b) { return a < b ? b : a; }

// --- The kernels of _distance_pybind (distance_metrics.h): map(x = row j, y = row i) summed
// in coordinate order. The differences are taken as |x - y|, whose bits do not depend on the
// order of x and y.

struct Braycurtis : Rows {
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double diff = 0, sum = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            diff = diff + std::abs(v[k] - u[k]);
            sum = sum + std::abs(v[k] + u[k]);
        }
        return diff / sum;
    }
};

struct WeightedBraycurtis : Rows {
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double diff = 0, sum = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            diff = diff + w[k] * std::abs(v[k] - u[k]);
            sum = sum + w[k] * std::abs(v[k] + u[k]);
        }
        return diff / sum;
    }
};

struct Canberra : Rows {
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const double num = std::abs(v[k] - u[k]), denom = std::abs(v[k]) + std::abs(u[k]);
            s += num / (denom + double(denom == 0)); // SciPy's branchless 0 / 0 -> 0
        }
        return s;
    }
};

struct WeightedCanberra : Rows {
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const double num = w[k] * std::abs(v[k] - u[k]), denom = std::abs(v[k]) + std::abs(u[k]);
            s += num / (denom + double(denom == 0));
        }
        return s;
    }
};

struct Chebyshev : Rows {
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double d = 0;
        for (std::size_t k = 0; k < dim; ++k) d = max_keep(d, std::abs(v[k] - u[k]));
        return d;
    }
};

struct WeightedChebyshev : Rows {
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double d = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const double diff = std::abs(v[k] - u[k]);
            if (w[k] > 0 && diff > d) d = diff;
        }
        return d;
    }
};

struct Cityblock : Rows {
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) s += std::abs(v[k] - u[k]);
        return s;
    }
};

struct WeightedCityblock : Rows {
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) s += w[k] * std::abs(v[k] - u[k]);
        return s;
    }
};

struct Euclidean : Rows {
    double operator()(std::size_t i, std::size_t j) const { return pdist_euclidean(row(i), row(j), dim); }
};

struct WeightedEuclidean : Rows {
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const double diff = std::abs(v[k] - u[k]);
            s += w[k] * (diff * diff);
        }
        return std::sqrt(s);
    }
};

struct Sqeuclidean : Rows {
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const double diff = v[k] - u[k];
            s += diff * diff;
        }
        return s;
    }
};

struct WeightedSqeuclidean : Rows {
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const double diff = v[k] - u[k];
            s += w[k] * diff * diff;
        }
        return s;
    }
};

struct Minkowski : Rows {
    double p, inverse_p; // SciPy's invp = 1.0 / p, computed once
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) s += std::pow(std::abs(v[k] - u[k]), p);
        return std::pow(s, inverse_p);
    }
};

struct WeightedMinkowski : Rows {
    double p, inverse_p;
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) s += w[k] * std::pow(std::abs(v[k] - u[k]), p);
        return std::pow(s, inverse_p);
    }
};

// --- The kernels of _distance_wrap (distance_impl.h): u = row i, v = row j.

struct Cosine : Rows {
    const double* norms; // _row_norms: sqrt of the squares summed in order
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        const double dot = lane_sum(dim, [&](std::size_t k) { return u[k] * v[k]; });
        double cosine = dot / (norms[i] * norms[j]);
        if (std::abs(cosine) > 1.) cosine = std::copysign(1, cosine); // SciPy's clip of rounding error
        return 1. - cosine;
    }
};

std::vector<double> row_norms(const Rows& rows, std::size_t n) {
    std::vector<double> norms(n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const double* x = rows.row(i);
        norms[i] = std::sqrt(lane_sum(rows.dim, [&](std::size_t k) { return x[k] * x[k]; }));
    }
    return norms;
}

/// NumPy's pairwise summation (DOUBLE_pairwise_sum, numpy/core/src/umath/loops_utils.h.src):
/// what X.mean(axis=1) sums a contiguous row with, so correlation's centring gives NumPy's
/// bits. Eight accumulators per block of at most 128, halves beyond.
double numpy_pairwise_sum(const double* a, std::size_t n) {
    if (n < 8) {
        double s = 0.;
        for (std::size_t k = 0; k < n; ++k) s += a[k];
        return s;
    }
    if (n <= 128) {
        double r[8];
        for (std::size_t k = 0; k < 8; ++k) r[k] = a[k];
        std::size_t k = 8;
        for (; k < n - (n % 8); k += 8)
            for (std::size_t m = 0; m < 8; ++m) r[m] += a[k + m];
        double s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; k < n; ++k) s += a[k];
        return s;
    }
    std::size_t half = n / 2;
    half -= half % 8;
    return numpy_pairwise_sum(a, half) + numpy_pairwise_sum(a + half, n - half);
}

struct Hamming : Rows {
    const double* w; // all 1 by default, as _validate_hamming_kwargs sets
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        const double s = lane_sum(dim, [&](std::size_t k) { return double(u[k] != v[k]) * w[k]; });
        return s / lane_sum(dim, [&](std::size_t k) { return w[k]; });
    }
};

struct Jaccard : Rows {
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        std::int64_t num = 0, denom = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const bool nonzero = u[k] != 0.0 || v[k] != 0.0;
            num += (u[k] != v[k]) && nonzero;
            denom += nonzero;
        }
        return denom == 0 ? 0.0 : double(num) / double(denom);
    }
};

struct Jensenshannon : Rows {
    double operator()(std::size_t i, std::size_t j) const {
        const double *p = row(i), *q = row(j);
        double s = 0.0, p_sum = 0.0, q_sum = 0.0;
        for (std::size_t k = 0; k < dim; ++k) {
            if (p[k] < 0.0 || q[k] < 0.0) return HUGE_VAL;
            p_sum += p[k];
            q_sum += q[k];
        }
        if (p_sum == 0.0 || q_sum == 0.0) return HUGE_VAL;
        // SciPy's binary divides by the loop-invariant sums as a product with their reciprocals.
        const double p_scale = 1.0 / p_sum, q_scale = 1.0 / q_sum;
        for (std::size_t k = 0; k < dim; ++k) {
            const double p_k = p_scale * p[k], q_k = q_scale * q[k], m_k = (p_k + q_k) / 2.0;
            if (p_k > 0.0) s += p_k * std::log(p_k / m_k);
            if (q_k > 0.0) s += q_k * std::log(q_k / m_k);
        }
        return std::sqrt(s / 2.0);
    }
};

struct Seuclidean : Rows {
    const double* var;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        return std::sqrt(lane_sum(dim, [&](std::size_t k) {
            const double d = u[k] - v[k];
            return (d * d) / var[k];
        }));
    }
};

/// Holds its own two D-vectors of scratch (one kernel per chunk): the difference and VI times it.
struct Mahalanobis : Rows {
    const double* vi;
    std::vector<double> delta, product;
    double operator()(std::size_t i, std::size_t j) {
        const double *u = row(i), *v = row(j);
        for (std::size_t k = 0; k < dim; ++k) delta[k] = u[k] - v[k];
        for (std::size_t r = 0; r < dim; ++r) {
            const double* vi_row = vi + r * dim;
            product[r] = lane_sum(dim, [&](std::size_t k) { return delta[k] * vi_row[k]; });
        }
        return std::sqrt(lane_sum(dim, [&](std::size_t k) { return delta[k] * product[k]; }));
    }
};

/// The counts of the boolean kernels of distance_impl.h over one pair, in npy_intp.
struct BoolCounts {
    std::int64_t ntt = 0, ntf = 0, nft = 0, ndiff = 0, n = 0;
};

/// The boolean rows as the kernels read them: a pointer into one shared copy.
struct BoolView {
    const unsigned char* x;
    std::size_t dim;
    [[nodiscard]] const unsigned char* row(std::size_t i) const { return x + i * dim; }
};

/// A boolean metric of distance_impl.h: the pair's counts (npy_intp there), then Formula.
template <class Formula>
struct BoolViewKernel : BoolView {
    double operator()(std::size_t i, std::size_t j) const {
        const unsigned char *u = row(i), *v = row(j);
        // Entries are 0 or 1, so x ^ 1 is !x: branch-free integer counts, which vectorise.
        std::size_t ntt = 0, ntf = 0, nft = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const unsigned x = u[k], y = v[k];
            ntt += x & y;
            ntf += x & (y ^ 1u);
            nft += (x ^ 1u) & y;
        }
        BoolCounts c;
        c.n = std::int64_t(dim);
        c.ntt = std::int64_t(ntt);
        c.ntf = std::int64_t(ntf);
        c.nft = std::int64_t(nft);
        c.ndiff = c.ntf + c.nft;
        return Formula{}(c);
    }
};

// The formulas, each as its *_distance_char function writes it.
struct DiceFormula {
    double operator()(const BoolCounts& c) const { return double(c.ndiff) / (2. * double(c.ntt) + double(c.ndiff)); }
};
struct Kulczynski1Formula {
    double operator()(const BoolCounts& c) const { return double(c.ntt) / double(c.ndiff); }
};
struct KulsinskiFormula {
    double operator()(const BoolCounts& c) const {
        return (double(c.ndiff) - double(c.ntt) + double(c.n)) / (double(c.ndiff) + double(c.n));
    }
};
struct RogerstanimotoFormula {
    double operator()(const BoolCounts& c) const { return (2. * double(c.ndiff)) / (double(c.n) + double(c.ndiff)); }
};
struct RussellraoFormula {
    // (n - ntt) / n with n invariant over the pairs: SciPy's binary multiplies by 1 / n.
    double operator()(const BoolCounts& c) const { return double(c.n - c.ntt) * (1.0 / double(c.n)); }
};
struct SokalmichenerFormula {
    double operator()(const BoolCounts& c) const { return (2. * double(c.ndiff)) / (double(c.ndiff) + double(c.n)); }
};
struct SokalsneathFormula {
    double operator()(const BoolCounts& c) const {
        return (2. * double(c.ndiff)) / (2. * double(c.ndiff) + double(c.ntt));
    }
};
struct YuleFormula {
    double operator()(const BoolCounts& c) const {
        const std::int64_t nff = c.n - c.ntt - c.ntf - c.nft;
        const double half_r = double(c.ntf) * double(c.nft);
        if (half_r == 0.0) return 0.0;
        return (2. * half_r) / (double(c.ntt) * double(nff) + half_r);
    }
};

// --- The weighted metrics SciPy evaluates in Python (distance.py's functions, called once per
// pair by _pdist_callable): NumPy sums these pairwise, here they are summed in order, so they
// agree to rounding rather than bit for bit.

/// _nbool_correspond_all with weights: the weight of the coordinates where (u, v) is each of
/// (F, F), (F, T), (T, F), (T, T).
struct WeightedCounts {
    double nff = 0, nft = 0, ntf = 0, ntt = 0, n = 0; ///< n: the sum of all weights
};

template <class Formula>
struct WeightedBoolKernel : BoolView {
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const unsigned char *u = row(i), *v = row(j);
        WeightedCounts c;
        for (std::size_t k = 0; k < dim; ++k) {
            (u[k] ? (v[k] ? c.ntt : c.ntf) : (v[k] ? c.nft : c.nff)) += w[k];
            c.n += w[k];
        }
        return Formula{}(c);
    }
};

struct WeightedDiceFormula {
    double operator()(const WeightedCounts& c) const { return (c.ntf + c.nft) / (2.0 * c.ntt + c.ntf + c.nft); }
};
struct WeightedKulczynski1Formula {
    double operator()(const WeightedCounts& c) const { return c.ntt / (c.ntf + c.nft); }
};
struct WeightedKulsinskiFormula {
    double operator()(const WeightedCounts& c) const { return (c.ntf + c.nft - c.ntt + c.n) / (c.ntf + c.nft + c.n); }
};
struct WeightedRogerstanimotoFormula { // sokalmichener's weighted formula too
    double operator()(const WeightedCounts& c) const {
        return 2.0 * (c.ntf + c.nft) / (c.ntt + c.nff + 2.0 * (c.ntf + c.nft));
    }
};
struct WeightedRussellraoFormula {
    double operator()(const WeightedCounts& c) const { return (c.n - c.ntt) / c.n; }
};
struct WeightedSokalsneathFormula {
    double operator()(const WeightedCounts& c) const {
        const double denom = c.ntt + 2.0 * (c.ntf + c.nft);
        if (denom == 0)
            throw InputError("Sokal-Sneath dissimilarity is not defined for vectors that are entirely false.");
        return 2.0 * (c.ntf + c.nft) / denom;
    }
};
struct WeightedYuleFormula {
    double operator()(const WeightedCounts& c) const {
        const double half_r = c.ntf * c.nft;
        if (half_r == 0) return 0.0;
        return 2.0 * half_r / (c.ntt * c.nff + half_r);
    }
};

struct WeightedJaccard : Rows {
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double a = 0, b = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const bool nonzero = u[k] != 0 || v[k] != 0;
            if (nonzero) b += w[k];
            if (nonzero && u[k] != v[k]) a += w[k];
        }
        return b != 0 ? a / b : 0.0;
    }
};

/// distance.py's correlation(u, v, w, centered) (cosine is the uncentred one, clamped to
/// [0, 2] by Python's max(0, min(d, 2.0)), which maps NaN to 0).
template <bool Centered>
struct WeightedCorrelation : Rows {
    const double* w;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double w_sum = 0, u_mean = 0, v_mean = 0;
        for (std::size_t k = 0; k < dim; ++k) w_sum += w[k];
        if constexpr (Centered) {
            for (std::size_t k = 0; k < dim; ++k) u_mean += u[k] * w[k];
            for (std::size_t k = 0; k < dim; ++k) v_mean += v[k] * w[k];
            u_mean /= w_sum;
            v_mean /= w_sum;
        }
        double uv = 0, uu = 0, vv = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            const double a = u[k] - u_mean, b = v[k] - v_mean;
            uv += a * b * w[k];
            uu += a * a * w[k];
            vv += b * b * w[k];
        }
        const double dist = std::abs(1.0 - (uv / w_sum) / std::sqrt((uu / w_sum) * (vv / w_sum)));
        if constexpr (Centered) return dist;
        const double low = 2.0 < dist ? 2.0 : dist; // Python's min(dist, 2.0): dist unless 2.0 < dist
        return low > 0 ? low : 0.0;                 // Python's max(0, low): 0 unless low > 0
    }
};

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

bool is_boolean(PdistMetric metric) {
    switch (metric) {
    case PdistMetric::dice:
    case PdistMetric::kulczynski1:
    case PdistMetric::kulsinski:
    case PdistMetric::rogerstanimoto:
    case PdistMetric::russellrao:
    case PdistMetric::sokalmichener:
    case PdistMetric::sokalsneath:
    case PdistMetric::yule: return true;
    default: return false;
    }
}

CondensedMatrix unweighted_boolean(PdistMetric metric, std::size_t n, const BoolRows& rows) {
    const BoolView view{rows.x.data(), rows.dim};
    const auto run = [&]<class Formula>(Formula) { return fill(n, [&] { return BoolViewKernel<Formula>{view}; }); };
    switch (metric) {
    case PdistMetric::dice: return run(DiceFormula{});
    case PdistMetric::kulczynski1: return run(Kulczynski1Formula{});
    case PdistMetric::kulsinski: return run(KulsinskiFormula{});
    case PdistMetric::rogerstanimoto: return run(RogerstanimotoFormula{});
    case PdistMetric::russellrao: return run(RussellraoFormula{});
    case PdistMetric::sokalmichener: return run(SokalmichenerFormula{});
    case PdistMetric::sokalsneath: return run(SokalsneathFormula{});
    case PdistMetric::yule: return run(YuleFormula{});
    default: throw InternalError("unweighted_boolean: not a boolean metric");
    }
}

CondensedMatrix weighted_boolean(PdistMetric metric, std::size_t n, const BoolRows& rows, const double* w) {
    const BoolView view{rows.x.data(), rows.dim};
    const auto run = [&]<class Formula>(Formula) {
        return fill(n, [&] { return WeightedBoolKernel<Formula>{view, w}; });
    };
    switch (metric) {
    case PdistMetric::dice: return run(WeightedDiceFormula{});
    case PdistMetric::kulczynski1: return run(WeightedKulczynski1Formula{});
    case PdistMetric::kulsinski: return run(WeightedKulsinskiFormula{});
    case PdistMetric::rogerstanimoto:
    case PdistMetric::sokalmichener: return run(WeightedRogerstanimotoFormula{});
    case PdistMetric::russellrao: return run(WeightedRussellraoFormula{});
    case PdistMetric::sokalsneath: return run(WeightedSokalsneathFormula{});
    case PdistMetric::yule: return run(WeightedYuleFormula{});
    default: throw InternalError("weighted_boolean: not a boolean metric");
    }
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
    case M::braycurtis: return fill_weighted_or_not<Braycurtis, WeightedBraycurtis>(n, rows, w);
    case M::canberra: return fill_weighted_or_not<Canberra, WeightedCanberra>(n, rows, w);
    case M::chebyshev: return fill_weighted_or_not<Chebyshev, WeightedChebyshev>(n, rows, w);
    case M::cityblock: return fill_weighted_or_not<Cityblock, WeightedCityblock>(n, rows, w);
    case M::euclidean: return fill_weighted_or_not<Euclidean, WeightedEuclidean>(n, rows, w);
    case M::sqeuclidean: return fill_weighted_or_not<Sqeuclidean, WeightedSqeuclidean>(n, rows, w);
    case M::minkowski: {
        const double p = options.p.value_or(2.0);
        if (!(p > 0)) throw InputError("minkowski's p = " + std::to_string(p) + ": p must be greater than 0");
        // pdist_minkowski's own dispatch: p = 1, 2 and inf are cityblock, euclidean, chebyshev.
        if (p == 1.0) return pdist(points, M::cityblock, {std::nullopt, options.w, std::nullopt, std::nullopt});
        if (p == 2.0) return pdist(points, M::euclidean, {std::nullopt, options.w, std::nullopt, std::nullopt});
        if (std::isinf(p)) return pdist(points, M::chebyshev, {std::nullopt, options.w, std::nullopt, std::nullopt});
        if (w) return fill(n, [&] { return WeightedMinkowski{rows, p, 1.0 / p, w}; });
        return fill(n, [&] { return Minkowski{rows, p, 1.0 / p}; });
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
