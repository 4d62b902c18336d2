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
//   - Embree HIGH with spatial splits (splitPrimitive clipping each triangle, agglo::split_bounds),
//     the strongest divisive reference: its leaves are pieces of triangles (references), so its
//     SAH cost is over the pieces and it is traced as a BVH over references; in a table of its own;
//   - the SAH leaf collapse (render/leaf_collapse.hpp, up to 8 triangles per leaf) of the greedy
//     and the Embree MEDIUM tree: its cost, leaf count and time, and ray casting through both, in
//     a table of its own (every other table has one triangle per leaf);
//   - ray casting with our own tracer (RayBvh + render) through the agglomerative, binned-SAH,
//     greedy + pass and Embree MEDIUM / HIGH trees: render time (median of R), nodes visited and triangle
//     tests per ray.
// Why: the question is whether exact greedy clustering gives better BVHs than the divisive
// heuristics users run today (Embree is the peer), at what build cost. Tracing every tree with
// the same tracer compares the trees, not two traversal kernels; Embree's own kernels would
// measure Embree's node layout and SIMD code instead.
//
// Checks that fail loudly (message on stderr, exit code 1): heap, locally-ordered and parallel
// trees must hold the same clusters (they are the same greedy tree), the parallel, binned,
// PLOC and AAC trees must be bit-identical at 1 and 2 threads, every tree must pass validate, and every
// render must give the same image and the same primary hits (the tracer returns the nearest
// hit independently of the tree).
//
// Repetitions are interleaved (rep 1 of every builder, then rep 2, ...), so a slow phase of the
// shared machine hits all builders alike. Timed: the build call alone (Embree: rtcBuildBVH
// alone; the primitive array, which Embree partitions in place, is copied fresh before each
// build, outside the timer; converting its nodes to a ClusterTree is not timed either).
//
// Embree is a perf/ dependency only; this file uses the library's public headers only.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/hash.hpp>
#include <agglo/core/triangle.hpp>
#include <agglo/render/camera.hpp>
#include <agglo/render/leaf_collapse.hpp>
#include <agglo/render/ray_bvh.hpp>
#include <agglo/render/render.hpp>
#include <agglo/render/sah_cost.hpp>
#include <agglo/runtime/build.hpp>
#include <agglo/runtime/bvh_recipe.hpp>
#include <agglo/scene/scene.hpp>
#include <agglo/scene/spec.hpp>

#include <embree3/rtcore.h>
#include <embree3/rtcore_builder.h>
#include <glm/vector_relational.hpp>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <new>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace {

using agglo::Box;
using agglo::BuilderKind;
using agglo::ClusterTree;
using agglo::Fnv1a64;
using agglo::NodeIndex;
using agglo::surface_area;

struct Options {
    std::vector<std::string> scenes;
    int reps = 5;
    int width = 320;
    int height = 240;
    int spp = 4;
    int render_threads = 2;
    bool skip_heap = false;
    std::string json_path;
};

[[noreturn]] void fail(const std::string& message) { throw std::runtime_error(message); }

