#pragma once
// What the divisive (top-down) builders share: input checks, the node numbering of a top-down
// build, the sequential and parallel drivers, the bottom-up pass that sets node heights, and the
// centroid bins of a binned SAH split.

#include <agglo/core/box.hpp>
#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/parallel.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace agglo::detail {

/// Throws InputError for an empty input, more than 2^31 elements, or a box with a non-finite
/// coordinate or lower > upper (the message names the element and the field).
inline void validate_divisive_input(std::span<const Box> boxes) {
    check_element_count(boxes.size());
    for (std::size_t i = 0; i < boxes.size(); ++i) validate_box(boxes[i], i);
}

/// The node numbering of one top-down build over N elements: `order` is a permutation of the
/// element indices, every node a contiguous range of it, which its split partitions in place. The
/// ids are fixed by the ranges alone (DESIGN.md, "Top-down builds"): a subtree over n elements owns
/// n - 1 ids [base, base + n - 1), its left subtree's first, then its right subtree's, its own node
/// last; the root is 2N - 2.
struct TopDownNumbering {
    std::vector<std::uint32_t> order;
    ClusterTree tree;

    explicit TopDownNumbering(std::size_t n) : order(n), tree{std::vector<ClusterNode>(2 * n - 1)} {}

    [[nodiscard]] std::size_t element_count() const { return order.size(); }

    /// Node id of the subtree over `count` elements starting at order[begin] with id base `base`.
    [[nodiscard]] NodeIndex subtree_root(std::size_t begin, std::size_t count, std::size_t base) const {
        return count == 1 ? order[begin] : static_cast<NodeIndex>(base + count - 2);
    }

    /// Links the node of range [begin, end) (id base `base`) split at `middle` to its children.
    void link(std::size_t begin, std::size_t middle, std::size_t end, std::size_t base) {
        const std::size_t left_count = middle - begin, right_count = end - middle;
        ClusterNode& node = tree.nodes[base + (end - begin) - 2];
        node.left = subtree_root(begin, left_count, base);
        node.right = subtree_root(middle, right_count, base + left_count - 1);
    }
};

/// State of one top-down build over N boxes: the numbering and the boxes' centroids.
struct TopDownState : TopDownNumbering {
    std::span<const Box> boxes;
    std::vector<glm::vec3> centroids;

    TopDownState(std::span<const Box> input, std::size_t grain)
            : TopDownNumbering((validate_divisive_input(input), input.size())), boxes(input), centroids(input.size()) {
        parallel::for_chunks(0, input.size(), {grain, 0}, [&](std::size_t begin, std::size_t end) {
            for (std::size_t i = begin; i < end; ++i) {
                centroids[i] = 0.5f * (input[i].lower + input[i].upper);
                order[i] = static_cast<std::uint32_t>(i); // leaf node i is element i: nothing to set
            }
        });
    }

    /// Sets every internal node's height to the surface area of its box (the union of the boxes
    /// below it; monotone under inclusion, so never below a child's), children first: ids are
    /// in post-order, so one forward sweep suffices. O(N).
    void set_heights() {
        const std::size_t n = boxes.size();
        std::vector<Box> node_box(tree.nodes.size());
        std::copy(boxes.begin(), boxes.end(), node_box.begin());
        for (std::size_t i = n; i < tree.nodes.size(); ++i) {
            ClusterNode& node = tree.nodes[i];
            node_box[i] = box_union(node_box[node.left], node_box[node.right]);
            node.height = surface_area(node_box[i]);
        }
    }
};

/// The bins of a binned SAH split (Wald, RT 2007) of order[begin, end): `count` equal bins
/// along the longest axis of the range's centroid bounds. Shared by BinnedSahBuilder and the
/// hybrid top, so that both bin alike. O(1) per centroid; const, thread-safe.
struct CentroidBins {
    glm::length_t axis = 0;
    float lower = 0.0f;
    float scale = 0.0f;
    std::size_t count = 0;

    /// floor(count * (c - lower) / extent), scaled by 1 - 2^-20 so the largest centroid lands in
    /// the last bin, clamped against any rounding.
    [[nodiscard]] std::size_t bin_of(const glm::vec3& centroid) const {
        const float position = (centroid[axis] - lower) * scale;
        return std::min<std::size_t>(count - 1, position > 0 ? std::size_t(position) : 0);
    }

