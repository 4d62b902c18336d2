#include <agglo/core/cluster_tree.hpp>

#include <agglo/core/hash.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <queue>
#include <stdexcept>
#include <string>
#include <tuple>

namespace agglo {

namespace {

// Post-order over internal nodes computed iteratively, so deep (chain-like) trees of millions
// of nodes cannot overflow the call stack. Children are visited before parents.
template <class Visit>
void for_each_postorder(const ClusterTree& tree, Visit&& visit) {
    if (tree.nodes.empty()) return;
    std::vector<std::pair<NodeIndex, bool>> stack{{tree.root(), false}};
    while (!stack.empty()) {
        auto [node, expanded] = stack.back();
        stack.pop_back();
        const ClusterNode& n = tree.nodes[node];
        if (n.is_leaf() || expanded) {
            visit(node);
            continue;
        }
        stack.push_back({node, true});
        stack.push_back({n.right, false});
        stack.push_back({n.left, false});
    }
}

} // namespace

std::vector<NodeIndex> smallest_elements(const ClusterTree& tree) {
    std::vector<NodeIndex> smallest(tree.nodes.size(), no_node);
    for_each_postorder(tree, [&](NodeIndex i) {
        const ClusterNode& n = tree.nodes[i];
        smallest[i] = n.is_leaf() ? i : std::min(smallest[n.left], smallest[n.right]);
    });
    return smallest;
}

std::vector<std::uint32_t> cluster_sizes(const ClusterTree& tree) {
    std::vector<std::uint32_t> size(tree.nodes.size(), 0);
    for_each_postorder(tree, [&](NodeIndex i) {
        const ClusterNode& n = tree.nodes[i];
        size[i] = n.is_leaf() ? 1 : size[n.left] + size[n.right];
    });
    return size;
}

std::size_t max_depth(const ClusterTree& tree) {
    if (tree.nodes.empty()) return 0;
    std::size_t deepest = 0;
    std::vector<std::pair<NodeIndex, std::size_t>> stack{{tree.root(), 0}};
    while (!stack.empty()) {
        auto [node, depth] = stack.back();
        stack.pop_back();
        deepest = std::max(deepest, depth);
        const ClusterNode& n = tree.nodes[node];
        if (!n.is_leaf()) {
            stack.push_back({n.left, depth + 1});
            stack.push_back({n.right, depth + 1});
        }
    }
    return deepest;
}

double foreign_cluster_share(const ClusterTree& tree, const ClusterTree& reference) {
    if (tree.nodes.size() != reference.nodes.size() || tree.nodes.empty())
        throw std::invalid_argument("foreign_cluster_share: trees of " + std::to_string(tree.nodes.size()) + " and " +
                                    std::to_string(reference.nodes.size()) + " nodes, not over the same elements");
    const std::size_t n = reference.element_count();
    if (n < 2) return 0.0;
    // Leaves numbered in a depth-first order of the reference: each of its clusters is then the
    // interval of positions [first, last], and a set of elements is one of them exactly when its
    // positions fill such an interval.
    std::vector<std::uint32_t> first(reference.nodes.size()), last(reference.nodes.size());
    std::vector<std::uint64_t> intervals;
    intervals.reserve(n - 1);
    std::uint32_t next = 0;
    for_each_postorder(reference, [&](NodeIndex i) {
        const ClusterNode& node = reference.nodes[i];
        if (node.is_leaf()) {
            first[i] = last[i] = next++;
            return;
        }
        first[i] = first[node.left];
        last[i] = last[node.right];
        intervals.push_back(std::uint64_t{first[i]} << 32 | last[i]);
    });
    std::sort(intervals.begin(), intervals.end());
    std::vector<std::uint32_t> low(tree.nodes.size()), high(tree.nodes.size()), size(tree.nodes.size());
    std::size_t foreign = 0;
    for_each_postorder(tree, [&](NodeIndex i) {
        const ClusterNode& node = tree.nodes[i];
        if (node.is_leaf()) {
            low[i] = high[i] = first[i];
            size[i] = 1;
            return;
        }
        low[i] = std::min(low[node.left], low[node.right]);
        high[i] = std::max(high[node.left], high[node.right]);
        size[i] = size[node.left] + size[node.right];
        const bool contiguous = high[i] - low[i] + 1 == size[i];
        foreign += !contiguous ||
                   !std::binary_search(intervals.begin(), intervals.end(), std::uint64_t{low[i]} << 32 | high[i]);
    });
    return static_cast<double>(foreign) / static_cast<double>(n - 1);
}

Validation validate(const ClusterTree& tree, std::size_t element_count, bool monotone_heights) {
    const std::size_t n = element_count;
    if (n == 0) return {"a tree needs at least one element"};
    if (tree.nodes.size() != 2 * n - 1)
        return {"expected " + std::to_string(2 * n - 1) + " nodes, found " + std::to_string(tree.nodes.size())};
    const std::size_t count = tree.nodes.size();
    std::vector<std::uint32_t> parents(count, 0);
    for (std::size_t i = 0; i < count; ++i) {
        const ClusterNode& node = tree.nodes[i];
        // The message is made only for a problem: validate runs over every tree a builder returns.
        auto at = [i](const std::string& what) { return Validation{"node " + std::to_string(i) + ": " + what}; };
        if (!std::isfinite(node.height) || node.height < 0)
            return at("height " + std::to_string(node.height) + " is not finite and >= 0");
        if (node.is_leaf()) {
            if (node.right != no_node) return at("leaf with a right child");
            if (i >= n) return at("leaf beyond the first " + std::to_string(n) + " nodes");
            continue;
        }
        if (node.right == no_node) return at("internal node with one child");
        if (i < n) return at("internal node among the leaves (nodes below " + std::to_string(n) + ")");
        for (NodeIndex child : {node.left, node.right}) {
            if (child >= count) return at("child index out of range");
            if (child == i) return at("node is its own child");
            if (++parents[child] > 1) return {"node " + std::to_string(child) + " has two parents"};
            if (monotone_heights && tree.nodes[child].height > node.height)
                return at("height below that of child " + std::to_string(child));
        }
    }
    const NodeIndex root = tree.root();
    if (parents[root] != 0) return {"the root (last node) has a parent"};
    for (std::size_t i = 0; i + 1 < count; ++i)
        if (parents[i] != 1) return {"node " + std::to_string(i) + " has no parent"};
    // Every non-root node has one parent; a cycle would leave the root unable to reach it.
    std::size_t reached = 0;
    std::vector<NodeIndex> stack{root};
    while (!stack.empty() && reached <= count) {
        const ClusterNode& node = tree.nodes[stack.back()];
        stack.pop_back();
        ++reached;
        if (!node.is_leaf()) {
            stack.push_back(node.left);
            stack.push_back(node.right);
        }
    }
    if (reached != count) return {"the root does not reach every node (cycle)"};
    return {};
}

std::vector<std::int64_t> canonical_form(const ClusterTree& tree) {
    std::vector<std::int64_t> form;
    if (tree.nodes.empty()) return form;
    const std::vector<NodeIndex> smallest = smallest_elements(tree);
    form.reserve(tree.nodes.size());
    std::vector<NodeIndex> stack{tree.root()};
    while (!stack.empty()) {
        const NodeIndex index = stack.back();
        const ClusterNode& node = tree.nodes[index];
        stack.pop_back();
        if (node.is_leaf()) {
            form.push_back(index);
            continue;
        }
        form.push_back(-1);
        NodeIndex first = node.left, second = node.right;
        if (smallest[second] < smallest[first]) std::swap(first, second);
        stack.push_back(second);
        stack.push_back(first);
    }
    return form;
}

bool identical(const ClusterTree& a, const ClusterTree& b) {
    return a.nodes.size() == b.nodes.size() && canonical_form(a) == canonical_form(b);
}

bool bitwise_equal(const ClusterTree& a, const ClusterTree& b) {
    if (a.nodes.size() != b.nodes.size()) return false;
    for (std::size_t i = 0; i < a.nodes.size(); ++i) {
        const ClusterNode &x = a.nodes[i], &y = b.nodes[i];
        if (x.left != y.left || x.right != y.right ||
            std::bit_cast<std::uint64_t>(x.height) != std::bit_cast<std::uint64_t>(y.height))
            return false;
    }
    return true;
}

std::uint64_t tree_hash(const ClusterTree& tree) {
    Fnv1a64 hash;
    for (std::int64_t value : canonical_form(tree)) hash.add(static_cast<std::uint64_t>(value));
    return hash.value();
}

std::vector<LinkageRow> to_linkage(const ClusterTree& tree, std::span<const double> heights) {
    std::vector<LinkageRow> rows;
    const std::size_t n = tree.element_count();
    if (tree.nodes.size() < 2) return rows;
    const std::vector<NodeIndex> smallest = smallest_elements(tree);
    const std::vector<std::uint32_t> size = cluster_sizes(tree);
    auto height_of = [&](NodeIndex i) { return heights.empty() ? tree.nodes[i].height : heights[i]; };

    // Kahn's algorithm with a priority queue keyed like the greedy pair order: a node is ready
    // once both children are emitted, and the smallest ready key goes next. A ready node is a
    // pair of clusters active at that moment, so for a greedy tree this replays its merges.
    using Key = std::tuple<double, NodeIndex, NodeIndex, NodeIndex>; // height, lo, hi, node
    std::priority_queue<Key, std::vector<Key>, std::greater<>> ready;
    std::vector<NodeIndex> parent(tree.nodes.size(), no_node);
    std::vector<std::uint8_t> pending(tree.nodes.size(), 0);
    auto push = [&](NodeIndex i) {
        const ClusterNode& node = tree.nodes[i];
        const NodeIndex a = smallest[node.left], b = smallest[node.right];
        ready.emplace(tree.nodes[i].height, std::min(a, b), std::max(a, b), i);
    };
    for (NodeIndex i = 0; i < tree.nodes.size(); ++i) {
        const ClusterNode& node = tree.nodes[i];
        if (node.is_leaf()) continue;
        parent[node.left] = parent[node.right] = i;
        pending[i] = static_cast<std::uint8_t>(!tree.nodes[node.left].is_leaf() + !tree.nodes[node.right].is_leaf());
        if (pending[i] == 0) push(i);
    }
    std::vector<std::uint64_t> linkage_id(tree.nodes.size(), 0);
    for (NodeIndex i = 0; i < tree.nodes.size(); ++i)
        if (tree.nodes[i].is_leaf()) linkage_id[i] = i;
    rows.reserve(n - 1);
    while (!ready.empty()) {
        const NodeIndex i = std::get<3>(ready.top());
        ready.pop();
        const ClusterNode& node = tree.nodes[i];
        std::uint64_t a = linkage_id[node.left], b = linkage_id[node.right];
        if (b < a) std::swap(a, b);
        linkage_id[i] = n + rows.size();
        rows.push_back({a, b, height_of(i), size[i]});
        if (parent[i] != no_node && --pending[parent[i]] == 0) push(parent[i]);
    }
    return rows;
}

std::vector<LinkageRow> node_order_linkage(const ClusterTree& tree) {
    std::vector<LinkageRow> rows;
    if (tree.nodes.size() < 2) return rows;
    const std::size_t n = tree.element_count();
    const std::vector<std::uint32_t> size = cluster_sizes(tree);
    rows.reserve(n - 1);
    for (std::size_t i = n; i < tree.nodes.size(); ++i) {
        const ClusterNode& node = tree.nodes[i];
        if (node.left >= i || node.right >= i)
            throw std::invalid_argument("node_order_linkage: node " + std::to_string(i) + " comes before a child");
        rows.push_back({std::min(node.left, node.right), std::max(node.left, node.right), node.height, size[i]});
    }
    return rows;
}

} // namespace agglo
