// Boruvka's tree against Prim's for single linkage: `agglo_single_linkage N [MAX_D [MIN_D]]`
// times both builders (Prim on squared distances, as the automatic choice runs it) on the same N
// standard normal points (Box-Muller over SplitMix64, seed D) for D = MIN_D (default 2) to MAX_D
// (default 10) in a 2-thread arena, once each, and prints the seconds, the k-d nodes per
// Boruvka search, the sample's search share (BoruvkaMstBuilder::search_share) and whether the
// two trees are bit-identical. The measurement behind the
// dimension at which runtime/linkage.cpp switches from one to the other:
// DESIGN.md, "The automatic linkage builder".

#include <agglo/core/random.hpp>
#include <agglo/linkage/boruvka_mst.hpp>
#include <agglo/linkage/matrix_mst.hpp>

#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <utility>

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: agglo_single_linkage N [MAX_D [MIN_D]]\n");
        return 2;
    }
    const std::size_t n = std::strtoul(argv[1], nullptr, 10);
    const int max_d = argc > 2 ? std::atoi(argv[2]) : 10;
    const int min_d = argc > 3 ? std::atoi(argv[3]) : 2;
    tbb::task_arena arena(2);
    bool first = true;
    for (int d = min_d; d <= max_d; ++d) {
        agglo::SplitMix64 rng(static_cast<std::uint64_t>(d));
        agglo::PointTable points{static_cast<std::size_t>(d), {}};
        for (std::size_t i = 0; i < n * static_cast<std::size_t>(d); ++i) {
            const double u1 = rng.uniform() + 1e-300, u2 = rng.uniform();
            points.values.push_back(std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2));
        }
        const auto timed = [&](auto&& build) {
            const auto start = std::chrono::steady_clock::now();
            agglo::ClusterTree tree = arena.execute(build);
            return std::pair{std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                             std::move(tree)};
        };
        // An untimed first build starts the arena's threads.
        if (std::exchange(first, false)) (void)arena.execute([&] { return agglo::BoruvkaMstBuilder::build(points); });
        agglo::BuildStats stats;
        agglo::BoruvkaMstBuilder::Config config;
        config.stats = &stats;
        const auto [boruvka_s, boruvka] = timed([&] { return agglo::BoruvkaMstBuilder::build(points, config); });
        const auto [prim_s, prim] = timed([&] { return agglo::MatrixMstBuilder::build_squared_euclidean(points); });
        std::printf("N=%zu D=%d boruvka %.4f s (%.1f k-d nodes per search) prim %.4f s share %.4f identical=%s\n", n, d,
                    boruvka_s, double(stats.nodes_visited) / double(stats.best_match_queries), prim_s,
                    agglo::BoruvkaMstBuilder::search_share(points), agglo::bitwise_equal(boruvka, prim) ? "yes" : "no");
        std::fflush(stdout);
    }
    return 0;
}
