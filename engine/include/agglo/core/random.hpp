#pragma once
// The one random-number generator of the project: scenes, render jitter, schedule
// perturbation, tests and benchmarks.

#include <cstdint>

namespace agglo {

/// SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators", OOPSLA
/// 2014): 64 bits of state, integer arithmetic only, so a seed gives the same stream on every
/// platform and standard library (no std:: distributions). Not cryptographic; O(1) per draw; a
/// value type, one per thread.
class SplitMix64 {
public:
    explicit SplitMix64(std::uint64_t seed) : state_(seed) {}

    /// The output function: a bijective mix of 64 bits, usable alone as a hash of a counter.
    [[nodiscard]] static constexpr std::uint64_t mix(std::uint64_t z) {
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    std::uint64_t next() { return mix(state_ += increment); }
    /// Uniform in [0, 1): the top 53 bits scaled by 2^-53, exact in double.
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }
    /// Uniform in [0, 1): the top 24 bits scaled by 2^-24, exact in float.
    float uniform_float() { return unit_float(next()); }
    /// Uniform in [0, n) for n > 0 (modulo: a bias below 2^-40 for the n the project uses).
    std::uint64_t below(std::uint64_t n) { return next() % n; }
    /// Uniform in [lo, hi].
    int integer(int lo, int hi) { return lo + int(below(std::uint64_t(hi - lo + 1))); }

    /// [0, 1) from the top 24 of 64 bits, exact in float.
    [[nodiscard]] static constexpr float unit_float(std::uint64_t bits) { return float(bits >> 40) * 0x1.0p-24f; }

    /// The Weyl increment: the golden ratio in 64-bit fixed point.
    static constexpr std::uint64_t increment = 0x9e3779b97f4a7c15ull;

private:
    std::uint64_t state_;
};

} // namespace agglo