    /// The bins of order[begin, end) of `centroids`, the bounds by parallel::reduce in chunks of
    /// `grain` (exact: min and max); none when every centroid lies on one plane across the
    /// longest axis (nothing to bin).
    [[nodiscard]] static std::optional<CentroidBins> fit(std::span<const glm::vec3> centroids,
                                                         std::span<const std::uint32_t> order, std::size_t begin,
                                                         std::size_t end, std::size_t grain, std::size_t bins) {
        const Box bounds = parallel::reduce(
            begin, end, {grain, 0}, empty_box(),
            [&](std::size_t first, std::size_t last, Box& partial) {
                for (std::size_t i = first; i < last; ++i)
                    partial = box_union(partial, Box{centroids[order[i]], centroids[order[i]]});
            },
            [](Box& total, const Box& partial) { total = box_union(total, partial); });
        const glm::vec3 extent = bounds.upper - bounds.lower;
        const auto axis = static_cast<glm::length_t>(longest_axis(bounds));
        if (!(extent[axis] > 0)) return std::nullopt;
        return CentroidBins{axis, bounds.lower[axis], float(bins) * (1.0f - 0x1.0p-20f) / extent[axis], bins};
    }
};

/// Builds the subtree over order[begin, end) (id base `base`) sequentially with an explicit
/// stack (a heuristic may produce chains as deep as N). `split(begin, end)` partitions the range
/// in place and returns the middle, strictly inside it.
template <class State, class Split>
void build_sequential(State& state, std::size_t begin, std::size_t end, std::size_t base, Split& split) {
    struct Range {
        std::size_t begin, end, base;
    };
    std::vector<Range> pending{{begin, end, base}};
    while (!pending.empty()) {
        const Range r = pending.back();
        pending.pop_back();
        if (r.end - r.begin < 2) continue;
        const std::size_t middle = split(r.begin, r.end);
        if (middle <= r.begin || middle >= r.end)
            throw InternalError("divisive split of [" + std::to_string(r.begin) + ", " + std::to_string(r.end) +
                                ") returned " + std::to_string(middle));
        state.link(r.begin, middle, r.end, r.base);
        pending.push_back({middle, r.end, r.base + (middle - r.begin) - 1});
        pending.push_back({r.begin, middle, r.base});
    }
}

/// Builds the subtree over order[begin, end) in the caller's task arena: ranges above `grain`
/// elements are split here (where `split` may itself work in parallel), two large halves are
/// built by parallel::invoke, and a small half is built sequentially before the loop goes on
/// with the large one, so the recursion depth stays below log2(N / grain) even for chain-like
/// trees. The result does not depend on the schedule: every range is split by the same function
/// of its contents, and each node id is written by exactly one task.
template <class State, class Split>
void build_parallel(State& state, std::size_t begin, std::size_t end, std::size_t base, std::size_t grain,
                    Split& split) {
    for (;;) {
        if (end - begin <= grain) return build_sequential(state, begin, end, base, split);
        const std::size_t middle = split(begin, end);
        if (middle <= begin || middle >= end)
            throw InternalError("divisive split of [" + std::to_string(begin) + ", " + std::to_string(end) +
                                ") returned " + std::to_string(middle));
        state.link(begin, middle, end, base);
        const std::size_t right_base = base + (middle - begin) - 1;
        const bool left_large = middle - begin > grain, right_large = end - middle > grain;
        if (left_large && right_large) {
            parallel::invoke([&] { build_parallel(state, begin, middle, base, grain, split); },
                             [&] { build_parallel(state, middle, end, right_base, grain, split); });
            return;
        }
        if (left_large) {
            build_sequential(state, middle, end, right_base, split);
            end = middle;
        } else {
            build_sequential(state, begin, middle, base, split);
            begin = middle;
            base = right_base;
        }
    }
}

/// Runs a whole top-down build: the driver over all elements, then the heights (State is a
/// TopDownNumbering with a set_heights()); counts its merges into `stats` unless it is null.
template <class State, class Split>
ClusterTree build_top_down(State& state, std::size_t grain, Split& split, BuildStats* stats) {
    const std::size_t n = state.element_count();
    if (n > 1) build_parallel(state, 0, n, n, grain == 0 ? 1 : grain, split);
    state.set_heights();
    if (stats && n > 1) stats->merges += n - 1;
    return std::move(state.tree);
}

} // namespace agglo::detail
