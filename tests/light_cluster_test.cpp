// LightCluster, the light-tree metric: every agglomerative builder gives the naive greedy tree
// for omni and oriented, monochrome and RGB sets, extreme ones included; the k-d bound and the
// monotonicity hold as computed; omni sets keep no directions; bad lights are refused by name.

#include "builders.hpp"
#include "input_error.hpp"

#include <agglo/agglomerative/heap.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/naive.hpp>
#include <agglo/core/light.hpp>
#include <agglo/dissimilarity/light_cluster.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

using namespace agglo;
using agglo::test::all_light_sets;
using agglo::test::LightSet;
using agglo::test::make_lights;

namespace {

/// Every agglomerative builder against the naive greedy tree, on every light set kind.
template <class Light>
void check_builders_give_greedy_tree(std::uint64_t seed_base) {
    using D = LightCluster<Light>;
    int case_number = 0;
    for (const LightSet kind : all_light_sets)
        for (std::size_t n : {2, 3, 17, 90}) {
            const std::uint64_t seed = seed_base * 1000 + std::uint64_t(case_number++);
            if (test::quick_run() && case_number % 4 != 0) continue;
            const std::vector<Light> lights = make_lights<Light>(kind, n, seed);
            const std::span<const Light> span(lights);
            const std::string set_name = test::name(kind);
            CAPTURE(set_name);
            CAPTURE(n);
            CAPTURE(seed);
            const ClusterTree naive = NaiveBuilder::build<D>(span);
            CHECK(validate(naive, n).problem == "");
            for (const ClusterTree& tree :
                 {HeapBuilder::build<D>(span), LocallyOrderedBuilder::build<D>(span), test::parallel_build<D>(span, 1),
                  test::parallel_build<D>(span, 2, seed, 4), test::parallel_build<D>(span, 4, seed + 1, 4)}) {
                CHECK(identical(tree, naive));
                CHECK(to_linkage(tree) == to_linkage(naive));
            }
            for (std::size_t k = n; k < naive.nodes.size(); ++k) CHECK(std::isfinite(naive.nodes[k].height));
        }
}

/// Leaves and merged clusters of one light set: the summaries the bound tests query.
template <class Light>
std::vector<typename LightCluster<Light>::Summary> summaries(LightSet kind, std::uint64_t seed) {
    using D = LightCluster<Light>;
    const std::vector<Light> lights = make_lights<Light>(kind, 12, seed);
    std::vector<typename D::Summary> s;
    for (const Light& l : lights) s.push_back(D::leaf(l));
    s.push_back(D::merge(s[0], s[1]));
    s.push_back(D::merge(s[2], D::merge(s[3], s[4])));
    s.push_back(D::merge(s[5], s[6]));
    return s;
}

template <class Light>
void check_bound_and_monotonicity(std::uint64_t seed_base) {
    using D = LightCluster<Light>;
    int case_number = 0;
    for (const LightSet kind : all_light_sets) {
        const auto s = summaries<Light>(kind, seed_base * 100 + std::uint64_t(case_number++));
        const std::string set_name = test::name(kind);
        CAPTURE(set_name);
        // Every subset of 8 summaries as a k-d node, every summary as the query.
        const std::size_t m = 8;
        int violations = 0, single_mismatches = 0, decreases = 0;
        for (unsigned subset = 1; subset < (1u << m); ++subset) {
            typename D::NodeBound node{};
            bool first = true;
            for (std::size_t i = 0; i < m; ++i)
                if (subset >> i & 1u) {
                    node = first ? D::bound(s[s.size() - 1 - i]) : D::join(node, D::bound(s[s.size() - 1 - i]));
                    first = false;
                }
            for (const auto& q : s)
                for (std::size_t i = 0; i < m; ++i)
                    if (subset >> i & 1u) {
                        const double d = D::distance(q, s[s.size() - 1 - i]);
                        violations += !(D::lower_bound(q, node) <= d);
                        if (subset == (1u << i)) single_mismatches += D::lower_bound(q, node) != d;
                    }
        }
        for (const auto& a : s)
            for (const auto& b : s)
                for (const auto& c : s) decreases += D::distance(a, b) > D::distance(a, D::merge(b, c));
        CHECK(violations == 0);
        CHECK(single_mismatches == 0);
        CHECK(decreases == 0);
        for (const auto& a : s)
            for (const auto& b : s) CHECK(D::distance(a, b) == D::distance(b, a));
    }
}

} // namespace

