// agglo_bench_bvh's harness: every build of a scene, interleaved over the repetitions, the checks
// between them, the leaf collapse and the ray casts (bench_bvh_harness.hpp).

#include "bench_bvh_harness.hpp"

#include "peers/embree_bvh.hpp"

#include <agglo/core/error.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/leaf_collapse.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/render/render.hpp>
#include <agglo/render/sah_cost.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene_files/spec.hpp>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdio>
#include <utility>
#include <vector>

namespace agglo_bench {

namespace {

using agglo::peers::embree_build;
using agglo::peers::EmbreeDevice;
using agglo::peers::EmbreeResult;
using agglo::peers::ReferenceTree;

/// Runs f() in an arena of `threads` threads (TBB's global limit matching).
template <class F>
void in_arena(int threads, F&& f) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    tbb::task_arena arena(threads);
    arena.execute(std::forward<F>(f));
}

/// One BVH recipe in an arena of `threads` threads (build_bvh, no SAH costs or checks: the table
/// computes its own); returns the seconds of its builder and stages, each timed alone.
double agglo_recipe(const agglo::BvhRecipe& recipe, const std::vector<Box>& boxes, int threads, ClusterTree& tree,
                    const ClusterTree* input = nullptr) {
    agglo::BvhRunOptions run;
    run.costs = false;
    run.check = false;
    agglo::BvhResult result;
    in_arena(threads, [&] {
        result = input ? agglo::optimize_bvh(recipe, *input, boxes, run) : agglo::build_bvh(recipe, boxes, run);
    });
    tree = std::move(result.tree);
    return result.build.seconds + result.hybrid.seconds + result.reinsertion.seconds + result.treelets.seconds;
}

double agglo_build(BuilderKind kind, const std::vector<Box>& boxes, int threads, ClusterTree& tree,
                   const agglo::BuilderKnobs& knobs = {}) {
    agglo::BvhRecipe recipe;
    recipe.builder = kind;
    recipe.knobs = knobs;
    return agglo_recipe(recipe, boxes, threads, tree);
}

double agglo_pass(const ClusterTree& input, const std::vector<Box>& boxes, int threads, ClusterTree& tree) {
    agglo::BvhRecipe pass;
    pass.reinsertion_rounds = pass_rounds;
    pass.treelet_rounds = treelet_rounds;
    return agglo_recipe(pass, boxes, threads, tree, &input);
}

double agglo_hybrid(const ClusterTree& input, const std::vector<Box>& boxes, int threads, ClusterTree& tree) {
    agglo::BvhRecipe hybrid;
    hybrid.hybrid_size = hybrid_cluster_size;
    return agglo_recipe(hybrid, boxes, threads, tree, &input);
}

/// The builds of every column: the times of every repetition, the first repetition's trees and
/// hashes, and Embree's tree with spatial splits apart (it is over references).
struct Builds {
    std::array<std::vector<double>, column_count> times;
    std::array<ClusterTree, column_count> first;
    std::array<std::uint64_t, column_count> first_hash{};
    std::array<std::vector<double>, 2> spatial_times;
    ReferenceTree spatial;
    EmbreeDevice* device = nullptr; ///< kept for every Embree build of the scene, as a renderer keeps it
};

/// One build of column `c` into `tree`; returns its seconds (Embree's: rtcBuildBVH alone).
double build_column(int c, const std::vector<Box>& boxes, const Builds& b, SceneResult& r, ClusterTree& tree) {
    switch (c) {
    case binned_1t: return agglo_build(BuilderKind::binned_sah, boxes, 1, tree);
    case binned_2t: return agglo_build(BuilderKind::binned_sah, boxes, 2, tree);
    case heap: return agglo_build(BuilderKind::heap, boxes, 1, tree);
    case local: return agglo_build(BuilderKind::local, boxes, 1, tree);
    case parallel_1t: return agglo_build(BuilderKind::parallel, boxes, 1, tree);
    case parallel_2t: return agglo_build(BuilderKind::parallel, boxes, 2, tree);
    case ploc_1t:
    case ploc_2t:
    case aac_hq_1t:
    case aac_hq_2t:
    case aac_fast_1t:
    case aac_fast_2t:
    case aac_d8_1t:
    case aac_d8_2t:
    case aac_d18_1t:
    case aac_d18_2t:
    case aac_d20_1t:
    case aac_d20_2t: {
        const ApproximateColumn& a = approximate_columns[std::size_t(c - ploc_1t) / 2];
        return agglo_build(a.builder, boxes, (c - ploc_1t) % 2 + 1, tree, a.knobs);
        break;
    }
    case pass_1t:
    case pass_2t: return agglo_pass(b.first[local], boxes, c - pass_1t + 1, tree);
    case hybrid_1t:
    case hybrid_2t: return agglo_hybrid(b.first[local], boxes, c - hybrid_1t + 1, tree);
    case hybrid_pass_1t:
    case hybrid_pass_2t: return agglo_pass(b.first[hybrid_1t], boxes, c - hybrid_pass_1t + 1, tree);
    case fast_1t:
    case fast_2t: return agglo_recipe(agglo::preset_recipe(agglo::BvhPreset::fast), boxes, c - fast_1t + 1, tree);
    case quality_1t:
    case quality_2t:
        return agglo_recipe(agglo::preset_recipe(agglo::BvhPreset::quality), boxes, c - quality_1t + 1, tree);
    default: {
        const int q = (c - low_1t) / 2;
        const int threads = (c - low_1t) % 2 + 1;
        const RTCBuildQuality quality = q == 0   ? RTC_BUILD_QUALITY_LOW
                                        : q == 1 ? RTC_BUILD_QUALITY_MEDIUM
                                                 : RTC_BUILD_QUALITY_HIGH;
        EmbreeResult e = embree_build(*b.device, boxes, quality, threads);
        tree = std::move(e.tree);
        r.threads_seen[c] = std::max(r.threads_seen[c], e.threads_seen);
        if (quality == RTC_BUILD_QUALITY_LOW) r.low_relabelled = std::max(r.low_relabelled, e.relabelled);
        return e.seconds;
    }
    }
}

/// Keeps one build of column `c`: its time, and its tree and hash from the first repetition, or
/// whether a later one gave the same tree.
void keep_column(const std::string& spec, int c, int rep, double seconds, ClusterTree&& tree, std::size_t elements,
                 Builds& b, SceneResult& r) {
    b.times[c].push_back(seconds);
    if (rep == 0) {
        // Approximate trees may invert heights; every other tree has monotone ones.
        const bool approximate = c >= ploc_1t && c < low_1t;
        if (const agglo::Validation v = agglo::validate(tree, elements, !approximate); !v)
            fail(spec + ": " + column_names[c] + " tree is invalid: " + v.problem);
        b.first_hash[c] = agglo::tree_hash(tree);
        b.first[c] = std::move(tree);
    } else if (agglo::tree_hash(tree) != b.first_hash[c]) {
        r.deterministic[c] = false;
    }
}

/// Embree HIGH with spatial splits at 1 and 2 threads, in repetition `rep`.
void build_spatial(const std::string& spec, int rep, const std::vector<Box>& boxes, const agglo::Scene& scene,
                   Builds& b, SceneResult& r) {
    ReferenceTree& spatial = b.spatial;
    std::array<std::vector<double>, 2>& spatial_times = b.spatial_times;
    // Embree HIGH with spatial splits, in the same repetition: its tree is over references.
    for (int threads : {1, 2}) {
        EmbreeResult e = embree_build(*b.device, boxes, RTC_BUILD_QUALITY_HIGH, threads, &scene.triangles);
        spatial_times[std::size_t(threads - 1)].push_back(e.seconds);
        if (rep > 0) continue;
        if (const agglo::Validation v = agglo::validate(e.references.tree, e.references.pieces.size()); !v)
            fail(spec + ": Embree's tree with spatial splits is invalid: " + v.problem);
        if (threads == 1) spatial = std::move(e.references);
        else
            r.spatial_1t_2t_same = agglo::tree_hash(e.references.tree) == agglo::tree_hash(spatial.tree) &&
                                   e.references.source == spatial.source;
    }
}

/// Every column, repetitions interleaved (rep 1 of every builder, then rep 2, ...).
void build_all(const std::string& spec, const std::vector<Box>& boxes, const agglo::Scene& scene,
               const Options& options, Builds& b, SceneResult& r) {
    r.deterministic.fill(true);
    r.threads_seen.fill(0);
    for (int rep = 0; rep < options.reps; ++rep) {
        for (int c = 0; c < column_count; ++c) {
            if (c == heap && options.skip_heap) continue;
            ClusterTree tree;
            const double seconds = build_column(c, boxes, b, r, tree);
            keep_column(spec, c, rep, seconds, std::move(tree), boxes.size(), b, r);
        }
        build_spatial(spec, rep, boxes, scene, b, r);
        std::fprintf(stderr, "[%s] build repetition %d/%d done\n", spec.c_str(), rep + 1, options.reps);
    }
    for (int c = 0; c < column_count; ++c) r.build_ms[c] = b.times[c].empty() ? -1.0 : 1e3 * median(b.times[c]);
    for (std::size_t t = 0; t < 2; ++t) r.spatial_ms[t] = 1e3 * median(b.spatial_times[t]);
    r.spatial_sah = agglo::sah_cost(b.spatial.tree, b.spatial.pieces);
    r.spatial_references = b.spatial.pieces.size();
}

/// The checks between the first repetition's trees, and their SAH costs.
void check_trees(const std::string& spec, const std::vector<Box>& boxes, const Options& options, const Builds& b,
                 SceneResult& r) {
    // The greedy builders compute one tree; ours are deterministic for any thread count.
    if (!options.skip_heap && !agglo::identical(b.first[heap], b.first[local]))
        fail(spec + ": heap and locally-ordered trees differ");
    if (!agglo::identical(b.first[parallel_1t], b.first[local]))
        fail(spec + ": parallel and locally-ordered trees differ");
    if (!agglo::bitwise_equal(b.first[parallel_1t], b.first[parallel_2t]))
        fail(spec + ": parallel tree differs between 1 and 2 threads");
    if (!agglo::bitwise_equal(b.first[binned_1t], b.first[binned_2t]))
        fail(spec + ": binned SAH tree differs between 1 and 2 threads");
    if (!agglo::bitwise_equal(b.first[pass_1t], b.first[pass_2t]))
        fail(spec + ": the pass differs between 1 and 2 threads");
    if (agglo::sah_cost(b.first[pass_1t], boxes) > agglo::sah_cost(b.first[local], boxes))
        fail(spec + ": the pass raised the SAH cost");
    if (!agglo::bitwise_equal(b.first[hybrid_1t], b.first[hybrid_2t]))
        fail(spec + ": the hybrid top differs between 1 and 2 threads");
    if (!agglo::bitwise_equal(b.first[hybrid_pass_1t], b.first[hybrid_pass_2t]))
        fail(spec + ": the pass over the hybrid differs between 1 and 2 threads");
    for (const Column preset : {fast_1t, quality_1t})
        if (!agglo::bitwise_equal(b.first[preset], b.first[preset + 1]))
            fail(spec + ": " + column_names[preset] + " tree differs between 1 and 2 threads");
    if (agglo::sah_cost(b.first[quality_1t], boxes) > agglo::sah_cost(b.first[binned_1t], boxes))
        fail(spec + ": the quality preset's passes raised the SAH cost of binned SAH's tree");
    for (const ApproximateColumn& a : approximate_columns)
        if (!agglo::bitwise_equal(b.first[a.one_thread], b.first[a.one_thread + 1]))
            fail(spec + ": " + column_names[a.one_thread] + " tree differs between 1 and 2 threads");
    for (int c = 0; c < column_count; ++c) {
        if (c == heap && options.skip_heap) continue;
        if (!r.deterministic[c] && c < low_1t) fail(spec + ": " + column_names[c] + " is not deterministic");
        r.sah[c] = agglo::sah_cost(b.first[c], boxes);
    }
    if (options.skip_heap) r.sah[heap] = -1;
    for (int c = low_1t; c < column_count; c += 2)
        if (b.first_hash[c] != b.first_hash[c + 1]) r.embree_1t_2t_same = false;
    r.high_equals_medium = b.first_hash[high_2t] == b.first_hash[medium_2t];
}

/// The SAH leaf collapse of the greedy and the Embree MEDIUM tree, timed alone.
std::array<agglo::LeafCollapse, collapsed_count> collapse_trees(const std::string& spec, const std::vector<Box>& boxes,
                                                                const Options& options,
                                                                const std::array<ClusterTree, column_count>& first,
                                                                SceneResult& r) {
    std::array<agglo::LeafCollapse, collapsed_count> collapse;
    for (int k = 0; k < collapsed_count; ++k) {
        const ClusterTree& tree = first[k == collapsed_greedy ? local : medium_2t];
        std::vector<double> seconds;
        for (int rep = 0; rep < options.reps; ++rep) {
            const auto start = std::chrono::steady_clock::now();
            collapse[std::size_t(k)] = agglo::collapse_leaves(tree, boxes);
            seconds.push_back(seconds_since(start));
        }
        if (collapse[std::size_t(k)].cost > agglo::sah_cost(tree, boxes) * (1 + 1e-12))
            fail(spec + ": the leaf collapse raised the SAH cost");
        r.collapse_ms[k] = 1e3 * median(seconds);
        r.collapsed_sah[k] = collapse[std::size_t(k)].cost;
        r.leaf_count[k] = collapse[std::size_t(k)].leaf_count;
    }
    return collapse;
}

/// Ray casting: the same tracer through every traced tree; every image must be the same.
void trace_trees(const std::string& spec, const agglo::Scene& scene, const Options& options,
                 const std::array<ClusterTree, column_count>& first, const ReferenceTree& spatial,
                 const std::array<agglo::LeafCollapse, collapsed_count>& collapse, SceneResult& r) {
    const std::array<const ClusterTree*, traced_count> traced{
        &first[local],     &first[binned_1t], &first[pass_1t],        &first[medium_2t],
        &first[high_2t],   &first[hybrid_1t], &first[hybrid_pass_1t], &first[local],
        &first[medium_2t], &first[fast_1t],   &first[quality_1t]};
    std::vector<agglo::RayBvh> bvhs;
    bvhs.reserve(traced_count);
    std::vector<agglo::Triangle> copies; // one per reference of the tree with spatial splits
    for (const std::uint32_t triangle : spatial.source) copies.push_back(scene.triangles[triangle]);
    for (int t = 0; t < traced_count; ++t) {
        if (t == traced_spatial) bvhs.emplace_back(spatial.tree, copies, spatial.pieces);
        else if (t == traced_agglo_leaves || t == traced_medium_leaves)
            bvhs.emplace_back(*traced[std::size_t(t)], scene.triangles,
                              collapse[t == traced_agglo_leaves ? collapsed_greedy : collapsed_medium]);
        else bvhs.emplace_back(*traced[std::size_t(t)], scene.triangles);
    }
    agglo::RenderSettings settings;
    settings.width = options.width;
    settings.height = options.height;
    settings.samples_per_pixel = options.spp;
    const agglo::View view = agglo::default_view(bvhs[0], scene.viewpoint);
    settings.camera = view.camera;
    settings.light = view.light;
    std::array<std::vector<double>, traced_count> render_times;
    std::vector<agglo::RayHit> reference_hits;
    {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                        std::size_t(options.render_threads));
        tbb::task_arena arena(options.render_threads);
        for (int rep = 0; rep < options.reps; ++rep) {
            for (int t = 0; t < traced_count; ++t) {
                agglo::RenderResult image;
                arena.execute([&] {
                    const auto start = std::chrono::steady_clock::now();
                    image = agglo::render(bvhs[std::size_t(t)], settings);
                    render_times[t].push_back(seconds_since(start));
                });
                if (rep > 0) continue;
                if (t == traced_spatial) // hits name references: back to their triangles
                    for (agglo::RayHit& hit : image.primary_hits)
                        if (hit.found()) hit.triangle = spatial.source[hit.triangle];
                const std::uint64_t hash = agglo::image_hash(image);
                if (t == 0) {
                    r.image_hash = hash;
                    reference_hits = image.primary_hits;
                } else if (hash != r.image_hash || image.primary_hits != reference_hits) {
                    fail(spec + ": the " + traced_keys[t] +
                         " BVH renders a different image than the agglomerative one");
                }
                const agglo::TraversalCounters all = [&] {
                    agglo::TraversalCounters sum = image.eye;
                    sum += image.shadow;
                    return sum;
                }();
                r.rays = all.rays;
                r.nodes_per_ray[t] = double(all.nodes_visited) / double(std::max<std::uint64_t>(all.rays, 1));
                r.tests_per_ray[t] = double(all.triangle_tests) / double(std::max<std::uint64_t>(all.rays, 1));
            }
        }
    }
    for (int t = 0; t < traced_count; ++t) r.render_ms[t] = 1e3 * median(render_times[t]);
}

} // namespace

