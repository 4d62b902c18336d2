// The Embree peer: rtcBuildBVH's callbacks, and its node graph converted to a ClusterTree
// (embree_bvh.hpp).

#include "peers/embree_bvh.hpp"

#include "agglo/stopwatch.hpp"

#include <agglo/core/error.hpp>
#include <agglo/core/hash.hpp>

#include <glm/vector_relational.hpp>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <new>
#include <string>
#include <unordered_map>
#include <utility>

namespace agglo::peers {

namespace {

[[noreturn]] void fail(const std::string& message) { throw InternalError(message); }

using app::seconds_since;

using agglo::Fnv1a64;
using agglo::NodeIndex;
using agglo::surface_area;

/// A binary node as Embree's callbacks build it. `bounds` are the children's
/// boxes as Embree passes them; the conversion checks each leaf's against its
/// primitive (see to_cluster_tree).
struct EmbreeNode {
    EmbreeNode* child[2] = {nullptr, nullptr};
    std::array<float, 6> bounds[2] = {};
    std::uint32_t prim = 0;
    std::array<float, 6> prim_bounds = {}; ///< a leaf's primitive as createLeaf got it (a piece, after splits)
    bool leaf = false;
};

/// What the callbacks share. They cannot throw through Embree's C interface, so
/// a broken promise (a node of other than 2 children, a leaf of other than 1
/// primitive) sets a flag.
struct EmbreeBuildState {
    std::atomic<bool> bad_shape{false};
    std::atomic<int> max_thread_index{0};
    const std::vector<agglo::Triangle>* triangles = nullptr; ///< what splitPrimitive clips; null: no splits
};

/// Embree's splitPrimitive: the primitive's piece of its triangle, clipped at
/// the plane (agglo::split_bounds), so HIGH quality makes spatial splits.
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
    // Which worker ran this leaf: the evidence that the 1- and 2-thread settings
    // are honoured.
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

/// The ClusterTree of Embree's node graph whose leaf `prim` fields name
/// elements 0..boxes.size()-1: internal nodes numbered in post-order (children
/// before parents, root last), each height the surface area of its box.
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

/// Converts Embree's node graph to a ClusterTree: leaf i = triangle i, internal
/// nodes numbered in post-order (children before parents, root last), each
/// internal height the surface area of its box (what our divisive builders
/// store; monotone, so validate's strict check applies).
///
/// Leaves are named by the primID Embree hands createLeaf, except where the box
/// Embree reports for that leaf is not that primitive's box. Embree 3's Morton
/// (LOW) path hands createLeaf the primitive at the leaf's position in the
/// *unsorted* array rather than the Morton-sorted one (Embree's known bug,
/// GitHub embree#240), so its leaves name the wrong triangles while the bounds
/// it propagates are right; the tree Embree actually built is the one its
/// bounds describe, so such leaves are re-identified by their box (among
/// primitives with the same box any one will do: they are indistinguishable to
/// SAH and to a tracer's traversal). `relabelled` counts them.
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

/// Embree's graph with spatial splits to a ReferenceTree: every leaf one
/// reference, its piece the box createLeaf got, which must lie inside its
/// triangle's box.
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

void embree_error(void* user, RTCError code, const char* message) {
    auto* text = static_cast<std::string*>(user);
    if (text->empty()) *text = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

} // namespace

EmbreeDevice::EmbreeDevice(int most_threads) : most_threads_(most_threads) {
    const std::string config = "threads=" + std::to_string(most_threads);
    device_ = rtcNewDevice(config.c_str());
    if (!device_) fail("rtcNewDevice(\"" + config + "\") failed");
    rtcSetDeviceErrorFunction(device_, embree_error, &error_);
}

EmbreeDevice::~EmbreeDevice() { rtcReleaseDevice(device_); }

std::string EmbreeDevice::take_error() { return std::exchange(error_, std::string()); }

EmbreeResult embree_build(EmbreeDevice& device, const std::vector<Box>& boxes, RTCBuildQuality quality, int threads,
                          const std::vector<agglo::Triangle>* split_triangles) {
    if (threads > device.most_threads())
        fail("an Embree build of " + std::to_string(threads) + " threads in a device of " +
             std::to_string(device.most_threads()));
    (void)device.take_error();
    RTCBVH bvh = rtcNewBVH(device.get());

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
    // One triangle per leaf, like every ClusterTree; the default maxDepth of 32
    // is far too small for single-triangle leaves on millions of triangles
    // (Embree throws "depth limit reached").
    args.maxDepth = 1024;
    args.minLeafSize = 1;
    args.maxLeafSize = 1;
    args.sahBlockSize = 1;
    // agglo::sah_cost's constants (traversal 0.5, intersection 1). With
    // one-primitive leaves they cannot change a split (the SAH split cost
    // compares child areas times counts), only the leaf-or-split decision that
    // maxLeafSize = 1 already forces; set for consistency.
    args.traversalCost = 0.5f;
    args.intersectionCost = 1.0f;
    args.bvh = bvh;
    args.primitives = prims.data();
    args.primitiveCount = boxes.size();
    // Without a splitPrimitive callback and spare capacity Embree 3.13's HIGH
    // runs the same binned SAH builder as MEDIUM (spatial splits need both). With
    // them a triangle may sit in several leaves, so the result is a
    // ReferenceTree, not a ClusterTree over the triangles.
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
    if (const std::string error = device.take_error(); !error.empty() || !root) {
        rtcReleaseBVH(bvh);
        fail(std::string("rtcBuildBVH ") + quality_name(quality) + ": " + (error.empty() ? "returned null" : error));
    }
    if (state.bad_shape)
        fail("Embree built a node of more than 2 children or a leaf of more than 1 "
             "primitive");
    result.threads_seen = state.max_thread_index.load() + 1;
    if (split_triangles) result.references = to_reference_tree(static_cast<EmbreeNode*>(root), boxes);
    else result.tree = to_cluster_tree(static_cast<const EmbreeNode*>(root), boxes, result.relabelled);
    rtcReleaseBVH(bvh); // frees the nodes (rtcThreadLocalAlloc memory)
    return result;
}

} // namespace agglo::peers
