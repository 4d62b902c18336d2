#include <agglo/render/sah_cost.hpp>

#include <agglo/core/error.hpp>

#include <algorithm>
#include <string>
#include <vector>

namespace agglo {

namespace {

DBox to_double(const Box& box) { return {glm::dvec3(box.lower), glm::dvec3(box.upper)}; }

} // namespace

double sah_cost(const ClusterTree& tree, std::span<const Box> elements) {
    if (tree.nodes.empty()) throw InputError("sah_cost: the tree is empty");
    if (tree.element_count() != elements.size() || tree.nodes.size() != 2 * elements.size() - 1)
        throw InputError("sah_cost: the tree has " + std::to_string(tree.nodes.size()) + " nodes, " +
                         std::to_string(elements.size()) + " elements need " + std::to_string(2 * elements.size() - 1));
    // Pass 1, post-order with an explicit stack: a node's box and smallest element are formed
    // once both children have theirs. Malformed trees are reported, never followed forever.
    std::vector<DBox> box(tree.nodes.size());
    std::vector<NodeIndex> smallest(tree.nodes.size());
    std::vector<std::pair<NodeIndex, bool>> stack{{tree.root(), false}};
    std::size_t steps = 0;
    while (!stack.empty()) {
        const auto [index, children_done] = stack.back();
        stack.pop_back();
        if (++steps > 2 * tree.nodes.size()) throw InputError("sah_cost: the tree has a cycle");
        const ClusterNode& node = tree.nodes[index];
        if (node.is_leaf()) {
            if (index >= elements.size())
                throw InputError("sah_cost: leaf " + std::to_string(index) + " is beyond the " +
                                 std::to_string(elements.size()) + " elements");
            box[index] = to_double(elements[index]);
            smallest[index] = index;
        } else if (children_done) {
            box[index] = box_union(box[node.left], box[node.right]);
            smallest[index] = std::min(smallest[node.left], smallest[node.right]);
        } else {
            if (node.left >= tree.nodes.size() || node.right >= tree.nodes.size())
                throw InputError("sah_cost: node " + std::to_string(index) + " has a child out of range");
            stack.push_back({index, true});
            stack.push_back({node.right, false});
            stack.push_back({node.left, false});
        }
    }
    // Pass 2 sums the areas in canonical pre-order (the child with the smaller element first), so
    // trees holding the same clusters get bit-identical costs whatever their node numbering.
    double internal_area = 0, leaf_area = 0;
    std::vector<NodeIndex> pending{tree.root()};
    while (!pending.empty()) {
        const NodeIndex index = pending.back();
        pending.pop_back();
        const ClusterNode& node = tree.nodes[index];
        if (node.is_leaf()) {
            leaf_area += surface_area(box[index]);
            continue;
        }
        internal_area += surface_area(box[index]);
        const bool left_first = smallest[node.left] < smallest[node.right];
        pending.push_back(left_first ? node.right : node.left);
        pending.push_back(left_first ? node.left : node.right);
    }
    const double root_area = surface_area(box[tree.root()]);
    if (root_area == 0) return 0;
    return (0.5 * internal_area + leaf_area) / root_area;
}

} // namespace agglo
