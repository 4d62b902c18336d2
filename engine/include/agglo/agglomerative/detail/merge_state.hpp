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
    if (elements.empty()) throw InputError("empty input: N = 0, at least one element is needed");
    if (elements.size() > (std::size_t(1) << 31))
        throw InputError("too many elements: " + std::to_string(elements.size()) +
                         " (at most 2^31 are supported)");
    for (std::size_t i = 0; i < elements.size(); ++i) D::validate(elements[i], i);
}

/// Cluster ids are output node indices: 0..N-1 are the leaves, N.. the merges in creation
/// order. Holds each cluster's summary and smallest element index (the tie key).
template <Dissimilarity D>
struct MergeState {
    using Summary = typename D::Summary;
    using Scalar = typename D::Scalar;

    std::vector<Summary> summary;
    std::vector<std::uint32_t> min_element;
    ClusterTree tree;
    std::uint32_t next_id;

    explicit MergeState(std::span<const typename D::Element> elements) {
        validate_elements<D>(elements);
        const std::size_t n = elements.size();
        summary.resize(2 * n - 1);
        min_element.resize(2 * n - 1);
        tree.nodes.resize(2 * n - 1);
        for (std::size_t i = 0; i < n; ++i) {
            summary[i] = D::leaf(elements[i]);
            min_element[i] = static_cast<std::uint32_t>(i);
            tree.nodes[i].element = static_cast<NodeIndex>(i);
        }
        next_id = static_cast<std::uint32_t>(n);
    }

    [[nodiscard]] std::size_t element_count() const { return (summary.size() + 1) / 2; }

    /// Records the merge of clusters a and b at dissimilarity d; returns the new cluster's id.
    std::uint32_t merge(std::uint32_t a, std::uint32_t b, Scalar d) {
        merge_into(next_id, a, b, d);
        return next_id++;
    }

    /// Records the merge of a and b as cluster `id`, which the caller has reserved; merges into
    /// distinct ids may run concurrently.
    void merge_into(std::uint32_t id, std::uint32_t a, std::uint32_t b, Scalar d) {
        summary[id] = D::merge(summary[a], summary[b]);
        min_element[id] = std::min(min_element[a], min_element[b]);
        tree.nodes[id] = {a, b, no_node, static_cast<double>(d)};
    }

    [[nodiscard]] typename KdTree<D>::Entry entry(std::uint32_t id) const {
        return {summary[id], id, min_element[id]};
    }

    /// A k-d tree holding the N leaves; built in parallel when `schedule` is given.
    [[nodiscard]] KdTree<D> leaf_index(const KdTreeConfig& config,
                                       const parallel::Schedule* schedule = nullptr) const {
        KdTree<D> index(summary.size(), config);
        std::vector<typename KdTree<D>::Entry> entries(element_count());
        auto fill = [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) entries[i] = entry(static_cast<std::uint32_t>(i));
        };
        if (schedule) parallel::for_chunks(0, entries.size(), *schedule, fill);
        else fill(0, entries.size());
        index.build(std::move(entries), schedule);
        return index;
    }
};

} // namespace agglo::detail
