#pragma once
// The leaves in Morton order, for the builders that cluster along a space-filling curve.

#include <agglo/agglomerative/detail/merge_state.hpp>
#include <agglo/core/morton.hpp>
#include <agglo/core/parallel.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace agglo::detail {

/// The leaves sorted by (Morton code of their k-d key, element index), and their codes in that
/// order. The order is strict, so it is the same for every schedule.
template <Dissimilarity D>
struct MortonOrder {
    std::vector<typename MergeState<D>::Entry> leaves;
    std::vector<std::uint64_t> codes;
};

template <Dissimilarity D>
[[nodiscard]] MortonOrder<D> morton_order(std::span<const typename D::Element> elements,
                                          const parallel::Schedule& schedule) {
    using State = MergeState<D>;
    const std::size_t n = elements.size();
    std::vector<typename State::Entry> leaves(n);
    parallel::for_chunks(0, n, schedule, [&](std::size_t first, std::size_t last) {
        for (std::size_t i = first; i < last; ++i) leaves[i] = State::leaf(elements, static_cast<std::uint32_t>(i));
    });
    const std::vector<std::uint64_t> codes =
        morton_codes(n, D::key_dimension, schedule,
                     [&](std::size_t i, std::size_t axis) { return D::key(leaves[i].summary, axis); });
    const std::vector<CodedIndex> order = sorted_by_code(codes);
    MortonOrder<D> sorted{std::vector<typename State::Entry>(n), std::vector<std::uint64_t>(n)};
    parallel::for_chunks(0, n, schedule, [&](std::size_t first, std::size_t last) {
        for (std::size_t i = first; i < last; ++i) {
            sorted.leaves[i] = leaves[order[i].index];
            sorted.codes[i] = order[i].code;
        }
    });
    return sorted;
}

} // namespace agglo::detail
