#pragma once
// pdist's boolean metrics: the rows converted to booleans as SciPy converts X, the counts of
// distance_impl.h's boolean kernels, and each metric's formula over them, unweighted (C, bit
// for bit) and weighted (distance.py, to rounding).

#include "pdist_kernels.hpp"

#include <agglo/core/error.hpp>
#include <agglo/core/pdist.hpp>
#include <agglo/core/point_table.hpp>

#include <cstdint>
#include <vector>

namespace agglo::detail {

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

} // namespace agglo::detail
