#pragma once
// The strict total order on candidate pairs that makes the greedy result unique under ties.

#include <cstdint>
#include <limits>

namespace agglo {

/// A candidate merge seen from one cluster: the dissimilarity to the other cluster and the other's
/// smallest element index, which names it (clusters are disjoint). (d, partner_min) in
/// lexicographic order orders the pairs of a fixed query cluster as the global pair order below
/// does, so "best match" and "global best pair" agree (DESIGN.md, "The strict pair order
/// (ties)").
template <class Scalar>
struct Candidate {
    Scalar d = std::numeric_limits<Scalar>::infinity();
    std::uint32_t partner_min = std::numeric_limits<std::uint32_t>::max();
    std::uint32_t partner = std::numeric_limits<std::uint32_t>::max(); ///< cluster id, not ordered

    [[nodiscard]] bool found() const { return partner != std::numeric_limits<std::uint32_t>::max(); }
    /// Strictly better in the pair order. d is compared with <, so +inf (overflowed) values still
    /// order by index; NaN never reaches here (inputs are validated, summaries stay finite).
    [[nodiscard]] bool better_than(Scalar other_d, std::uint32_t other_min) const {
        return d < other_d || (d == other_d && partner_min < other_min);
    }
    [[nodiscard]] bool better_than(const Candidate& o) const { return better_than(o.d, o.partner_min); }
};

/// Global key of the pair {A, B}: (d, min(minA, minB), max(minA, minB)). The greedy algorithm
/// merges the pair with the smallest key; all builders use this one comparison.
template <class Scalar>
struct PairKey {
    Scalar d;
    std::uint32_t lo;
    std::uint32_t hi;

    static PairKey of(Scalar d, std::uint32_t min_a, std::uint32_t min_b) {
        return min_a < min_b ? PairKey{d, min_a, min_b} : PairKey{d, min_b, min_a};
    }
    [[nodiscard]] friend bool operator<(const PairKey& a, const PairKey& b) {
        if (a.d != b.d) return a.d < b.d;
        if (a.lo != b.lo) return a.lo < b.lo;
        return a.hi < b.hi;
    }
};

} // namespace agglo
