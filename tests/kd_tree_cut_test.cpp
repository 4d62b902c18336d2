// The helpers of the k-d tree's median cuts: ordered_bits against the floating-point order, and
// select_nth against a sort.

#include "generators.hpp"

#include <agglo/core/float.hpp>
#include <agglo/core/select.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

TEST_CASE("kd_tree: ordered_bits orders keys as they compare and inverts exactly") {
    auto check = [](auto type_tag) {
        using T = decltype(type_tag);
        using L = std::numeric_limits<T>;
        std::vector<T> values = {-L::infinity(), -L::max(),       T(-1),    -L::min(), -L::denorm_min(),    T(-0.0),
                                 T(0.0),         L::denorm_min(), L::min(), T(1),      T(1) + L::epsilon(), L::max(),
                                 L::infinity()};
        agglo::test::Rng rng(7);
        for (int i = 0; i < 500; ++i)
            values.push_back(
                T(std::ldexp(rng.uniform() - 0.5, rng.integer(L::min_exponent - 10, L::max_exponent - 1))));
        std::size_t wrong_order = 0;
        for (T a : values) {
            const T back = agglo::from_ordered_bits<T>(agglo::ordered_bits(a));
            CHECK(back == a);
            CHECK(std::signbit(back) == (a < 0)); // -0.0 comes back as +0.0
            for (T b : values)
                wrong_order += (agglo::ordered_bits(a) < agglo::ordered_bits(b)) != (a < b) ||
                               (agglo::ordered_bits(a) == agglo::ordered_bits(b)) != (a == b);
        }
        CHECK(wrong_order == 0);
    };
    check(0.0f);
    check(0.0);
}

TEST_CASE("kd_tree: select_nth partitions as std::nth_element, runs and equal keys included") {
    agglo::test::Rng rng(11);
    auto check = [&](std::vector<std::uint64_t> values, const std::string& what) {
        std::vector<std::uint64_t> sorted = values;
        std::sort(sorted.begin(), sorted.end());
        for (std::size_t nth : {std::size_t(0), values.size() / 2, values.size() / 3, values.size() - 1}) {
            if (nth >= values.size()) continue;
            std::vector<std::uint64_t> v = values;
            agglo::select_nth(v.data(), v.data() + nth, v.data() + v.size(), std::less<>{});
            INFO(what << ", n = " << v.size() << ", nth = " << nth);
            CHECK(v[nth] == sorted[nth]);
            CHECK(std::all_of(v.begin(), v.begin() + std::ptrdiff_t(nth), [&](auto x) { return x <= v[nth]; }));
            CHECK(std::all_of(v.begin() + std::ptrdiff_t(nth), v.end(), [&](auto x) { return x >= v[nth]; }));
            std::sort(v.begin(), v.end());
            CHECK(v == sorted); // a permutation of the input
        }
    };
    for (std::size_t n : {1, 2, 5, 9, 10, 31, 129, 130, 1000, 4097}) {
        std::vector<std::uint64_t> random(n), ascending(n), descending(n), runs(n), equal(n, 42), organ(n);
        for (std::size_t i = 0; i < n; ++i) {
            random[i] = rng.next();
            ascending[i] = i;
            descending[i] = n - i;
            runs[i] = (i / 37) * 1000 + rng.below(3);
            organ[i] = std::min(i, n - i);
        }
        check(random, "random");
        check(ascending, "ascending");
        check(descending, "descending");
        check(runs, "runs of near-equal keys");
        check(equal, "all equal (the fallback)");
        check(organ, "organ pipe");
    }
}
