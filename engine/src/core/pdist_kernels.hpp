#pragma once
// The kernels of pdist's numeric metrics and the one loop over the pairs (fill). Every kernel
// is one metric's formula with SciPy 1.10's operation order (scipy/spatial/src/distance_impl.h
// and distance_metrics.h for the C ones, distance.py for the weighted ones SciPy evaluates in
// Python), so that the bits agree: the order of a floating-point sum is part of the result.
// The sums of _distance_wrap (distance_impl.h) are in the order of the binary Debian ships,
// whose compiler vectorised them in two SSE2 lanes (lane_sum) and turned divisions by loop
// invariants into products with their reciprocals (found by disassembly and checked against
// pdist), not in the source's order.

#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/parallel.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace agglo::detail {

/// The rows of the table, which every kernel reads: row i is x[i * dim .. + dim).
struct Rows {
    const double* x = nullptr;
    std::size_t dim = 0;
    [[nodiscard]] const double* row(std::size_t i) const { return x + i * dim; }
};

/// A kernel that also computes `lanes` pairs at once: batch(i, j, out) sets out[l] to
/// kernel(i, j + l), bit for bit, for l < lanes.
template <class Kernel>
concept BatchKernel = requires(const Kernel& kernel, std::size_t i, double* out) {
    Kernel::lanes;
    kernel.batch(i, i, out);
};

/// Runs kernel(i, j) for every pair i < j into pdist's order, `lanes` pairs at a time where the
/// kernel has a batch. make_kernel() gives each chunk its own kernel, so a kernel may keep
/// scratch space (mahalanobis). Row i costs n - 1 - i pairs: small chunks keep the triangle
/// balanced. Each entry is written by one task from its own inputs, so the bits do not depend
/// on the schedule.
template <class MakeKernel>
CondensedMatrix fill(std::size_t n, MakeKernel&& make_kernel) {
    check_condensed_fits(n);
    CondensedMatrix matrix{n, std::vector<double>(n < 2 ? 0 : condensed_size(n))};
    if (n < 2) return matrix;
    parallel::for_chunks(0, n - 1, parallel::Schedule{16}, [&](std::size_t first, std::size_t last) {
        auto kernel = make_kernel();
        using Kernel = decltype(kernel);
        for (std::size_t i = first; i < last; ++i) {
            double* out = &matrix.values[condensed_index(n, i, i + 1)];
            std::size_t j = i + 1;
            if constexpr (BatchKernel<Kernel>)
                for (; j + Kernel::lanes <= n; j += Kernel::lanes, out += Kernel::lanes) kernel.batch(i, j, out);
            for (; j < n; ++j) *out++ = kernel(i, j);
        }
    });
    return matrix;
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
// order of x and y. A kernel over W weighs each term as weight(k, term): Weights multiply by
// w[k] where SciPy's weighted kernel does, NoWeights return the term, so the unweighted bits
// are the unweighted kernel's.

/// The weights w of a weighted kernel.
struct Weights {
    const double* w;
    [[nodiscard]] double operator()(std::size_t k, double term) const { return w[k] * term; }
};

/// No weights: each term as it is.
struct NoWeights {
    [[nodiscard]] double operator()(std::size_t, double term) const { return term; }
};

template <class W>
struct Braycurtis : Rows {
    W weight;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double diff = 0, sum = 0;
        for (std::size_t k = 0; k < dim; ++k) {
            diff = diff + weight(k, std::abs(v[k] - u[k]));
            sum = sum + weight(k, std::abs(v[k] + u[k]));
        }
        return diff / sum;
    }
};

/// The kernels that sum one term per coordinate in order, then finish the sum: Term gives
/// term(weight, k, u_k, v_k) and finish(s).
template <class W, class Term>
struct CoordinateSum : Rows {
    W weight;
    Term metric;
    double operator()(std::size_t i, std::size_t j) const {
        const double *u = row(i), *v = row(j);
        double s = 0;
        for (std::size_t k = 0; k < dim; ++k) s += metric.term(weight, k, u[k], v[k]);
        return metric.finish(s);
    }
    /// Eight pairs' sums side by side, each in coordinate order: independent additions in
    /// flight instead of one chain of dependent ones.
    static constexpr std::size_t lanes = 8;
    void batch(std::size_t i, std::size_t j, double* out) const {
        const double* u = row(i);
        const double* v[lanes];
        for (std::size_t l = 0; l < lanes; ++l) v[l] = row(j + l);
        double s[lanes] = {};
        for (std::size_t k = 0; k < dim; ++k)
            for (std::size_t l = 0; l < lanes; ++l) s[l] += metric.term(weight, k, u[k], v[l][k]);
        for (std::size_t l = 0; l < lanes; ++l) out[l] = metric.finish(s[l]);
    }
};

struct CanberraTerm {
    template <class W>
    double term(const W& weight, std::size_t k, double u, double v) const {
        const double num = weight(k, std::abs(v - u)), denom = std::abs(v) + std::abs(u);
        return num / (denom + double(denom == 0)); // SciPy's branchless 0 / 0 -> 0
    }
    double finish(double s) const { return s; }
};

struct CityblockTerm {
    template <class W>
    double term(const W& weight, std::size_t k, double u, double v) const {
        return weight(k, std::abs(v - u));
    }
    double finish(double s) const { return s; }
};

struct SqeuclideanTerm {
    template <class W>
    double term(const W& weight, std::size_t k, double u, double v) const {
        return weight(k, v - u) * (v - u);
    }
    double finish(double s) const { return s; }
};

struct MinkowskiTerm {
    double p, inverse_p; // SciPy's invp = 1.0 / p, computed once
    template <class W>
    double term(const W& weight, std::size_t k, double u, double v) const {
        return weight(k, std::pow(std::abs(v - u), p));
    }
    double finish(double s) const { return std::pow(s, inverse_p); }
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

struct Euclidean : Rows {
    double operator()(std::size_t i, std::size_t j) const { return pdist_euclidean(row(i), row(j), dim); }
    static constexpr std::size_t lanes = 8;
    void batch(std::size_t i, std::size_t j, double* out) const {
        const double* v[lanes];
        for (std::size_t l = 0; l < lanes; ++l) v[l] = row(j + l);
        double s[lanes] = {};
        add_squared_distances(row(i), v, 0, dim, s);
        for (std::size_t l = 0; l < lanes; ++l) out[l] = std::sqrt(s[l]);
    }
};

/// Weighted only: the unweighted kernel is pdist_euclidean, the one definition.
struct EuclideanTerm {
    template <class W>
    double term(const W& weight, std::size_t k, double u, double v) const {
        const double diff = std::abs(v - u);
        return weight(k, diff * diff);
    }
    double finish(double s) const { return std::sqrt(s); }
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

// --- The weighted metrics SciPy evaluates in Python (distance.py's functions, called once per
// pair by _pdist_callable): NumPy sums these pairwise, here they are summed in order, so they
// agree to rounding rather than bit for bit.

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

} // namespace agglo::detail