double median(std::vector<double> values) {
    if (values.empty()) return 0;
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// ---------------------------------------------------------------------------------------------
// Embree's rtcBuildBVH, converted to a ClusterTree.

/// A binary node as Embree's callbacks build it. `bounds` are the children's boxes as Embree
/// passes them; the conversion checks each leaf's against its primitive (see to_cluster_tree).
struct EmbreeNode {
    EmbreeNode* child[2] = {nullptr, nullptr};
    std::array<float, 6> bounds[2] = {};
    std::uint32_t prim = 0;
    std::array<float, 6> prim_bounds = {}; ///< a leaf's primitive as createLeaf got it (a piece, after splits)
    bool leaf = false;
};

/// What the callbacks share. They cannot throw through Embree's C interface, so a broken
/// promise (a node of other than 2 children, a leaf of other than 1 primitive) sets a flag.
struct EmbreeBuildState {
    std::atomic<bool> bad_shape{false};
    std::atomic<int> max_thread_index{0};
    const std::vector<agglo::Triangle>* triangles = nullptr; ///< what splitPrimitive clips; null: no splits
};

/// Embree's splitPrimitive: the primitive's piece of its triangle, clipped at the plane
/// (agglo::split_bounds), so HIGH quality makes spatial splits.
void embree_split_primitive(const RTCBuildPrimitive* prim, unsigned int dimension, float position,
                            RTCBounds* left_bounds, RTCBounds* right_bounds, void* user) {
    const auto* state = static_cast<const EmbreeBuildState*>(user);
    const Box piece{{prim->lower_x, prim->lower_y, prim->lower_z}, {prim->upper_x, prim->upper_y, prim->upper_z}};
    const auto [left, right] = agglo::split_bounds((*state->triangles)[prim->primID], piece, int(dimension), position);
    for (const auto& [out, box] : {std::pair{left_bounds, left}, std::pair{right_bounds, right}}) {
        *out = {};
        out->lower_x = box.lower.x, out->lower_y = box.lower.y, out->lower_z = box.lower.z;
        out->upper_x = box.upper.x, out->upper_y = box.upper.y, out->upper_z = box.upper.z;
    }
}

void* embree_create_node(RTCThreadLocalAllocator alloc, unsigned int child_count, void* user) {
    auto* state = static_cast<EmbreeBuildState*>(user);
    if (child_count != 2) state->bad_shape.store(true, std::memory_order_relaxed);
    void* memory = rtcThreadLocalAlloc(alloc, sizeof(EmbreeNode), alignof(EmbreeNode));
    return new (memory) EmbreeNode{};
}

void embree_set_children(void* node, void** children, unsigned int child_count, void* user) {
    auto* n = static_cast<EmbreeNode*>(node);
    if (child_count != 2) static_cast<EmbreeBuildState*>(user)->bad_shape.store(true, std::memory_order_relaxed);
    for (unsigned int i = 0; i < std::min(child_count, 2u); ++i) n->child[i] = static_cast<EmbreeNode*>(children[i]);
}

void embree_set_bounds(void* node, const RTCBounds** bounds, unsigned int child_count, void*) {
    auto* n = static_cast<EmbreeNode*>(node);
    for (unsigned int i = 0; i < std::min(child_count, 2u); ++i)
        n->bounds[i] = {bounds[i]->lower_x, bounds[i]->lower_y, bounds[i]->lower_z,
                        bounds[i]->upper_x, bounds[i]->upper_y, bounds[i]->upper_z};
}

void* embree_create_leaf(RTCThreadLocalAllocator alloc, const RTCBuildPrimitive* prims, std::size_t count, void* user) {
    auto* state = static_cast<EmbreeBuildState*>(user);
    if (count != 1) state->bad_shape.store(true, std::memory_order_relaxed);
    // Which worker ran this leaf: the evidence that the 1- and 2-thread settings are honoured.
    const int index = tbb::this_task_arena::current_thread_index();
    if (index > state->max_thread_index.load(std::memory_order_relaxed))
        state->max_thread_index.store(index, std::memory_order_relaxed);
    void* memory = rtcThreadLocalAlloc(alloc, sizeof(EmbreeNode), alignof(EmbreeNode));
    auto* leaf = new (memory) EmbreeNode{};
    leaf->leaf = true;
    leaf->prim = prims[0].primID;
    leaf->prim_bounds = {prims[0].lower_x, prims[0].lower_y, prims[0].lower_z,
                         prims[0].upper_x, prims[0].upper_y, prims[0].upper_z};
    return leaf;
}

std::array<float, 6> box_key(const Box& b) {
    return {b.lower.x, b.lower.y, b.lower.z, b.upper.x, b.upper.y, b.upper.z};
}

struct BoxKeyHash {
    std::size_t operator()(const std::array<float, 6>& k) const {
        Fnv1a64 h;
        for (const float v : k) h.add(v);
        return std::size_t(h.value());
    }
};

/// The ClusterTree of Embree's node graph whose leaf `prim` fields name elements 0..boxes.size()-1:
/// internal nodes numbered in post-order (children before parents, root last), each height the
/// surface area of its box.
void number_post_order(const EmbreeNode* root, const std::vector<Box>& boxes, ClusterTree& tree) {
    const std::size_t n = boxes.size();
    struct Frame {
        const EmbreeNode* node;
        int next_child;
        NodeIndex ids[2];
        Box box;
    };
    std::vector<Frame> frames{{root, 0, {agglo::no_node, agglo::no_node}, {}}};
    NodeIndex next_id = NodeIndex(n);
    while (!frames.empty()) {
        Frame& top = frames.back();
        if (top.next_child < 2) {
            const EmbreeNode* child = top.node->child[top.next_child];
            if (child->leaf) {
                top.ids[top.next_child] = child->prim;
                const Box& b = boxes[child->prim];
                top.box = top.next_child == 0 ? b : agglo::box_union(top.box, b);
                ++top.next_child;
            } else {
                frames.push_back({child, 0, {agglo::no_node, agglo::no_node}, {}});
            }
            continue;
        }
        const NodeIndex id = next_id++;
        tree.nodes[id] = {top.ids[0], top.ids[1], surface_area(top.box)};
        const Box box = top.box;
        frames.pop_back();
        if (frames.empty()) break;
        Frame& parent = frames.back();
        parent.ids[parent.next_child] = id;
        parent.box = parent.next_child == 0 ? box : agglo::box_union(parent.box, box);
        ++parent.next_child;
    }
}

/// Converts Embree's node graph to a ClusterTree: leaf i = triangle i, internal nodes numbered
/// in post-order (children before parents, root last), each internal height the surface area of
/// its box (what our divisive builders store; monotone, so validate's strict check applies).
///
/// Leaves are named by the primID Embree hands createLeaf, except where the box Embree reports
/// for that leaf is not that primitive's box. Embree 3's Morton (LOW) path hands createLeaf the
/// primitive at the leaf's position in the *unsorted* array rather than the Morton-sorted one
/// (Embree's known bug, GitHub embree#240), so its leaves name the wrong triangles while the
/// bounds it propagates are right; the tree Embree actually built is the one its bounds
/// describe, so such leaves are re-identified by their box (among primitives with the same box
/// any one will do: they are indistinguishable to SAH and to a tracer's traversal). `relabelled`
/// counts them.
ClusterTree to_cluster_tree(const EmbreeNode* root, const std::vector<Box>& boxes, std::size_t& relabelled) {
    const std::size_t n = boxes.size();
    ClusterTree tree;
    tree.nodes.resize(2 * n - 1);
    relabelled = 0;
    if (root->leaf) {
        if (n != 1) fail("Embree returned a single leaf for " + std::to_string(n) + " primitives");
        return tree;
    }
    // Pass 1: collect (leaf node, box Embree gave it) and check them.
    std::vector<std::pair<EmbreeNode*, const std::array<float, 6>*>> leaves;
    leaves.reserve(n);
    std::vector<const EmbreeNode*> stack{root};
    std::size_t internal = 0;
    while (!stack.empty()) {
        const EmbreeNode* node = stack.back();
        stack.pop_back();
        ++internal;
        for (int c = 0; c < 2; ++c) {
            EmbreeNode* child = node->child[c];
            if (!child) fail("Embree node without a child");
            if (child->leaf) leaves.emplace_back(child, &node->bounds[c]);
            else stack.push_back(child);
        }
    }
    if (leaves.size() != n || internal != n - 1)
        fail("Embree tree has " + std::to_string(leaves.size()) + " leaves and " + std::to_string(internal) +
             " internal nodes for " + std::to_string(n) + " primitives");
    std::vector<std::uint8_t> mismatched(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const auto [leaf, bound] = leaves[i];
        if (leaf->prim >= n || box_key(boxes[leaf->prim]) != *bound) {
            mismatched[i] = 1;
            ++relabelled;
        }
    }
    if (relabelled) {
        std::vector<std::uint8_t> used(n, 0);
        for (std::size_t i = 0; i < n; ++i)
            if (!mismatched[i]) used[leaves[i].first->prim] = 1;
        std::unordered_map<std::array<float, 6>, std::vector<std::uint32_t>, BoxKeyHash> free_by_box;
        for (std::uint32_t p = 0; p < n; ++p)
            if (!used[p]) free_by_box[box_key(boxes[p])].push_back(p);
        for (std::size_t i = 0; i < n; ++i) {
            if (!mismatched[i]) continue;
            auto it = free_by_box.find(*leaves[i].second);
            if (it == free_by_box.end() || it->second.empty())
                fail("Embree leaf with a box that no unused primitive has");
            leaves[i].first->prim = it->second.back();
            it->second.pop_back();
        }
    }
    std::vector<std::uint8_t> seen(n, 0);
    for (const auto& [leaf, bound] : leaves) {
        if (seen[leaf->prim]) fail("Embree tree holds primitive " + std::to_string(leaf->prim) + " twice");
        seen[leaf->prim] = 1;
    }
    number_post_order(root, boxes, tree);
    return tree;
}

const char* quality_name(RTCBuildQuality q) {
    return q == RTC_BUILD_QUALITY_LOW ? "low" : q == RTC_BUILD_QUALITY_MEDIUM ? "medium" : "high";
}

/// A BVH over references (pieces of triangles), as spatial splits leave it: element j is the
/// piece pieces[j] of triangle source[j]; the references are in triangle order.
struct ReferenceTree {
    ClusterTree tree;
    std::vector<Box> pieces;
    std::vector<std::uint32_t> source;
};

/// Embree's graph with spatial splits to a ReferenceTree: every leaf one reference, its piece the
/// box createLeaf got, which must lie inside its triangle's box.
ReferenceTree to_reference_tree(EmbreeNode* root, const std::vector<Box>& boxes) {
    if (root->leaf) fail("Embree returned a single leaf for " + std::to_string(boxes.size()) + " primitives");
    std::vector<EmbreeNode*> leaves;
    std::vector<EmbreeNode*> stack{root};
    while (!stack.empty()) {
        EmbreeNode* node = stack.back();
        stack.pop_back();
        if (node->leaf) {
            leaves.push_back(node);
            continue;
        }
        for (EmbreeNode* child : node->child) {
            if (!child) fail("Embree node without a child");
            stack.push_back(child);
        }
    }
    std::stable_sort(leaves.begin(), leaves.end(),
                     [](const EmbreeNode* a, const EmbreeNode* b) { return a->prim < b->prim; });
    ReferenceTree r;
    std::vector<std::uint8_t> seen(boxes.size(), 0);
    for (std::size_t j = 0; j < leaves.size(); ++j) {
        const auto& b = leaves[j]->prim_bounds;
        const Box piece{{b[0], b[1], b[2]}, {b[3], b[4], b[5]}};
        const std::uint32_t triangle = leaves[j]->prim;
        if (triangle >= boxes.size()) fail("Embree leaf names primitive " + std::to_string(triangle));
        const Box& whole = boxes[triangle];
        if (glm::any(glm::lessThan(piece.lower, whole.lower)) || glm::any(glm::greaterThan(piece.upper, whole.upper)))
            fail("Embree leaf piece outside its triangle's box");
        seen[triangle] = 1;
        r.pieces.push_back(piece);
        r.source.push_back(triangle);
        leaves[j]->prim = std::uint32_t(j);
    }
    if (std::find(seen.begin(), seen.end(), 0) != seen.end()) fail("Embree tree with spatial splits lost a triangle");
    r.tree.nodes.resize(2 * leaves.size() - 1);
    number_post_order(root, r.pieces, r.tree);
    return r;
}

struct EmbreeResult {
    double seconds = 0;
    ClusterTree tree;
    std::size_t relabelled = 0;
    int threads_seen = 0;
    ReferenceTree references; ///< with spatial splits, instead of tree
};

void embree_error(void* user, RTCError code, const char* message) {
    auto* text = static_cast<std::string*>(user);
    if (text->empty()) *text = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

/// One rtcBuildBVH on a device of `threads` threads, run inside an arena of as many; given the
/// triangles, at HIGH quality with spatial splits (room for twice as many references).
EmbreeResult embree_build(const std::vector<Box>& boxes, RTCBuildQuality quality, int threads,
                          const std::vector<agglo::Triangle>* split_triangles = nullptr) {
    // The device is made and released per build: Embree's "threads=N" (TBB tasking) installs a
    // process-wide tbb::global_control while the device lives, and a live 1-thread device would
    // cap every later 2-thread run, ours included.
    const std::string config = "threads=" + std::to_string(threads);
    RTCDevice device = rtcNewDevice(config.c_str());
    if (!device) fail("rtcNewDevice(\"" + config + "\") failed");
    std::string error;
    rtcSetDeviceErrorFunction(device, embree_error, &error);
    RTCBVH bvh = rtcNewBVH(device);

    std::vector<RTCBuildPrimitive> prims(split_triangles ? 2 * boxes.size() : boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i) {
        const Box& b = boxes[i];
        prims[i] = {b.lower.x, b.lower.y, b.lower.z, 0u, b.upper.x, b.upper.y, b.upper.z, std::uint32_t(i)};
    }
    EmbreeBuildState state;
    state.triangles = split_triangles;
    RTCBuildArguments args = rtcDefaultBuildArguments();
    args.buildQuality = quality;
    args.maxBranchingFactor = 2;
    // One triangle per leaf, like every ClusterTree; the default maxDepth of 32 is far too small
    // for single-triangle leaves on millions of triangles (Embree throws "depth limit reached").
    args.maxDepth = 1024;
    args.minLeafSize = 1;
    args.maxLeafSize = 1;
    args.sahBlockSize = 1;
    // agglo::sah_cost's constants (traversal 0.5, intersection 1). With one-primitive leaves they
    // cannot change a split (the SAH split cost compares child areas times counts), only the
    // leaf-or-split decision that maxLeafSize = 1 already forces; set for consistency.
    args.traversalCost = 0.5f;
    args.intersectionCost = 1.0f;
    args.bvh = bvh;
    args.primitives = prims.data();
    args.primitiveCount = boxes.size();
    // Without a splitPrimitive callback and spare capacity Embree 3.13's HIGH runs the same
    // binned SAH builder as MEDIUM (spatial splits need both). With them a triangle may sit in
    // several leaves, so the result is a ReferenceTree, not a ClusterTree over the triangles.
    args.primitiveArrayCapacity = prims.size();
    args.createNode = embree_create_node;
    args.setNodeChildren = embree_set_children;
    args.setNodeBounds = embree_set_bounds;
    args.createLeaf = embree_create_leaf;
    args.splitPrimitive = split_triangles ? embree_split_primitive : nullptr;
    args.buildProgress = nullptr;
    args.userPtr = &state;

    EmbreeResult result;
    void* root = nullptr;
    {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        tbb::task_arena arena(threads);
        arena.execute([&] {
            const auto start = std::chrono::steady_clock::now();
            root = rtcBuildBVH(&args);
            result.seconds = seconds_since(start);
        });
    }
    if (!error.empty() || !root) {
        rtcReleaseBVH(bvh);
        rtcReleaseDevice(device);
        fail(std::string("rtcBuildBVH ") + quality_name(quality) + ": " + (error.empty() ? "returned null" : error));
    }
    if (state.bad_shape) fail("Embree built a node of more than 2 children or a leaf of more than 1 primitive");
    result.threads_seen = state.max_thread_index.load() + 1;
    if (split_triangles) result.references = to_reference_tree(static_cast<EmbreeNode*>(root), boxes);
    else result.tree = to_cluster_tree(static_cast<const EmbreeNode*>(root), boxes, result.relabelled);
    rtcReleaseBVH(bvh); // frees the nodes (rtcThreadLocalAlloc memory)
    rtcReleaseDevice(device);
    return result;
}

// ---------------------------------------------------------------------------------------------
// Our builders.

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

/// Rounds of reinsertion, then treelet sweeps (TreeletConfig's 7 leaves), of the "+ pass" columns.
constexpr std::uint32_t pass_rounds = 8, treelet_rounds = 3;

double agglo_pass(const ClusterTree& input, const std::vector<Box>& boxes, int threads, ClusterTree& tree) {
    agglo::BvhRecipe pass;
    pass.reinsertion_rounds = pass_rounds;
    pass.treelet_rounds = treelet_rounds;
    return agglo_recipe(pass, boxes, threads, tree, &input);
}

/// The kept cluster size of the "hybrid" columns (optimize/hybrid_top.hpp, its other defaults).
constexpr std::size_t hybrid_cluster_size = 8;

double agglo_hybrid(const ClusterTree& input, const std::vector<Box>& boxes, int threads, ClusterTree& tree) {
    agglo::BvhRecipe hybrid;
    hybrid.hybrid_size = hybrid_cluster_size;
    return agglo_recipe(hybrid, boxes, threads, tree, &input);
}

// ---------------------------------------------------------------------------------------------
// One scene.

/// The builds of the table, in column order.
enum Column : int {
    binned_1t,
    binned_2t,
    heap,
    local,
    parallel_1t,
    parallel_2t,
    ploc_1t,
    ploc_2t,
    aac_hq_1t,
    aac_hq_2t,
    aac_fast_1t,
    aac_fast_2t,
    aac_d8_1t,
    aac_d8_2t,
    aac_d18_1t,
    aac_d18_2t,
    aac_d20_1t,
    aac_d20_2t,
    pass_1t, ///< the pass alone, over the locally-ordered tree
    pass_2t,
    hybrid_1t, ///< the hybrid top alone (S = 8), over the locally-ordered tree
    hybrid_2t,
    hybrid_pass_1t, ///< the pass alone, over the hybrid tree
    hybrid_pass_2t,
    low_1t,
    low_2t,
    medium_1t,
    medium_2t,
    high_1t,
    high_2t,
    column_count
};
constexpr std::array<const char*, column_count> column_names{"binned-sah 1T",
                                                             "binned-sah 2T",
                                                             "heap",
                                                             "local",
                                                             "parallel 1T",
                                                             "parallel 2T",
                                                             "ploc r=16 1T",
                                                             "ploc r=16 2T",
                                                             "aac hq 1T",
                                                             "aac hq 2T",
                                                             "aac fast 1T",
                                                             "aac fast 2T",
                                                             "aac d=8 e=0.2 1T",
                                                             "aac d=8 e=0.2 2T",
                                                             "aac d=18 e=0.2 1T",
                                                             "aac d=18 e=0.2 2T",
                                                             "aac d=20 e=0.2 1T",
                                                             "aac d=20 e=0.2 2T",
                                                             "pass 8+t3 on local 1T",
                                                             "pass 8+t3 on local 2T",
                                                             "hybrid 8 on local 1T",
                                                             "hybrid 8 on local 2T",
                                                             "pass 8+t3 on hybrid 1T",
                                                             "pass 8+t3 on hybrid 2T",
                                                             "embree low 1T",
                                                             "embree low 2T",
                                                             "embree medium 1T",
                                                             "embree medium 2T",
                                                             "embree high 1T",
                                                             "embree high 2T"};
constexpr std::array<const char*, column_count> column_keys{"binned_1t",
                                                            "binned_2t",
                                                            "heap",
                                                            "local",
                                                            "parallel_1t",
                                                            "parallel_2t",
                                                            "ploc_1t",
                                                            "ploc_2t",
                                                            "aac_hq_1t",
                                                            "aac_hq_2t",
                                                            "aac_fast_1t",
                                                            "aac_fast_2t",
                                                            "aac_d8_e0.2_1t",
                                                            "aac_d8_e0.2_2t",
                                                            "aac_d18_e0.2_1t",
                                                            "aac_d18_e0.2_2t",
                                                            "aac_d20_e0.2_1t",
                                                            "aac_d20_e0.2_2t",
                                                            "pass8t3_local_1t",
                                                            "pass8t3_local_2t",
                                                            "hybrid8_local_1t",
                                                            "hybrid8_local_2t",
                                                            "pass8t3_hybrid_1t",
                                                            "pass8t3_hybrid_2t",
                                                            "embree_low_1t",
                                                            "embree_low_2t",
                                                            "embree_medium_1t",
                                                            "embree_medium_2t",
                                                            "embree_high_1t",
                                                            "embree_high_2t"};

/// The approximate columns (1T, then 2T) with their knobs: PLOC at its default radius, AAC at
/// the paper's HQ (delta 20, epsilon 0.1) and fast (4, 0.2) settings and at three between them
/// that the sweeps of perf/RESULTS.md single out (delta 8, 18 and 20 at epsilon 0.2).
struct ApproximateColumn {
    Column one_thread;
    BuilderKind builder;
    agglo::BuilderKnobs knobs;
};
const std::array<ApproximateColumn, 6> approximate_columns{{{ploc_1t, BuilderKind::ploc, {16, {}, {}, {}}},
                                                            {aac_hq_1t, BuilderKind::aac, {{}, 20, 0.1, {}}},
                                                            {aac_fast_1t, BuilderKind::aac, {{}, 4, 0.2, {}}},
                                                            {aac_d8_1t, BuilderKind::aac, {{}, 8, 0.2, {}}},
                                                            {aac_d18_1t, BuilderKind::aac, {{}, 18, 0.2, {}}},
                                                            {aac_d20_1t, BuilderKind::aac, {{}, 20, 0.2, {}}}}};

/// The trees that are ray cast, in column order.
enum Traced : int {
    traced_agglo,
    traced_binned,
    traced_pass,
    traced_medium,
    traced_high,
    traced_hybrid,
    traced_hybrid_pass,
    traced_agglo_leaves,
    traced_medium_leaves,
    traced_spatial,
    traced_count
};
constexpr std::array<const char*, traced_count> traced_keys{
    "agglomerative",          "binned_sah",        "greedy_pass8t3",
    "embree_medium",          "embree_high",       "greedy_hybrid8",
    "greedy_hybrid8_pass8t3", "greedy_sah_leaves", "embree_medium_sah_leaves",
    "embree_high_spatial"};
/// The two trees whose leaves are also collapsed (render/leaf_collapse.hpp, default settings).
enum Collapsed : int { collapsed_greedy, collapsed_medium, collapsed_count };

struct SceneResult {
    std::string scene;
    std::size_t triangles = 0;
    double load_seconds = 0;
    std::array<double, column_count> build_ms{};    ///< medians; < 0: not run
    std::array<double, column_count> sah{};         ///< SAH cost of each column's first tree
    std::array<bool, column_count> deterministic{}; ///< same tree (hash) in every repetition
    std::array<int, column_count> threads_seen{};   ///< Embree: workers that made leaves
    std::size_t low_relabelled = 0;                 ///< Embree LOW leaves re-identified by box
    bool embree_1t_2t_same = true;                  ///< Embree trees equal at 1 and 2 threads
    bool high_equals_medium = true;
    std::array<double, traced_count> render_ms{};
    std::array<double, traced_count> nodes_per_ray{};
    std::array<double, traced_count> tests_per_ray{};
    std::array<double, collapsed_count> collapsed_sah{};   ///< collapse_leaves's cost
    std::array<std::size_t, collapsed_count> leaf_count{}; ///< leaves after the collapse
    std::array<double, collapsed_count> collapse_ms{};     ///< collapse_leaves alone, median of R
    std::array<double, 2> spatial_ms{};                    ///< Embree HIGH with spatial splits, 1T and 2T, median
    double spatial_sah = 0;                                ///< sah_cost over its references
    std::size_t spatial_references = 0;
    bool spatial_1t_2t_same = true; ///< same references and tree at 1 and 2 threads
    std::uint64_t rays = 0;
    std::uint64_t image_hash = 0;
};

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

    // Untimed warm-up: Embree initialises itself lazily on first use and TBB starts its worker on
    // the first 2-thread arena; neither belongs in the first repetition's figures.
    (void)embree_build(boxes, RTC_BUILD_QUALITY_LOW, 2);

    std::array<std::vector<double>, column_count> times;
    std::array<ClusterTree, column_count> first;
    std::array<std::uint64_t, column_count> first_hash{};
    r.deterministic.fill(true);
    r.threads_seen.fill(0);
    std::array<std::vector<double>, 2> spatial_times;
    ReferenceTree spatial;
    for (int rep = 0; rep < options.reps; ++rep) {
        for (int c = 0; c < column_count; ++c) {
            if (c == heap && options.skip_heap) continue;
            ClusterTree tree;
            double seconds = 0;
            switch (c) {
            case binned_1t: seconds = agglo_build(BuilderKind::binned_sah, boxes, 1, tree); break;
            case binned_2t: seconds = agglo_build(BuilderKind::binned_sah, boxes, 2, tree); break;
            case heap: seconds = agglo_build(BuilderKind::heap, boxes, 1, tree); break;
            case local: seconds = agglo_build(BuilderKind::local, boxes, 1, tree); break;
            case parallel_1t: seconds = agglo_build(BuilderKind::parallel, boxes, 1, tree); break;
            case parallel_2t: seconds = agglo_build(BuilderKind::parallel, boxes, 2, tree); break;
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
                seconds = agglo_build(a.builder, boxes, (c - ploc_1t) % 2 + 1, tree, a.knobs);
                break;
            }
            case pass_1t:
            case pass_2t: seconds = agglo_pass(first[local], boxes, c - pass_1t + 1, tree); break;
            case hybrid_1t:
            case hybrid_2t: seconds = agglo_hybrid(first[local], boxes, c - hybrid_1t + 1, tree); break;
            case hybrid_pass_1t:
            case hybrid_pass_2t: seconds = agglo_pass(first[hybrid_1t], boxes, c - hybrid_pass_1t + 1, tree); break;
            default: {
                const int q = (c - low_1t) / 2;
                const int threads = (c - low_1t) % 2 + 1;
                const RTCBuildQuality quality = q == 0   ? RTC_BUILD_QUALITY_LOW
                                                : q == 1 ? RTC_BUILD_QUALITY_MEDIUM
                                                         : RTC_BUILD_QUALITY_HIGH;
                EmbreeResult e = embree_build(boxes, quality, threads);
                seconds = e.seconds;
                tree = std::move(e.tree);
                r.threads_seen[c] = std::max(r.threads_seen[c], e.threads_seen);
                if (quality == RTC_BUILD_QUALITY_LOW) r.low_relabelled = std::max(r.low_relabelled, e.relabelled);
            }
            }
            times[c].push_back(seconds);
            if (rep == 0) {
                // Approximate trees may invert heights; every other tree has monotone ones.
                const bool approximate = c >= ploc_1t && c < low_1t;
                if (const agglo::Validation v = agglo::validate(tree, boxes.size(), !approximate); !v)
                    fail(spec + ": " + column_names[c] + " tree is invalid: " + v.problem);
                first_hash[c] = agglo::tree_hash(tree);
                first[c] = std::move(tree);
            } else if (agglo::tree_hash(tree) != first_hash[c]) {
                r.deterministic[c] = false;
            }
        }
        // Embree HIGH with spatial splits, in the same repetition: its tree is over references.
        for (int threads : {1, 2}) {
            EmbreeResult e = embree_build(boxes, RTC_BUILD_QUALITY_HIGH, threads, &scene.triangles);
            spatial_times[std::size_t(threads - 1)].push_back(e.seconds);
            if (rep > 0) continue;
            if (const agglo::Validation v = agglo::validate(e.references.tree, e.references.pieces.size()); !v)
                fail(spec + ": Embree's tree with spatial splits is invalid: " + v.problem);
            if (threads == 1) spatial = std::move(e.references);
            else
                r.spatial_1t_2t_same = agglo::tree_hash(e.references.tree) == agglo::tree_hash(spatial.tree) &&
                                       e.references.source == spatial.source;
        }
        std::fprintf(stderr, "[%s] build repetition %d/%d done\n", spec.c_str(), rep + 1, options.reps);
    }
    for (int c = 0; c < column_count; ++c) r.build_ms[c] = times[c].empty() ? -1.0 : 1e3 * median(times[c]);
    for (std::size_t t = 0; t < 2; ++t) r.spatial_ms[t] = 1e3 * median(spatial_times[t]);
    r.spatial_sah = agglo::sah_cost(spatial.tree, spatial.pieces);
    r.spatial_references = spatial.pieces.size();

    // The greedy builders compute one tree; ours are deterministic for any thread count.
    if (!options.skip_heap && !agglo::identical(first[heap], first[local]))
        fail(spec + ": heap and locally-ordered trees differ");
    if (!agglo::identical(first[parallel_1t], first[local])) fail(spec + ": parallel and locally-ordered trees differ");
    if (!agglo::bitwise_equal(first[parallel_1t], first[parallel_2t]))
        fail(spec + ": parallel tree differs between 1 and 2 threads");
    if (!agglo::bitwise_equal(first[binned_1t], first[binned_2t]))
        fail(spec + ": binned SAH tree differs between 1 and 2 threads");
    if (!agglo::bitwise_equal(first[pass_1t], first[pass_2t]))
        fail(spec + ": the pass differs between 1 and 2 threads");
    if (agglo::sah_cost(first[pass_1t], boxes) > agglo::sah_cost(first[local], boxes))
        fail(spec + ": the pass raised the SAH cost");
    if (!agglo::bitwise_equal(first[hybrid_1t], first[hybrid_2t]))
        fail(spec + ": the hybrid top differs between 1 and 2 threads");
    if (!agglo::bitwise_equal(first[hybrid_pass_1t], first[hybrid_pass_2t]))
        fail(spec + ": the pass over the hybrid differs between 1 and 2 threads");
    for (const ApproximateColumn& a : approximate_columns)
        if (!agglo::bitwise_equal(first[a.one_thread], first[a.one_thread + 1]))
            fail(spec + ": " + column_names[a.one_thread] + " tree differs between 1 and 2 threads");
    for (int c = 0; c < column_count; ++c) {
        if (c == heap && options.skip_heap) continue;
        if (!r.deterministic[c] && c < low_1t) fail(spec + ": " + column_names[c] + " is not deterministic");
        r.sah[c] = agglo::sah_cost(first[c], boxes);
    }
    if (options.skip_heap) r.sah[heap] = -1;
    for (int c = low_1t; c < column_count; c += 2)
        if (first_hash[c] != first_hash[c + 1]) r.embree_1t_2t_same = false;
    r.high_equals_medium = first_hash[high_2t] == first_hash[medium_2t];

    // Only the traced trees are needed from here on; at millions of triangles the others are
    // hundreds of MB that the four RayBvh copies below would otherwise sit on top of.
    for (int c = 0; c < column_count; ++c)
        if (c != local && c != binned_1t && c != pass_1t && c != hybrid_1t && c != hybrid_pass_1t && c != medium_2t &&
            c != high_2t)
            first[c] = ClusterTree{};

    // The SAH leaf collapse of the greedy and the Embree MEDIUM tree, timed alone.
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

    // Ray casting: the same tracer through every traced tree.
    const std::array<const ClusterTree*, traced_count> traced{
        &first[local],     &first[binned_1t],      &first[pass_1t], &first[medium_2t], &first[high_2t],
        &first[hybrid_1t], &first[hybrid_pass_1t], &first[local],   &first[medium_2t]};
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
    return r;
}

