// DoublePair (core/lanes.hpp), the scans' two-lane arithmetic: each lane rounds as the scalar
// code does. Compiled twice, with the vector extension (agglo_tests) and with the portable struct
// (agglo_scalar_lanes_tests, AGGLO_SCALAR_LANES).

#include <agglo/core/lanes.hpp>
#include <agglo/core/random.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

TEST_CASE("lanes: two-lane sums of squares equal the scalar sums bit for bit") {
    agglo::SplitMix64 rng(7);
    const double special[] = {0.0, -0.0, 1e-310, -1e308, std::numeric_limits<double>::infinity()};
    for (int trial = 0; trial < 200; ++trial) {
        const std::size_t dim = 1 + rng.below(40);
        std::vector<double> a(dim), rows(2 * dim);
        for (double& v : a) v = (rng.uniform() - 0.5) * std::ldexp(1.0, int(rng.below(200)) - 100);
        for (double& v : rows) v = (rng.uniform() - 0.5) * std::ldexp(1.0, int(rng.below(200)) - 100);
        if (trial % 10 == 0) rows[rng.below(rows.size())] = special[rng.below(5)];
        // Lanes side by side: coordinate k of lane j at rows[2 k + j].
        agglo::DoublePair sum = agglo::both_lanes(0.0);
        double scalar[2] = {0.0, 0.0};
        for (std::size_t k = 0; k < dim; ++k) {
            const agglo::DoublePair diff = agglo::both_lanes(a[k]) - agglo::load_pair(&rows[2 * k]);
            sum += diff * diff;
            for (std::size_t j = 0; j < 2; ++j) {
                const double d = a[k] - rows[2 * k + j];
                scalar[j] = scalar[j] + d * d;
            }
        }
        CAPTURE(trial);
        for (int j = 0; j < 2; ++j)
            CHECK(std::bit_cast<std::uint64_t>(double(sum[j])) == std::bit_cast<std::uint64_t>(scalar[j]));
    }
}

TEST_CASE("lanes: max_lanes picks as std::max does, lane by lane") {
    const double values[] = {0.0, -0.0, 1e-310, -2.5, 3.0, 1e308, -std::numeric_limits<double>::infinity()};
    for (const double a0 : values)
        for (const double b0 : values)
            for (const double a1 : values) {
                const double b1 = -a1;
                const double as[2] = {a0, a1}, bs[2] = {b0, b1};
                const agglo::DoublePair m = agglo::max_lanes(agglo::load_pair(as), agglo::load_pair(bs));
                CHECK(std::bit_cast<std::uint64_t>(double(m[0])) == std::bit_cast<std::uint64_t>(std::max(a0, b0)));
                CHECK(std::bit_cast<std::uint64_t>(double(m[1])) == std::bit_cast<std::uint64_t>(std::max(a1, b1)));
            }
}

TEST_CASE("lanes: load_pair widens floats exactly") {
    const float values[] = {0.0f, -0.0f, 1e-40f, -3.25f, 3.4e38f, 0.1f};
    for (const float a : values)
        for (const float b : values) {
            const float pair[2] = {a, b};
            const agglo::DoublePair v = agglo::load_pair(pair);
            CHECK(std::bit_cast<std::uint64_t>(double(v[0])) == std::bit_cast<std::uint64_t>(double(a)));
            CHECK(std::bit_cast<std::uint64_t>(double(v[1])) == std::bit_cast<std::uint64_t>(double(b)));
        }
}
