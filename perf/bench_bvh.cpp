// agglo_bench_bvh: BVHs over the same triangles, side by side, one scene per table row.
//
//   agglo_bench_bvh SCENE... [--reps R] [--width W] [--height H] [--spp S] [--render-threads T]
//                   [--skip-heap] [--json FILE]
//
// For each SCENE (any spec `agglo build` takes) it measures, in one process so that every
// builder sees the same triangles and the same machine state:
//   - build time, median of R repetitions, of our divisive binned SAH (1 and 2 threads), the
//     heap and locally-ordered greedy builders, the parallel locally-ordered builder (1 and 2
//     threads), the approximate PLOC (radius 16) and AAC (the paper's HQ and fast settings)
//     builders (1 and 2 threads), and Embree 3's rtcBuildBVH at quality LOW, MEDIUM and HIGH
//     (1 and 2 threads); the approximate builders' SAH excess and build time against Embree
//     MEDIUM in a table of their own;
//   - the optimizing pass over the locally-ordered tree: 8 rounds of reinsertion
//     (optimize/reinsertion.hpp), then 3 sweeps of treelet restructuring (optimize/treelet.hpp,
//     7 leaves), its own time at 1 and 2 threads apart from the build's, its SAH cost and ray
//     time against Embree MEDIUM's (and whether they are <= 0.92x and <= 0.95x), named
//     "greedy + pass", never the greedy tree;
//   - the SAH cost (agglo::sah_cost) of every tree, Embree's included, on one scale;
//   - the hybrid top (optimize/hybrid_top.hpp, S = 8) over the locally-ordered tree, and the pass
//     over that, each timed alone at 1 and 2 threads, SAH cost and ray time against Embree
//     MEDIUM's, named "greedy + hybrid", never the greedy tree;
//   - the presets fast and quality (agglo::preset_recipe; exact is the locally-ordered column),
//     build and passes timed together at 1 and 2 threads, their SAH cost, excess over the greedy
//     tree and ray time against Embree MEDIUM's, in a table of their own;
//   - Embree HIGH with spatial splits (splitPrimitive clipping each triangle, agglo::split_bounds),
//     the strongest divisive reference: its leaves are pieces of triangles (references), so its
//     SAH cost is over the pieces and it is traced as a BVH over references; in a table of its own;
//   - the SAH leaf collapse (render/leaf_collapse.hpp, up to 8 triangles per leaf) of the greedy
//     and the Embree MEDIUM tree: its cost, leaf count and time, and ray casting through both, in
//     a table of its own (every other table has one triangle per leaf);
//   - ray casting with our own tracer (RayBvh + render) through the agglomerative, binned-SAH,
//     greedy + pass, preset and Embree MEDIUM / HIGH trees: render time (median of R), nodes visited
//     and triangle tests per ray.
// Why: the question is whether exact greedy clustering gives better BVHs than the divisive
// heuristics users run today (Embree is the peer), at what build cost. Tracing every tree with
// the same tracer compares the trees, not two traversal kernels; Embree's own kernels would
// measure Embree's node layout and SIMD code instead.
//
// Checks that fail loudly (message on stderr, exit code 1): heap, locally-ordered and parallel
// trees must hold the same clusters (they are the same greedy tree), the parallel, binned,
// PLOC, AAC and preset trees must be bit-identical at 1 and 2 threads, every tree must pass
// validate, and every render must give the same image and the same primary hits (the tracer
// returns the nearest hit independently of the tree).
//
// Repetitions are interleaved (rep 1 of every builder, then rep 2, ...), so a slow phase of the
// shared machine hits all builders alike. Timed: the build call alone (Embree: rtcBuildBVH
// alone, in one device kept for the scene's builds as a renderer keeps one; the primitive
// array, which Embree partitions in place, is copied fresh before each build, outside the
// timer; converting its nodes to a ClusterTree is not timed either).
//
// Embree is a dependency of perf/ and of agglo time's peer rows only; this file uses the
// library's public headers only.
//
// The parts: bench_bvh_harness (the columns, one scene measured), the Embree peer of the apps
// (apps/peers/embree_bvh.hpp: Embree's builder as a ClusterTree) and bench_bvh_tables (the
// tables and the JSON lines).

#include "bench_bvh_harness.hpp"
#include "bench_bvh_tables.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

namespace {

using agglo_bench::fail;
using agglo_bench::Options;

int positive(const char* flag, const char* text) {
    const int value = std::atoi(text);
    if (value < 1) fail(std::string(flag) + " needs a positive integer, not '" + text + "'");
    return value;
}

constexpr const char* usage =
    "usage: agglo_bench_bvh SCENE... [--reps R (5)] [--width W (320)] [--height H (240)] [--spp S (4)]\n"
    "                       [--render-threads T (2)] [--skip-heap] [--json FILE]\n"
    "SCENE: any spec 'agglo build' takes (default, random:N, FILE.off, FILE.pk3:maps/NAME.bsp, subdivide:K:SCENE)\n";

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto value = [&]() -> const char* {
            if (i + 1 >= argc) fail(arg + " needs a value");
            return argv[++i];
        };
        if (arg == "--reps") o.reps = positive("--reps", value());
        else if (arg == "--width") o.width = positive("--width", value());
        else if (arg == "--height") o.height = positive("--height", value());
        else if (arg == "--spp") o.spp = positive("--spp", value());
        else if (arg == "--render-threads") o.render_threads = positive("--render-threads", value());
        else if (arg == "--skip-heap") o.skip_heap = true;
        else if (arg == "--json") o.json_path = value();
        else if (arg == "-h" || arg == "--help") {
            std::fputs(usage, stdout);
            std::exit(0);
        } else if (arg.starts_with("--")) fail("unknown option " + arg);
        else o.scenes.push_back(arg);
    }
    if (o.scenes.empty()) fail("no SCENE given");
    return o;
}

} // namespace

int main(int argc, char** argv) {
    try {
        const Options options = parse(argc, argv);
        std::FILE* json = nullptr;
        if (!options.json_path.empty() && !(json = std::fopen(options.json_path.c_str(), "w")))
            fail("cannot write " + options.json_path);
        std::vector<agglo_bench::SceneResult> results;
        for (const std::string& spec : options.scenes) {
            results.push_back(agglo_bench::run_scene(spec, options));
            if (json) {
                std::fprintf(json, "%s\n", agglo_bench::json_line(results.back(), options).c_str());
                std::fflush(json);
            }
        }
        if (json) std::fclose(json);
        agglo_bench::print_tables(results, options);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "agglo_bench_bvh: FAILED: %s\n%s", e.what(), usage);
        return 1;
    }
}
