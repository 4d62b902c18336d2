// ThreadSanitizer check of ParallelLocallyOrderedBuilder and ChainRoundsBuilder, the linkage builders and the
// reinsertion pass. Built by tests/race/run.sh with -fsanitize=thread -DAGGLO_PARALLEL_STD_THREADS, so every parallel
// pattern (for_chunks, invoke, sort) runs on plain std::thread workers that TSan fully sees. Each case builds one
// input with the sequential LocallyOrderedBuilder and then with the parallel builder and the chain rounds at 2, 3 and
// 4 worker threads, without and with a perturbed schedule; every parallel tree must be identical() to the sequential
// one and bit-for-bit equal to the first parallel tree of that case. Many small parts make every phase run many part
// tasks concurrently, each reading the others' frozen entries; small rounds make the chain rounds' workers read the
// shared tree between many serial updates. Exit code 0: all trees agree (TSan reports, if any, are printed by TSan
// itself and turned into a failure by run.sh / TSAN_OPTIONS exitcode).
//
// Usage: race_check [--quick]     (--quick: only the cases up to 2000 elements)

#include "../generators.hpp"

#include <agglo/agglomerative/chain_rounds.hpp>
#include <agglo/agglomerative/locally_ordered.hpp>
#include <agglo/agglomerative/parallel_locally_ordered.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/dissimilarity/centroid.hpp>
#include <agglo/dissimilarity/surface_area.hpp>
#include <agglo/dissimilarity/volume.hpp>
#include <agglo/dissimilarity/ward.hpp>
#include <agglo/linkage/centroid_linkage.hpp>
#include <agglo/linkage/matrix_generic.hpp>
#include <agglo/linkage/matrix_mst.hpp>
#include <agglo/linkage/matrix_nn_chain.hpp>
#include <agglo/optimize/reinsertion.hpp>
#include <agglo/optimize/treelet.hpp>

#ifndef AGGLO_PARALLEL_STD_THREADS
#error "race_check must be built with -DAGGLO_PARALLEL_STD_THREADS (TSan cannot see into TBB)"
#endif

#include <array>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

using namespace agglo;
using agglo::test::SetKind;

