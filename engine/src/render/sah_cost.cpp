#include <agglo/render/node_boxes.hpp>
#include <agglo/render/sah_cost.hpp>

#include "node_boxes.hpp"

#include <vector>

namespace agglo {

std::vector<Box> node_boxes(const ClusterTree& tree, std::span<const Box> elements) {
    const detail::NodeBoxes nodes = detail::node_boxes(tree, elements, "node_boxes");
    std::vector<Box> boxes(nodes.box.size());
    // Every bound is one of the float elements' bounds, so the conversion back is exact.
    for (std::size_t i = 0; i < boxes.size(); ++i)
        boxes[i] = {glm::vec3(nodes.box[i].lower), glm::vec3(nodes.box[i].upper)};
    return boxes;
}

double sah_cost(const ClusterTree& tree, std::span<const Box> elements) {
    const detail::NodeBoxes nodes = detail::node_boxes(tree, elements, "sah_cost");
    const std::vector<DBox>& box = nodes.box;
    const std::vector<NodeIndex>& smallest = nodes.smallest;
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
