#pragma once
// State every agglomerative builder shares: validated input, summaries and the growing tree.

#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/dissimilarity/concept.hpp>
#include <agglo/spatial/kd_tree.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace agglo::detail {

/// Checks every element (the policy names the bad field) and the element count.
template <Dissimilarity D>
void validate_elements(std::span<const typename D::Element> elements) {
    check_element_count(elements.size());
    for (std::size_t i = 0; i < elements.size(); ++i) D::validate(elements[i], i);
}

/// The tree under construction. Cluster ids are output node indices: 0..N-1 are the leaves,
/// N.. the merges in creation order (the locally-ordered builder names its leaves in k-d leaf
/// order inside its index and records them as elements: detail::merge_every_chain). A cluster
/// travels as a k-d tree Entry (summary, id, smallest element index: the tie key); the k-d
/// tree builders keep the active clusters' entries only in their index, so no summary is
/// stored for clusters that were merged away.
template <Dissimilarity D>
struct MergeState {
    using Scalar = typename D::Scalar;
    using Entry = typename KdTree<D>::Entry;

    ClusterTree tree;
    std::uint32_t next_id;

    explicit MergeState(std::span<const typename D::Element> elements) {
        validate_elements<D>(elements);
        const std::size_t n = elements.size();
        tree.nodes.resize(2 * n - 1);
        next_id = static_cast<std::uint32_t>(n);
    }

    /// Number of cluster ids, merged ones included (2N - 1).
    [[nodiscard]] std::size_t id_count() const { return tree.nodes.size(); }

    [[nodiscard]] static Entry leaf(std::span<const typename D::Element> elements, std::uint32_t i) {
        return {D::leaf(elements[i]), i, i};
    }

    /// Records the merge of clusters a and b at dissimilarity d as the next id; returns the new
    /// cluster.
    Entry merge(const Entry& a, const Entry& b, Scalar d) { return merge_into(next_id++, a, b, d); }

    /// Records the merge of a and b as cluster `id`, which the caller has reserved; merges into
    /// distinct ids may run concurrently.
    Entry merge_into(std::uint32_t id, const Entry& a, const Entry& b, Scalar d) {
        record(id, a.id, b.id, d);
        return joined(a, b, id);
    }

    /// Writes output node `node`: the merge of nodes left and right at d.
    void record(std::uint32_t node, NodeIndex left, NodeIndex right, Scalar d) {
        tree.nodes[node] = {left, right, static_cast<double>(d)};
    }

    /// The cluster a+b, entered in the k-d tree under `id`.
    [[nodiscard]] static Entry joined(const Entry& a, const Entry& b, std::uint32_t id) {
        return {D::merge(a.summary, b.summary), id, std::min(a.min_element, b.min_element)};
    }

    /// A k-d tree holding the N leaves, with room for every cluster id (2N - 1); built in
    /// parallel when `schedule` is given.
    [[nodiscard]] static KdTree<D> leaf_index(std::span<const typename D::Element> elements, const KdTreeConfig& config,
                                              const parallel::Schedule* schedule = nullptr) {
        KdTree<D> index(2 * elements.size() - 1, config);
        std::vector<Entry> entries(elements.size());
        auto fill = [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) entries[i] = leaf(elements, static_cast<std::uint32_t>(i));
        };
        if (schedule) parallel::for_chunks(0, entries.size(), *schedule, fill);
        else fill(0, entries.size());
        index.build(std::move(entries), schedule);
        return index;
    }
};

} // namespace agglo::detail