namespace {

using P3 = std::array<double, 3>;
using P8 = std::array<double, 8>;

int failures = 0;
int runs = 0;

void fail(const std::string& what) {
    std::fprintf(stderr, "race_check: FAIL: %s\n", what.c_str());
    ++failures;
}

struct Case {
    const char* metric;
    SetKind kind;
    std::size_t n;
    std::uint64_t seed;
    std::size_t parts; ///< fixed part count (parts as small as 4 clusters); 0: the default
    std::uint32_t leaf_size;
    double rebuild_fraction; ///< 0: the parts' k-d trees never rebuild as they shrink
    bool perturb;            ///< also run with perturbed schedules (sleeps cost time at large n)
};

template <class D>
void run_case(const Case& c) {
    const auto elements = test::make_set<D>(c.kind, c.n, c.seed);
    const std::string label = std::string(c.metric) + " " + test::name(c.kind) + " n=" + std::to_string(c.n) +
                              " seed=" + std::to_string(c.seed) + " leaf=" + std::to_string(c.leaf_size) +
                              " rebuild_fraction=" + std::to_string(c.rebuild_fraction);
    const auto start = std::chrono::steady_clock::now();

    LocallyOrderedBuilder::Config seq_config;
    seq_config.index = {c.leaf_size, c.rebuild_fraction};
    const ClusterTree sequential = LocallyOrderedBuilder::build<D>(elements, {}, seq_config);
    if (const Validation v = validate(sequential, c.n, D::non_decreasing); !v)
        fail(label + ": sequential tree invalid: " + v.problem);

    ClusterTree first;
    bool have_first = false;
    const std::uint64_t perturb_seeds[] = {0, c.seed * 7919 + 1};
    for (unsigned threads : {2u, 3u, 4u})
        for (std::uint64_t perturb_seed : perturb_seeds) {
            if (perturb_seed && !c.perturb) continue;
            parallel::std_thread_count() = threads;
            BuildStats stats;
            ParallelLocallyOrderedBuilder::Config config;
            config.index = {c.leaf_size, c.rebuild_fraction};
            if (c.parts) {
                config.parts = c.parts;
                config.min_part_clusters = 4;
            }
            config.perturb_seed = perturb_seed + threads * (perturb_seed != 0);
            config.stats = &stats; // exercises the stats mutex and counters too
            const ClusterTree tree = ParallelLocallyOrderedBuilder::build<D>(elements, {}, config);
            ++runs;
            const std::string run =
                label + " threads=" + std::to_string(threads) + " perturb_seed=" + std::to_string(config.perturb_seed);
            if (const Validation v = validate(tree, c.n, D::non_decreasing); !v)
                fail(run + ": invalid tree: " + v.problem);
            if (!identical(tree, sequential)) fail(run + ": tree differs from LocallyOrderedBuilder");
            if (stats.merges != c.n - 1) fail(run + ": stats.merges = " + std::to_string(stats.merges));
            if (!have_first) {
                first = tree;
                have_first = true;
            } else {
                if (!bitwise_equal(tree, first)) fail(run + ": node arrays differ from the first parallel run");
            }
            // The chains in rounds: every worker reads the one tree that the serial steps
            // between rounds update; small rounds make many of them.
            ChainRoundsBuilder::Config rounds;
            rounds.index.leaf_size = c.leaf_size;
            rounds.rebuild_fraction = c.rebuild_fraction;
            rounds.queries_per_thread = 4;
            rounds.grain = 2;
            rounds.perturb_seed = config.perturb_seed;
            rounds.stats = &stats;
            ++runs;
            if (!bitwise_equal(ChainRoundsBuilder::build<D>(elements, {}, rounds), first))
                fail(run + ": chain rounds' node arrays differ from the first parallel run");
        }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("race_check: %-70s ok, %.1f s\n", label.c_str(), seconds);
    std::fflush(stdout);
}

/// The matrix linkage builders (the square and the triangle) and the centroid builder, whose
/// scans and updates split into chunks of 16 clusters here:
/// the same node arrays at 2, 3 and 4 workers, perturbed or not, as at 1.
void run_matrix_cases() {
    for (const SetKind kind : {SetKind::random, SetKind::integer_grid}) {
        const PointTable points = test::table_of(test::make_points<3>(kind, 300, 5));
        const CondensedMatrix m = euclidean_distances(points);
        const auto build_all = [&](std::uint64_t perturb_seed) {
            const MatrixBuilderConfig config{{16, perturb_seed}};
            MatrixBuilderConfig triangle = config;
            triangle.layout = MatrixBuilderConfig::Layout::triangle;
            return std::vector<ClusterTree>{MatrixMstBuilder::build_euclidean(points, config),
                                            MatrixNnChainBuilder::build(m, lance_williams::Average{}, config),
                                            MatrixGenericBuilder::build(m, lance_williams::Centroid{}, config),
                                            MatrixNnChainBuilder::build(m, lance_williams::Complete{}, triangle),
                                            MatrixGenericBuilder::build(m, lance_williams::Median{}, triangle),
                                            CentroidLinkageBuilder::build<Ward>(points, {config.schedule}),
                                            CentroidLinkageBuilder::build<Centroid>(points, {config.schedule})};
        };
        parallel::std_thread_count() = 1;
        const std::vector<ClusterTree> reference = build_all(0);
        for (unsigned threads : {2u, 3u, 4u})
            for (const std::uint64_t perturb_seed : {std::uint64_t{0}, std::uint64_t{threads}}) {
                parallel::std_thread_count() = threads;
                const std::vector<ClusterTree> trees = build_all(perturb_seed);
                ++runs;
                for (std::size_t i = 0; i < trees.size(); ++i)
                    if (!bitwise_equal(trees[i], reference[i]))
                        fail(std::string("matrix builder ") + std::to_string(i) + " " + test::name(kind) +
                             " threads=" + std::to_string(threads) + ": node arrays differ from one thread");
            }
        std::printf("race_check: %-70s ok\n", (std::string("matrix builders ") + test::name(kind) + " n=300").c_str());
    }
}

/// The optimizing passes: reinsertion, whose searches of a round read one frozen tree from every
/// worker, and treelet restructuring, whose walks up the tree hand subtrees from worker to
/// worker: the same node arrays at 2, 3 and 4 workers, perturbed or not, as at 1.
void run_pass_cases() {
    for (const SetKind kind : {SetKind::random, SetKind::clumps}) {
        const std::vector<Box> boxes = test::make_boxes(kind, 1500, 12);
        const ClusterTree greedy = LocallyOrderedBuilder::build<SurfaceArea<>>(boxes);
        const auto reinsertion = [&](std::uint64_t perturb_seed) {
            ReinsertionConfig config;
            config.rounds = 3;
            config.schedule = {16, perturb_seed};
            return ReinsertionOptimizer::optimize(greedy, boxes, config);
        };
        const auto treelets = [&](std::uint64_t perturb_seed) {
            TreeletConfig config;
            config.schedule = {16, perturb_seed};
            return TreeletOptimizer::optimize(greedy, boxes, config);
        };
        const auto check = [&](const char* name, const auto& pass) {
            parallel::std_thread_count() = 1;
            const ClusterTree reference = pass(0);
            for (unsigned threads : {2u, 3u, 4u})
                for (const std::uint64_t perturb_seed : {std::uint64_t{0}, std::uint64_t{threads}}) {
                    parallel::std_thread_count() = threads;
                    ++runs;
                    if (!bitwise_equal(pass(perturb_seed), reference))
                        fail(std::string(name) + " " + test::name(kind) + " threads=" + std::to_string(threads) +
                             ": node arrays differ from one thread");
                }
            std::printf("race_check: %-70s ok\n",
                        (std::string(name) + " pass " + test::name(kind) + " n=1500").c_str());
        };
        check("reinsertion", reinsertion);
        check("treelet", treelets);
    }
}

} // namespace