SceneResult run_scene(const std::string& spec, const Options& options) {
    SceneResult r;
    r.scene = spec;
    const auto load_start = std::chrono::steady_clock::now();
    const agglo::Scene scene = agglo::load_scene(spec);
    r.load_seconds = seconds_since(load_start);
    const std::vector<Box> boxes = agglo::triangle_boxes(scene.triangles);
    r.triangles = boxes.size();
    if (r.triangles < 2) fail(spec + ": fewer than 2 triangles");
    std::fprintf(stderr, "[%s] %zu triangles, loaded in %.2f s\n", spec.c_str(), r.triangles, r.load_seconds);

    Builds b;
    {
        // One Embree device for the scene's builds, kept as a renderer keeps it: made for 2
        // threads, each build in an arena of its own count, released before the renders (its
        // thread cap would bind them). Untimed warm-up: Embree initialises itself lazily on first
        // use and TBB starts its worker on the first 2-thread arena; neither belongs in the first
        // repetition's figures.
        EmbreeDevice device(2);
        (void)embree_build(device, boxes, RTC_BUILD_QUALITY_LOW, 2);
        b.device = &device;
        build_all(spec, boxes, scene, options, b, r);
        b.device = nullptr;
    }
    check_trees(spec, boxes, options, b, r);

    // Only the traced trees are needed from here on; at millions of triangles the others are
    // hundreds of MB that the four RayBvh copies below would otherwise sit on top of.
    for (int c = 0; c < column_count; ++c)
        if (c != local && c != binned_1t && c != pass_1t && c != hybrid_1t && c != hybrid_pass_1t && c != medium_2t &&
            c != high_2t && c != fast_1t && c != quality_1t)
            b.first[c] = ClusterTree{};

    const auto collapse = collapse_trees(spec, boxes, options, b.first, r);
    trace_trees(spec, scene, options, b.first, b.spatial, collapse, r);
    return r;
}

} // namespace agglo_bench
