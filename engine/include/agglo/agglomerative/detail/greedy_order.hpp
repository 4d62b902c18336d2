#pragma once
// Canonical node numbering: internal nodes in greedy merge order, children in element order.

#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/parallel.hpp>

#include <algorithm>
#include <cstdint>
#include <tuple>
#include <utility>
#include <vector>

namespace agglo::detail {

/// The cluster tree over n elements whose internal nodes are `merges` (merge k is node n + k;
/// children name leaves or earlier merges), numbered in greedy merge order -- the order of the
/// pair keys (height, smaller and larger of the children's smallest elements) -- with the child
/// holding the smaller element first: the arrays then depend only on the set of clusters and
/// their heights (DESIGN.md, "Why the arrays cannot depend on the schedule", which also
/// says why each node is ranked by the largest key in its subtree). O(N log N), the sort
/// parallel in the caller's task arena, and the output allocated beside the ranking.
inline ClusterTree tree_in_greedy_order(std::size_t n, std::vector<ClusterNode> merges,
                                        const parallel::Schedule& schedule) {
    ClusterTree tree;
    if (n < 2) {
        tree.nodes.resize(n);
        return tree;
    }
    struct Rank {
        double height;        // of the subtree's largest key
        std::uint32_t lo, hi; // of the subtree's largest key
        std::uint32_t size;   // elements below the node
        NodeIndex merge;
        [[nodiscard]] auto key() const { return std::tie(height, lo, hi, size); }
    };
    // Indexed by merge while the ranks are computed (children come first), then sorted.
    std::vector<Rank> rank;
    auto rank_and_sort = [&] {
        rank.resize(n - 1);
        auto smallest = [&](NodeIndex i) { return i < n ? i : rank[i - n].lo; };
        auto size = [&](NodeIndex i) { return i < n ? 1u : rank[i - n].size; };
        for (std::size_t k = 0; k < merges.size(); ++k) {
            ClusterNode& node = merges[k];
            if (smallest(node.right) < smallest(node.left)) std::swap(node.left, node.right);
            Rank r{node.height, smallest(node.left), smallest(node.right), size(node.left) + size(node.right),
                   static_cast<NodeIndex>(k)};
            for (NodeIndex child : {node.left, node.right}) {
                if (child < n) continue;
                const Rank& c = rank[child - n];
                if (std::tie(r.height, r.lo, r.hi) < std::tie(c.height, c.lo, c.hi))
                    std::tie(r.height, r.lo, r.hi) = std::tie(c.height, c.lo, c.hi);
            }
            rank[k] = r;
        }
        parallel::sort(rank.begin(), rank.end(), [](const Rank& a, const Rank& b) { return a.key() < b.key(); });
    };
    // Zeroing the output's fresh nodes is serial and page-faults
    // (perf/RESULTS.md, "Parallel builder: scaling and peak memory"): it runs beside the ranks'
    // serial loop and sort, which do not touch them.
    std::vector<NodeIndex> new_index;
    parallel::invoke(
        schedule, 0,
        [&] {
            tree.nodes.resize(2 * n - 1);
            new_index.resize(n - 1);
        },
        rank_and_sort);
    parallel::for_chunks(0, n - 1, schedule, [&](std::size_t b, std::size_t e) {
        for (std::size_t r = b; r < e; ++r) new_index[rank[r].merge] = static_cast<NodeIndex>(n + r);
    });
    auto renamed = [&](NodeIndex i) { return i < n ? i : new_index[i - n]; };
    parallel::for_chunks(0, n - 1, schedule, [&](std::size_t b, std::size_t e) {
        for (std::size_t r = b; r < e; ++r) {
            const ClusterNode& merge = merges[rank[r].merge];
            tree.nodes[n + r] = {renamed(merge.left), renamed(merge.right), merge.height};
        }
    });
    return tree;
}

} // namespace agglo::detail