TEST_CASE("light metric: every agglomerative builder gives the naive greedy tree, extreme sets included") {
    check_builders_give_greedy_tree<OmniLight<1>>(301);
    check_builders_give_greedy_tree<OmniLight<3>>(302);
    check_builders_give_greedy_tree<OrientedLight<1>>(303);
    check_builders_give_greedy_tree<OrientedLight<3>>(304);
}

TEST_CASE("light metric: the k-d bound is below d as computed, d non-decreasing and symmetric") {
    check_bound_and_monotonicity<OmniLight<3>>(305);
    check_bound_and_monotonicity<OrientedLight<3>>(306);
    check_bound_and_monotonicity<OrientedLight<1>>(307);
}

TEST_CASE("light metric: an omni set keeps no directions and gives the tree of equal cones") {
    // The same lights as oriented ones that all face one way: the cone term is 0 bit for bit.
    const auto omni = make_lights<OmniLight<3>>(LightSet::clumps, 400, 308);
    std::vector<OrientedLight<3>> oriented;
    for (const OmniLight<3>& l : omni) oriented.push_back({l.position, {0.2f, 0.4f, -0.8f}, l.intensity});
    const ClusterTree compact = LocallyOrderedBuilder::build<LightCluster<OmniLight<3>>>(omni);
    const ClusterTree full = LocallyOrderedBuilder::build<LightCluster<OrientedLight<3>>>(oriented);
    CHECK(bitwise_equal(compact, full));
    CHECK(LightCluster<OmniLight<3>>::key_dimension == 3);
    CHECK(LightCluster<OrientedLight<3>>::key_dimension == 6);
    CHECK(sizeof(LightCluster<OmniLight<1>>::Summary) < sizeof(LightCluster<OrientedLight<3>>::Summary));
    CHECK(sizeof(LightCluster<OmniLight<1>>::NodeBound) < sizeof(LightCluster<OrientedLight<3>>::NodeBound));
    CHECK(sizeof(OmniLight<1>) == 16);
}

TEST_CASE("light metric: bad lights are refused by name") {
    using test::contains;
    using test::input_error;
    std::vector<OrientedLight<3>> lights = make_lights<OrientedLight<3>>(LightSet::uniform, 6, 309);
    using D = LightCluster<OrientedLight<3>>;
    const auto message = [&](auto change) {
        auto bad = lights;
        change(bad[3]);
        return input_error([&] { return NaiveBuilder::build<D>(bad); });
    };
    CHECK(contains(message([](auto& l) { l.position.y = std::numeric_limits<float>::quiet_NaN(); }),
                   "element 3: position.y is NaN"));
    CHECK(contains(message([](auto& l) { l.intensity[1] = -1.0f; }), "element 3: intensity.g = -1"));
    CHECK(contains(message([](auto& l) { l.intensity[2] = std::numeric_limits<float>::infinity(); }),
                   "element 3: intensity.b is infinite"));
    CHECK(contains(message([](auto& l) { l.direction = glm::vec3(0.0f); }), "element 3: direction is the zero vector"));
    CHECK(contains(message([](auto& l) { l.direction.z = std::numeric_limits<float>::infinity(); }),
                   "element 3: direction.z is infinite"));
    std::vector<OmniLight<1>> mono(3);
    mono[2].intensity[0] = -0.5f;
    CHECK(contains(input_error([&] { return HeapBuilder::build<LightCluster<OmniLight<1>>>(mono); }),
                   "element 2: intensity = -0.5"));
}