// ---------------------------------------------------------------------------------------------
// Output.

std::string fixed(double value, int digits) {
    if (value < 0) return "-";
    char text[64];
    std::snprintf(text, sizeof(text), "%.*f", digits, value);
    return text;
}

std::string with_commas(std::size_t value) {
    std::string digits = std::to_string(value), out;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

/// A short table name: a file's stem, a level's map name; generators as given.
std::string display_name(const std::string& spec) {
    if (spec.starts_with("subdivide:")) {
        const std::size_t colon = spec.find(':', 10);
        if (colon != std::string::npos) return spec.substr(0, colon + 1) + display_name(spec.substr(colon + 1));
    }
    if (spec.find('/') == std::string::npos && spec.find('.') == std::string::npos) return spec;
    std::string name = spec.substr(spec.find_last_of('/') + 1);
    if (const std::size_t dot = name.find_last_of('.'); dot != std::string::npos && dot > 0) name.resize(dot);
    return name;
}

std::string ratio(double a, double b) { return a < 0 || b <= 0 ? "-" : fixed(a / b, 3); }

void print_tables(const std::vector<SceneResult>& results, const Options& o) {
    std::printf("\n### Build time, ms (median of %d; 1T/2T = threads)\n\n", o.reps);
    std::printf("| scene | triangles |");
    for (const char* name : column_names) std::printf(" %s |", name);
    std::printf("\n|---|---:|");
    for (int c = 0; c < column_count; ++c) std::printf("---:|");
    std::printf("\n");
    for (const SceneResult& r : results) {
        std::printf("| %s | %s |", display_name(r.scene).c_str(), with_commas(r.triangles).c_str());
        for (double ms : r.build_ms) std::printf(" %s |", fixed(ms, ms < 100 ? 2 : 1).c_str());
        std::printf("\n");
    }

    std::printf(
        "\n### SAH cost (agglo::sah_cost: traversal 0.5, intersection 1, one triangle per leaf) and ratios\n\n");
    std::printf(
        "| scene | agglomerative | binned SAH | Embree LOW | Embree MEDIUM | Embree HIGH | agglo / binned SAH | "
        "agglo / Embree HIGH SAH | parallel 2T / Embree MEDIUM 2T build | agglo / binned ray time |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const SceneResult& r : results) {
        std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", display_name(r.scene).c_str(),
                    fixed(r.sah[local], 2).c_str(), fixed(r.sah[binned_1t], 2).c_str(), fixed(r.sah[low_2t], 2).c_str(),
                    fixed(r.sah[medium_2t], 2).c_str(), fixed(r.sah[high_2t], 2).c_str(),
                    ratio(r.sah[local], r.sah[binned_1t]).c_str(), ratio(r.sah[local], r.sah[high_2t]).c_str(),
                    ratio(r.build_ms[parallel_2t], r.build_ms[medium_2t]).c_str(),
                    ratio(r.render_ms[traced_agglo], r.render_ms[traced_binned]).c_str());
    }

    std::printf("\n### Approximate builders against the exact greedy tree and Embree MEDIUM (goal: SAH excess "
                "<= 2%% at <= 1.0x Embree MEDIUM's build time, at 1 and at 2 threads)\n\n");
    std::printf("| scene | setting | SAH cost | excess over greedy | build / Embree MEDIUM 1T | build / Embree MEDIUM "
                "2T | goal met |\n");
    std::printf("|---|---|---:|---:|---:|---:|---|\n");
    for (const SceneResult& r : results)
        for (const ApproximateColumn& a : approximate_columns) {
            const int c = a.one_thread;
            const double excess = r.sah[local] > 0 ? r.sah[c] / r.sah[local] - 1.0 : 0.0;
            const double one = r.build_ms[c] / r.build_ms[medium_1t], two = r.build_ms[c + 1] / r.build_ms[medium_2t];
            std::string setting = column_names[c];
            setting.resize(setting.size() - 3); // without " 1T"
            std::printf("| %s | %s | %s | %+.2f%% | %s | %s | %s |\n", display_name(r.scene).c_str(), setting.c_str(),
                        fixed(r.sah[c], 2).c_str(), 100.0 * excess, fixed(one, 3).c_str(), fixed(two, 3).c_str(),
                        excess <= 0.02 && one <= 1.0 && two <= 1.0 ? "yes" : "no");
        }

    std::printf(
        "\n### Ray casting with our tracer (%dx%d, %d spp, eye + shadow rays, %d threads; time median of %d)\n\n",
        o.width, o.height, o.spp, o.render_threads, o.reps);
    std::printf(
        "| scene | rays | ms agglo | ms binned | ms greedy + pass | ms Embree MED | ms Embree HIGH | nodes/ray "
        "agglo | binned | greedy + pass | Embree MED | Embree HIGH | tri tests/ray agglo | binned | greedy + pass "
        "| Embree MED | Embree HIGH |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const SceneResult& r : results) {
        std::printf("| %s | %s |", display_name(r.scene).c_str(), with_commas(r.rays).c_str());
        for (int t = 0; t < traced_hybrid; ++t) std::printf(" %s |", fixed(r.render_ms[t], 1).c_str());
        for (int t = 0; t < traced_hybrid; ++t) std::printf(" %s |", fixed(r.nodes_per_ray[t], 2).c_str());
        for (int t = 0; t < traced_hybrid; ++t) std::printf(" %s |", fixed(r.tests_per_ray[t], 2).c_str());
        std::printf("\n");
    }

    std::printf("\n### SAH leaf collapse (render/leaf_collapse.hpp: up to 8 triangles per leaf, traversal 0.5, "
                "intersection 1), apart from the one-triangle-per-leaf tables\n\n");
    std::printf("| scene | greedy SAH, 1 / leaf | greedy + leaves SAH | Embree MEDIUM SAH, 1 / leaf | MEDIUM + leaves "
                "SAH | leaves / triangles greedy, MEDIUM | ray ms greedy + leaves | MEDIUM + leaves | ratio | "
                "nodes/ray greedy + leaves, MEDIUM + leaves | tri tests/ray | collapse ms greedy, MEDIUM |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const SceneResult& r : results) {
        const double n = double(r.triangles);
        std::printf(
            "| %s | %s | %s | %s | %s | %s, %s | %s | %s | %s | %s, %s | %s, %s | %s, %s |\n",
            display_name(r.scene).c_str(), fixed(r.sah[local], 2).c_str(),
            fixed(r.collapsed_sah[collapsed_greedy], 2).c_str(), fixed(r.sah[medium_2t], 2).c_str(),
            fixed(r.collapsed_sah[collapsed_medium], 2).c_str(),
            fixed(double(r.leaf_count[collapsed_greedy]) / n, 3).c_str(),
            fixed(double(r.leaf_count[collapsed_medium]) / n, 3).c_str(),
            fixed(r.render_ms[traced_agglo_leaves], 1).c_str(), fixed(r.render_ms[traced_medium_leaves], 1).c_str(),
            ratio(r.render_ms[traced_agglo_leaves], r.render_ms[traced_medium_leaves]).c_str(),
            fixed(r.nodes_per_ray[traced_agglo_leaves], 2).c_str(),
            fixed(r.nodes_per_ray[traced_medium_leaves], 2).c_str(),
            fixed(r.tests_per_ray[traced_agglo_leaves], 2).c_str(),
            fixed(r.tests_per_ray[traced_medium_leaves], 2).c_str(), fixed(r.collapse_ms[collapsed_greedy], 2).c_str(),
            fixed(r.collapse_ms[collapsed_medium], 2).c_str());
    }

    std::printf("\n### Greedy + pass (%u rounds of reinsertion, then %u treelet sweeps) against Embree MEDIUM (last "
                "column: SAH cost <= 0.92x and ray time <= 0.95x Embree MEDIUM's)\n\n",
                pass_rounds, treelet_rounds);
    std::printf(
        "| scene | greedy SAH | greedy + pass SAH | Embree MEDIUM SAH | SAH / MEDIUM | ray ms / MEDIUM | local build "
        "+ pass 1T / MEDIUM 1T | parallel 2T + pass 2T / MEDIUM 2T | pass ms 1T / 2T | goal met |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for (const SceneResult& r : results) {
        const double sah = r.sah[pass_1t] / r.sah[medium_2t];
        const double ray = r.render_ms[traced_pass] / r.render_ms[traced_medium];
        std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s |\n", display_name(r.scene).c_str(),
                    fixed(r.sah[local], 2).c_str(), fixed(r.sah[pass_1t], 2).c_str(),
                    fixed(r.sah[medium_2t], 2).c_str(), fixed(sah, 3).c_str(), fixed(ray, 3).c_str(),
                    ratio(r.build_ms[local] + r.build_ms[pass_1t], r.build_ms[medium_1t]).c_str(),
                    ratio(r.build_ms[parallel_2t] + r.build_ms[pass_2t], r.build_ms[medium_2t]).c_str(),
                    fixed(r.build_ms[pass_1t], 1).c_str(), fixed(r.build_ms[pass_2t], 1).c_str(),
                    sah <= 0.92 && ray <= 0.95 ? "yes" : "no");
    }

    std::printf("\n### Greedy + hybrid top (S = %zu, optimize/hybrid_top.hpp), then + pass (%u + %u), against "
                "Embree MEDIUM (the same test in the last column)\n\n",
                hybrid_cluster_size, pass_rounds, treelet_rounds);
    std::printf("| scene | greedy SAH | hybrid SAH | hybrid + pass SAH | hybrid / MEDIUM SAH | hybrid + pass / MEDIUM "
                "SAH | hybrid ray ms / MEDIUM | hybrid + pass ray ms / MEDIUM | local + hybrid + pass 1T / MEDIUM 1T | "
                "parallel 2T + hybrid 2T + pass 2T / MEDIUM 2T | hybrid ms 1T / 2T | goal met (hybrid + pass) |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for (const SceneResult& r : results) {
        const double sah = r.sah[hybrid_pass_1t] / r.sah[medium_2t];
        const double ray = r.render_ms[traced_hybrid_pass] / r.render_ms[traced_medium];
        std::printf(
            "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s |\n", display_name(r.scene).c_str(),
            fixed(r.sah[local], 2).c_str(), fixed(r.sah[hybrid_1t], 2).c_str(), fixed(r.sah[hybrid_pass_1t], 2).c_str(),
            ratio(r.sah[hybrid_1t], r.sah[medium_2t]).c_str(), fixed(sah, 3).c_str(),
            ratio(r.render_ms[traced_hybrid], r.render_ms[traced_medium]).c_str(), fixed(ray, 3).c_str(),
            ratio(r.build_ms[local] + r.build_ms[hybrid_1t] + r.build_ms[hybrid_pass_1t], r.build_ms[medium_1t])
                .c_str(),
            ratio(r.build_ms[parallel_2t] + r.build_ms[hybrid_2t] + r.build_ms[hybrid_pass_2t], r.build_ms[medium_2t])
                .c_str(),
            fixed(r.build_ms[hybrid_1t], 1).c_str(), fixed(r.build_ms[hybrid_2t], 1).c_str(),
            sah <= 0.92 && ray <= 0.95 ? "yes" : "no");
    }

    std::printf(
        "\n### Embree HIGH with spatial splits (splitPrimitive: agglo::split_bounds clips the triangle; room for "
        "2x references), the strongest divisive reference: its leaves hold pieces of triangles\n\n");
    std::printf("| scene | references / triangles | SAH cost (over the pieces) | / Embree MEDIUM SAH | greedy + pass / "
                "spatial SAH | hybrid + pass / spatial SAH | ray ms | / MEDIUM ray | greedy + pass / spatial ray | "
                "hybrid + pass / spatial ray | build ms 1T / 2T | / MEDIUM 1T, 2T | same at 1T and 2T |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for (const SceneResult& r : results) {
        std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s, %s | %s |\n",
                    display_name(r.scene).c_str(), fixed(double(r.spatial_references) / double(r.triangles), 3).c_str(),
                    fixed(r.spatial_sah, 2).c_str(), ratio(r.spatial_sah, r.sah[medium_2t]).c_str(),
                    ratio(r.sah[pass_1t], r.spatial_sah).c_str(), ratio(r.sah[hybrid_pass_1t], r.spatial_sah).c_str(),
                    fixed(r.render_ms[traced_spatial], 1).c_str(),
                    ratio(r.render_ms[traced_spatial], r.render_ms[traced_medium]).c_str(),
                    ratio(r.render_ms[traced_pass], r.render_ms[traced_spatial]).c_str(),
                    ratio(r.render_ms[traced_hybrid_pass], r.render_ms[traced_spatial]).c_str(),
                    fixed(r.spatial_ms[0], 1).c_str(), fixed(r.spatial_ms[1], 1).c_str(),
                    ratio(r.spatial_ms[0], r.build_ms[medium_1t]).c_str(),
                    ratio(r.spatial_ms[1], r.build_ms[medium_2t]).c_str(), r.spatial_1t_2t_same ? "yes" : "no");
    }

    std::printf("\nChecks passed: heap = locally-ordered = parallel tree (identical)%s; parallel, binned SAH, "
                "PLOC, AAC, the pass and the hybrid bit-identical at 1 and 2 threads; the pass never raises the SAH "
                "cost; every tree valid; every traced BVH gives the same image and "
                "primary hits.\n",
                o.skip_heap ? " (heap skipped)" : "");
    for (const SceneResult& r : results) {
        std::printf(
            "- %s: Embree threads seen (1T/2T builds) low %d/%d, medium %d/%d, high %d/%d; Embree trees same "
            "at 1T and 2T: %s; same in every repetition: %s; HIGH tree = MEDIUM tree: %s; LOW leaves "
            "re-identified by box (Embree's known bug, GitHub embree#240): %zu; image hash %016llx\n",
            display_name(r.scene).c_str(), r.threads_seen[low_1t], r.threads_seen[low_2t], r.threads_seen[medium_1t],
            r.threads_seen[medium_2t], r.threads_seen[high_1t], r.threads_seen[high_2t],
            r.embree_1t_2t_same ? "yes" : "no",
            std::all_of(r.deterministic.begin(), r.deterministic.end(), [](bool b) { return b; }) ? "yes" : "no",
            r.high_equals_medium ? "yes" : "no", r.low_relabelled, static_cast<unsigned long long>(r.image_hash));
    }
}

