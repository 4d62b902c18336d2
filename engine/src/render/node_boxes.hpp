#pragma once
// The double box, smallest element and post-order of every node of a cluster tree: what the
// SAH passes (sah_cost, collapse_leaves) read.

#include <agglo/core/box.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>

#include <algorithm>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace agglo::detail {

struct NodeBoxes {
    std::vector<DBox> box;           ///< per node: the union of the element boxes below it
    std::vector<NodeIndex> smallest; ///< per node: the smallest element below it
    std::vector<NodeIndex> order;    ///< the nodes below the root, children before their parent, the root last
};

/// Post-order with an explicit stack, so chain-like trees of any depth are fine; a malformed
/// tree is reported (InputError prefixed by `who`), never followed forever. O(N).
inline NodeBoxes node_boxes(const ClusterTree& tree, std::span<const Box> elements, const std::string& who) {
    if (tree.nodes.empty()) throw InputError(who + ": the tree is empty");
    if (tree.element_count() != elements.size() || tree.nodes.size() != 2 * elements.size() - 1)
        throw InputError(who + ": the tree has " + std::to_string(tree.nodes.size()) + " nodes, " +
                         std::to_string(elements.size()) + " elements need " + std::to_string(2 * elements.size() - 1));
    NodeBoxes out{std::vector<DBox>(tree.nodes.size()), std::vector<NodeIndex>(tree.nodes.size()), {}};
    out.order.reserve(tree.nodes.size());
    std::vector<std::pair<NodeIndex, bool>> stack{{tree.root(), false}};
    std::size_t steps = 0;
    while (!stack.empty()) {
        const auto [index, children_done] = stack.back();
        stack.pop_back();
        if (++steps > 2 * tree.nodes.size()) throw InputError(who + ": the tree has a cycle");
        const ClusterNode& node = tree.nodes[index];
        if (node.is_leaf()) {
            if (index >= elements.size())
                throw InputError(who + ": leaf " + std::to_string(index) + " is beyond the " +
                                 std::to_string(elements.size()) + " elements");
            out.box[index] = {glm::dvec3(elements[index].lower), glm::dvec3(elements[index].upper)};
            out.smallest[index] = index;
            out.order.push_back(index);
        } else if (children_done) {
            out.box[index] = box_union(out.box[node.left], out.box[node.right]);
            out.smallest[index] = std::min(out.smallest[node.left], out.smallest[node.right]);
            out.order.push_back(index);
        } else {
            if (node.left >= tree.nodes.size() || node.right >= tree.nodes.size())
                throw InputError(who + ": node " + std::to_string(index) + " has a child out of range");
            stack.push_back({index, true});
            stack.push_back({node.right, false});
            stack.push_back({node.left, false});
        }
    }
    return out;
}

} // namespace agglo::detail
