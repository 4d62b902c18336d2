#pragma once
// Two doubles operated on lane by lane, for the scans that keep several independent sums.

#include <cstring>

namespace agglo {

#if (defined(__GNUC__) || defined(__clang__)) && !defined(AGGLO_SCALAR_LANES)
/// Two doubles in one vector register (SSE2, NEON) through GCC's and Clang's vector extension:
/// GCC vectorises a loop of eight independent sums of squares poorly by itself (about 1.7x
/// slower than this). Each lane's +, - and * are the scalar IEEE operations, so every lane
/// rounds as the scalar code does (the engine compiles with -ffp-contract=off: no fused
/// multiply-add).
using DoublePair = double __attribute__((vector_size(2 * sizeof(double))));
#else
/// Two doubles operated on lane by lane: the portable form of the vector type, the same bits.
struct DoublePair {
    double lane[2];
    double operator[](int j) const { return lane[j]; }
    friend DoublePair operator+(DoublePair a, DoublePair b) { return {{a.lane[0] + b.lane[0], a.lane[1] + b.lane[1]}}; }
    friend DoublePair operator-(DoublePair a, DoublePair b) { return {{a.lane[0] - b.lane[0], a.lane[1] - b.lane[1]}}; }
    friend DoublePair operator*(DoublePair a, DoublePair b) { return {{a.lane[0] * b.lane[0], a.lane[1] * b.lane[1]}}; }
    DoublePair& operator+=(DoublePair b) { return *this = *this + b; }
};
#endif

#if (defined(__GNUC__) || defined(__clang__)) && !defined(AGGLO_SCALAR_LANES)
/// Lane by lane, b where a < b, else a (std::max's choice).
[[nodiscard]] inline DoublePair max_lanes(DoublePair a, DoublePair b) { return a < b ? b : a; }
#else
[[nodiscard]] inline DoublePair max_lanes(DoublePair a, DoublePair b) {
    return {{a.lane[0] < b.lane[0] ? b.lane[0] : a.lane[0], a.lane[1] < b.lane[1] ? b.lane[1] : a.lane[1]}};
}
#endif

/// The pair at p[0], p[1] (no alignment needed).
[[nodiscard]] inline DoublePair load_pair(const double* p) {
    DoublePair v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
/// The floats at p[0], p[1], widened to double.
[[nodiscard]] inline DoublePair load_pair(const float* p) {
    const double wide[2] = {double(p[0]), double(p[1])};
    return load_pair(wide);
}
/// x in both lanes.
[[nodiscard]] inline DoublePair both_lanes(double x) {
    DoublePair v;
    const double lanes[2] = {x, x};
    std::memcpy(&v, lanes, sizeof v);
    return v;
}

} // namespace agglo
