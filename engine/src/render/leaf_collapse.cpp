#include <agglo/render/leaf_collapse.hpp>

#include "node_boxes.hpp"

#include <agglo/core/error.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace agglo {

LeafCollapse collapse_leaves(const ClusterTree& tree, std::span<const Box> elements, const LeafCollapseConfig& config) {
    if (config.max_leaf_size == 0) throw InputError("LeafCollapseConfig::max_leaf_size must be at least 1");
    for (const auto& [name, value] :
         {std::pair{"traversal_cost", config.traversal_cost}, std::pair{"intersection_cost", config.intersection_cost}})
        if (!std::isfinite(value) || value < 0)
            throw InputError(std::string("LeafCollapseConfig::") + name + " must be finite and not negative, not " +
                             std::to_string(value));
    const std::size_t n = elements.size();
    if (const Validation check = validate(tree, n, false); !check)
        throw InputError("collapse_leaves: not a cluster tree over " + std::to_string(n) +
                         " elements: " + check.problem);
    const detail::NodeBoxes nodes = detail::node_boxes(tree, elements, "collapse_leaves");

    // Bottom-up: the least cost of each subtree (unnormalised) and whether it is one leaf then.
    std::vector<double> best(tree.nodes.size());
    std::vector<std::uint32_t> count(tree.nodes.size());
    std::vector<std::uint8_t> as_leaf(tree.nodes.size(), 0);
    for (const NodeIndex i : nodes.order) {
        const ClusterNode& node = tree.nodes[i];
        const double area = surface_area(nodes.box[i]);
        if (node.is_leaf()) {
            count[i] = 1;
            best[i] = config.intersection_cost * area;
            as_leaf[i] = 1;
            continue;
        }
        count[i] = count[node.left] + count[node.right];
        const double split = config.traversal_cost * area + best[node.left] + best[node.right];
        const double leaf = config.intersection_cost * double(count[i]) * area;
        as_leaf[i] = count[i] <= config.max_leaf_size && leaf < split;
        best[i] = as_leaf[i] ? leaf : split;
    }

    // Top-down: the topmost nodes that are leaves.
    LeafCollapse out;
    out.leaf_root.assign(tree.nodes.size(), 0);
    std::vector<NodeIndex> pending{tree.root()};
    while (!pending.empty()) {
        const NodeIndex i = pending.back();
        pending.pop_back();
        if (as_leaf[i]) {
            out.leaf_root[i] = 1;
            ++out.leaf_count;
            continue;
        }
        pending.push_back(tree.nodes[i].right);
        pending.push_back(tree.nodes[i].left);
    }
    const double root_area = surface_area(nodes.box[tree.root()]);
    out.cost = root_area == 0 ? 0 : best[tree.root()] / root_area;
    return out;
}

} // namespace agglo