int main(int argc, char** argv) {
    const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
    // Sizes: tiny (parts of a handful of leaves, many phases), mid-size, > 4096 (the default
    // configuration: parts of at least 2048 clusters, the lone last part's k-d tree built in
    // parallel through parallel::invoke). rebuild_fraction 0 never rebuilds a shrinking part
    // tree; 0.9 rebuilds it often.
    const Case cases[] = {
        {"surface_area", SetKind::random, 50, 1, 3, 4, 0.5, true},
        {"surface_area", SetKind::integer_grid, 300, 2, 5, 4, 0.5, true},
        {"volume", SetKind::duplicates, 200, 3, 4, 2, 0.9, true},
        {"ward", SetKind::random, 150, 4, 6, 8, 0.0, true},
        {"surface_area", SetKind::random, 1200, 5, 8, 16, 0.5, true},
        {"volume", SetKind::duplicates, 500, 6, 3, 8, 0.0, true},
        {"ward", SetKind::integer_grid, 1000, 7, 7, 16, 0.9, true},
        {"surface_area", SetKind::integer_grid, 2500, 8, 16, 16, 0.5, false},
        {"ward", SetKind::random, 9000, 9, 0, 16, 0.5, false},
        {"volume", SetKind::duplicates, 6000, 11, 9, 16, 0.9, false},
        {"surface_area", SetKind::random, 20000, 10, 0, 16, 0.5, false},
        {"ward8", SetKind::random, 800, 12, 0, 8, 0.7, true},
        {"ward8", SetKind::duplicates, 5000, 13, 0, 16, 0.7, false},
    };
    run_matrix_cases();
    run_pass_cases();
    for (const Case& c : cases) {
        if (quick && c.n > 2000) continue;
        const std::string metric = c.metric;
        if (metric == "surface_area") run_case<SurfaceArea<>>(c);
        else if (metric == "volume") run_case<Volume<>>(c);
        else if (metric == "ward8") run_case<Ward<P8>>(c); // the parallel builder runs chain rounds
        else run_case<Ward<P3>>(c);
    }
    if (failures) {
        std::fprintf(stderr, "race_check: %d failure(s) in %d parallel runs\n", failures, runs);
        return 1;
    }
    std::printf(
        "race_check: all %d parallel runs identical to the sequential builder and bit-equal across thread counts\n",
        runs);
    std::printf("race_check: runs=%d\n", runs);
    return 0;
}