std::string json_line(const SceneResult& r, const Options& o) {
    using nlohmann::ordered_json;
    auto measured = [](double v) { return v < 0 ? ordered_json(nullptr) : ordered_json(v); }; // -1: not run
    ordered_json json;
    json["scene"] = r.scene;
    json["triangles"] = r.triangles;
    json["reps"] = o.reps;
    for (int c = 0; c < column_count; ++c) json["build_ms"][column_keys[c]] = measured(r.build_ms[c]);
    for (int c = 0; c < column_count; ++c) json["sah"][column_keys[c]] = measured(r.sah[c]);
    ordered_json& render = json["render"];
    render["width"] = o.width;
    render["height"] = o.height;
    render["spp"] = o.spp;
    render["threads"] = o.render_threads;
    render["rays"] = r.rays;
    for (int t = 0; t < traced_count; ++t)
        render[traced_keys[t]] = {
            {"ms", r.render_ms[t]}, {"nodes_per_ray", r.nodes_per_ray[t]}, {"tests_per_ray", r.tests_per_ray[t]}};
    for (int k = 0; k < collapsed_count; ++k)
        json["leaf_collapse"][k == collapsed_greedy ? "greedy" : "embree_medium"] = {
            {"sah", r.collapsed_sah[k]}, {"leaves", r.leaf_count[k]}, {"ms", r.collapse_ms[k]}};
    char hash[32];
    std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(r.image_hash));
    json["image_hash"] = hash;
    json["embree_low_relabelled"] = r.low_relabelled;
    json["embree_1t_2t_same"] = r.embree_1t_2t_same;
    json["embree_high_equals_medium"] = r.high_equals_medium;
    json["embree_high_spatial"] = {{"build_ms_1t", r.spatial_ms[0]},
                                   {"build_ms_2t", r.spatial_ms[1]},
                                   {"sah", r.spatial_sah},
                                   {"references", r.spatial_references},
                                   {"same_at_1t_2t", r.spatial_1t_2t_same}};
    return json.dump();
}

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
        std::vector<SceneResult> results;
        for (const std::string& spec : options.scenes) {
            results.push_back(run_scene(spec, options));
            if (json) {
                std::fprintf(json, "%s\n", json_line(results.back(), options).c_str());
                std::fflush(json);
            }
        }
        if (json) std::fclose(json);
        print_tables(results, options);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "agglo_bench_bvh: FAILED: %s\n%s", e.what(), usage);
        return 1;
    }
}
