#pragma once
// The cluster tree as plain data, and the operations every builder's output supports.

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace agglo {

using NodeIndex = std::uint32_t;
inline constexpr NodeIndex no_node = std::numeric_limits<NodeIndex>::max();

/// One node of a binary cluster tree, 16 bytes. A leaf has no children; its element is its
/// node index (see ClusterTree). An internal node stands for the union of its two children,
/// merged at dissimilarity `height`.
struct ClusterNode {
    NodeIndex left = no_node;  ///< first child, or no_node for a leaf
    NodeIndex right = no_node; ///< second child, or no_node for a leaf
    double height = 0.0;       ///< d(left, right) at the merge (0 for a leaf)

    [[nodiscard]] bool is_leaf() const { return left == no_node; }
};

/// A binary cluster tree over N elements: 2N-1 nodes, node i < N is the leaf of element i (so a
/// leaf needs no element field),
/// nodes N..2N-2 are internal in the order the builder created them, the root is the last node.
/// Plain data: copyable, comparable, no hidden state. Not thread-safe to mutate.
struct ClusterTree {
    std::vector<ClusterNode> nodes;

    [[nodiscard]] std::size_t element_count() const { return (nodes.size() + 1) / 2; }
    [[nodiscard]] NodeIndex root() const { return static_cast<NodeIndex>(nodes.size() - 1); }
    friend bool operator==(const ClusterTree& a, const ClusterTree& b);
};

inline bool operator==(const ClusterNode& a, const ClusterNode& b) {
    return a.left == b.left && a.right == b.right && a.height == b.height;
}
inline bool operator==(const ClusterTree& a, const ClusterTree& b) { return a.nodes == b.nodes; }

/// Result of validate(): empty `problem` means the tree is well formed.
struct Validation {
    std::string problem;
    [[nodiscard]] explicit operator bool() const { return problem.empty(); }
};

/// Checks that `tree` is a cluster tree over `element_count` elements: 2N-1 nodes, nodes 0..N-1
/// leaves and the others internal, every non-root node has exactly one parent, the root reaches
/// every node, every height is finite and non-negative, and, when `monotone_heights`, no
/// parent is lower than a child (true for non-decreasing and reducible dissimilarities).
[[nodiscard]] Validation validate(const ClusterTree& tree, std::size_t element_count, bool monotone_heights = true);

/// Canonical form of the topology: a pre-order walk in which each internal node lists first
/// the child holding the smaller element index; leaves appear as their element index,
/// internal nodes as -1. Two trees have the same canonical form exactly when they hold the same
/// set of clusters. O(N) time.
[[nodiscard]] std::vector<std::int64_t> canonical_form(const ClusterTree& tree);

/// True when both trees hold the same clusters, whatever the node numbering and child order.
[[nodiscard]] bool identical(const ClusterTree& a, const ClusterTree& b);

/// True when both trees have the same node arrays bit for bit: numbering, child order, element
/// indices and the bit pattern of every height (what "deterministic" promises; operator== would
/// call 0.0 and -0.0 equal).
[[nodiscard]] bool bitwise_equal(const ClusterTree& a, const ClusterTree& b);

/// 64-bit FNV-1a hash of canonical_form(): stable across platforms, builds and runs.
[[nodiscard]] std::uint64_t tree_hash(const ClusterTree& tree);

/// One row of a SciPy linkage matrix: clusters id1 < id2 merged at `height` into a cluster of
/// `size` elements; ids below N are elements, id N+i is the cluster formed in row i.
struct LinkageRow {
    std::uint64_t id1 = 0;
    std::uint64_t id2 = 0;
    double height = 0.0;
    std::uint64_t size = 0;
    friend bool operator==(const LinkageRow&, const LinkageRow&) = default;
};

/// Converts `tree` to SciPy's linkage format (scipy.cluster.hierarchy.linkage): N-1 rows in
/// greedy merge order, i.e. by (height, smallest element index of either side, of the other),
/// children always before parents; id1 < id2. `heights`, when not empty, replaces each internal
/// node's height (indexed by node) -- used to map an internal dissimilarity to SciPy's scale.
[[nodiscard]] std::vector<LinkageRow> to_linkage(const ClusterTree& tree, std::span<const double> heights = {});

/// SciPy's linkage rows in the tree's own node order: row i is node N + i, with id1 < id2; for
/// trees whose builder numbers nodes in SciPy's row order (the matrix builders). Throws
/// std::invalid_argument when a node comes before one of its children.
[[nodiscard]] std::vector<LinkageRow> node_order_linkage(const ClusterTree& tree);

/// Smallest element index below each node (indexed by node). O(N).
[[nodiscard]] std::vector<NodeIndex> smallest_elements(const ClusterTree& tree);

/// Number of elements below each node (indexed by node). O(N).
[[nodiscard]] std::vector<std::uint32_t> cluster_sizes(const ClusterTree& tree);

/// Depth of the deepest leaf (root has depth 0). O(N).
[[nodiscard]] std::size_t max_depth(const ClusterTree& tree);

/// Share of the internal nodes of `tree` whose element sets are not clusters of `reference`
/// (0: identical(tree, reference); 1: no cluster of more than one element in common). Both must
/// be valid trees over the same elements, else std::invalid_argument. The error measure of the
/// approximate builders against the greedy tree. Exact, O(N log N).
[[nodiscard]] double foreign_cluster_share(const ClusterTree& tree, const ClusterTree& reference);

} // namespace agglo
