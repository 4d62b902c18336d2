#pragma once
// Shared pieces of the matrix linkage builders (linkage/matrix_*.hpp): the list of
// active clusters, the first-index minimum scan, and the tree from SciPy-ordered merges.

#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/parallel.hpp>

#include <algorithm>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

namespace agglo {

/// Settings of the matrix linkage builders (MatrixMstBuilder, MatrixNnChainBuilder,
/// MatrixGenericBuilder).
struct MatrixBuilderConfig {
    /// How the matrix builders that update the matrix hold it (DESIGN.md, "The matrix in a
    /// square or in a triangle").
    enum class Layout {
        automatic, ///< the square up to square_limit_bytes and a quarter of the memory, the triangle above
        square,    ///< the full n x n square: contiguous scans, twice the condensed memory
        triangle,  ///< pdist's condensed triangle: SciPy's and fastcluster's memory
    };
    parallel::Schedule schedule{4096}; ///< clusters per task in each scan and update; larger scans split
    BuildStats* stats = nullptr;       ///< where to add work counters; null to skip
    Layout layout = Layout::automatic; ///< the matrix's layout; Prim's tree keeps no matrix
    std::size_t square_limit_bytes = std::size_t(1) << 30; ///< the largest square Layout::automatic takes
};

namespace detail {

inline constexpr std::uint32_t no_cluster = std::numeric_limits<std::uint32_t>::max();

/// The clusters still active, in increasing index order (the order SciPy scans them in, which
/// decides ties). Removal marks a slot dead; the list is compacted, keeping the order, once a
/// sixteenth of it is dead: a scan then passes at most 1/15 more slots than clusters, for
/// O(active) work per compaction (about 1.3x fewer slots than compacting at half, measured on
/// Ward's vector scans).
class ActiveList {
public:
    /// Clusters 0..n-1, room for ids below `capacity` (appended ones).
    explicit ActiveList(std::size_t n, std::size_t capacity = 0)
            : ids_(n), slot_(std::max(n, capacity)), alive_(std::max(n, capacity), 0) {
        std::iota(ids_.begin(), ids_.end(), 0u);
        std::iota(slot_.begin(), slot_.begin() + std::ptrdiff_t(n), 0u);
        std::fill(alive_.begin(), alive_.begin() + std::ptrdiff_t(n), std::uint8_t{1});
    }
    /// Adds `id`, above every id present and below the capacity.
    void append(std::uint32_t id) {
        slot_[id] = static_cast<std::uint32_t>(ids_.size());
        alive_[id] = 1;
        ids_.push_back(id);
    }

    [[nodiscard]] std::size_t slots() const { return ids_.size(); }
    /// Cluster in slot p, or no_cluster once removed.
    [[nodiscard]] std::uint32_t at(std::size_t p) const { return ids_[p]; }
    [[nodiscard]] bool alive(std::uint32_t id) const { return alive_[id] != 0; }
    /// The slot of an alive cluster: the clusters above it are in the slots after it. A removed
    /// cluster keeps the slot it had until the next compaction.
    [[nodiscard]] std::size_t slot_of(std::uint32_t id) const { return slot_[id]; }
    /// How many times the list has been compacted (every slot moved): a store that mirrors the
    /// slots rebuilds its mirror when this changes.
    [[nodiscard]] std::size_t compactions() const { return compactions_; }
    [[nodiscard]] std::uint32_t first() const {
        for (const std::uint32_t id : ids_)
            if (id != no_cluster) return id;
        return no_cluster;
    }
    void remove(std::uint32_t id) {
        alive_[id] = 0;
        ids_[slot_[id]] = no_cluster;
        if (++dead_ * 16 <= ids_.size()) return;
        std::size_t kept = 0;
        for (const std::uint32_t alive_id : ids_) {
            if (alive_id == no_cluster) continue;
            slot_[alive_id] = static_cast<std::uint32_t>(kept);
            ids_[kept++] = alive_id;
        }
        ids_.resize(kept);
        dead_ = 0;
        ++compactions_;
    }

private:
    std::vector<std::uint32_t> ids_;  // increasing, with no_cluster holes
    std::vector<std::uint32_t> slot_; // where each alive id is in ids_
    std::vector<std::uint8_t> alive_;
    std::size_t dead_ = 0;
    std::size_t compactions_ = 0;
};

/// A candidate of a minimum scan: the smallest value seen and the cluster holding it.
struct ScanBest {
    double value = std::numeric_limits<double>::infinity();
    std::uint32_t id = no_cluster;
};

/// A value function that also evaluates `batch` clusters at once, faster than one at a time:
/// value(ids, out, bound) sets out[j] to value(ids[j]) where that is below `bound`, and to a
/// number >= bound (which may be the value) where it is not.
template <class Value>
concept BatchValue = requires(const Value& value, const std::uint32_t* ids, double* out, double bound) {
    Value::batch;
    value(ids, out, bound);
};

/// A value function over the slots of an ActiveList that its store mirrors block by block:
/// value.block(b, out, bound) sets out[j] for the cluster in slot b * slot_block + j as a
/// BatchValue does, whatever that slot holds (a removed or missing cluster's is ignored), and
/// returns whether any lane may be below `bound`, so that the values of neighbouring slots come
/// from contiguous memory and a block with none below is passed over whole.
template <class Value>
concept SlotBlockValue = requires(const Value& value, std::size_t block, double* out, double bound) {
    Value::slot_block;
    { value.block(block, out, bound) } -> std::same_as<bool>;
};

/// value(i) for the active clusters in slots [first, last) but `excluded`, in slot order, handed
/// to take(ids, values, count): a block or a batch at a time where Value has that form, exact
/// below bound() (read before each block or batch); values at or above it may be left out.
template <class Value, class Bound, class Take>
void evaluate_active(const ActiveList& active, std::size_t first, std::size_t last, std::uint32_t excluded,
                     const Value& value, Bound&& bound, Take&& take) {
    if constexpr (SlotBlockValue<Value>) {
        constexpr std::size_t lanes = Value::slot_block;
        std::uint32_t ids[lanes];
        double values[lanes], block_values[lanes];
        for (std::size_t block = first / lanes; block * lanes < last; ++block) {
            if (!value.block(block, block_values, bound())) continue;
            std::size_t held = 0;
            for (std::size_t p = std::max(first, block * lanes); p < std::min(last, (block + 1) * lanes); ++p) {
                const std::uint32_t i = active.at(p);
                if (i == no_cluster || i == excluded) continue;
                ids[held] = i;
                values[held++] = block_values[p - block * lanes];
            }
            take(ids, values, held);
        }
    } else if constexpr (BatchValue<Value>) {
        std::uint32_t ids[Value::batch];
        double values[Value::batch];
        std::size_t held = 0;
        for (std::size_t p = first; p < last; ++p) {
            const std::uint32_t i = active.at(p);
            if (i == no_cluster || i == excluded) continue;
            ids[held++] = i;
            if (held == Value::batch) {
                value(ids, values, bound());
                take(ids, values, held);
                held = 0;
            }
        }
        for (std::size_t j = 0; j < held; ++j) values[j] = value(ids[j]);
        take(ids, values, held);
    } else {
        for (std::size_t p = first; p < last; ++p) {
            const std::uint32_t i = active.at(p);
            if (i == no_cluster || i == excluded) continue;
            const double v = value(i);
            take(&i, &v, 1);
        }
    }
}

/// Lowers `best` to the first active cluster i in slots [first, last) but `excluded` with
/// value(i) < best.value, in slot order, on this thread.
template <class Value>
void scan_slots(const ActiveList& active, std::size_t first, std::size_t last, std::uint32_t excluded,
                const Value& value, ScanBest& best) {
    // Values at or above the best so far cannot replace it: the batch may skip them.
    evaluate_active(
        active, first, last, excluded, value, [&] { return best.value; },
        [&](const std::uint32_t* ids, const double* values, std::size_t count) {
            for (std::size_t j = 0; j < count; ++j)
                if (values[j] < best.value) best = {values[j], ids[j]};
        });
}

/// The first active cluster i (in index order) with value(i) < the running minimum, starting
/// from `start`: SciPy's strict-less scan, so ties go to `start`, then to the lowest index.
/// Only the slots in [first_slot, last_slot) are scanned, and `excluded` is skipped. Chunks of
/// the active list in parallel, joined in chunk order, so the answer is the sequential one for
/// every thread count.
template <class Value>
[[nodiscard]] ScanBest scan_minimum(const ActiveList& active, const parallel::Schedule& schedule, ScanBest start,
                                    const Value& value, std::size_t first_slot = 0, std::uint32_t excluded = no_cluster,
                                    std::size_t last_slot = std::numeric_limits<std::size_t>::max()) {
    return parallel::reduce(
        first_slot, std::min(last_slot, active.slots()), schedule, start,
        [&](std::size_t first, std::size_t last, ScanBest& best) {
            scan_slots(active, first, last, excluded, value, best);
        },
        [](ScanBest& total, const ScanBest& partial) {
            if (partial.value < total.value) total = partial;
        });
}

/// body(i) for every active cluster, chunks in parallel (each i written by one task only).
template <class Body>
void for_active(const ActiveList& active, const parallel::Schedule& schedule, Body&& body) {
    parallel::for_chunks(0, active.slots(), schedule, [&](std::size_t first, std::size_t last) {
        for (std::size_t p = first; p < last; ++p)
            if (const std::uint32_t i = active.at(p); i != no_cluster) body(i);
    });
}

/// One merge as a nearest-neighbour chain or Prim's algorithm records it: clusters (or
/// observations) x and y, at `height`.
struct MatrixMerge {
    std::uint32_t x = 0;
    std::uint32_t y = 0;
    double height = 0;
};

/// The tree of merges given in any order whose heights make a valid dendrogram: stably sorted
/// by height, then each merge joins the clusters holding x and y (SciPy's label(); union-find),
/// the smaller id first. Node n + k is the k-th merge after the sort: the row order SciPy
/// returns. O(n log n).
[[nodiscard]] inline ClusterTree tree_of_sorted_merges(std::size_t n, std::vector<MatrixMerge> merges) {
    std::stable_sort(merges.begin(), merges.end(),
                     [](const MatrixMerge& a, const MatrixMerge& b) { return a.height < b.height; });
    ClusterTree tree;
    tree.nodes.resize(2 * n - 1);
    std::vector<NodeIndex> parent(2 * n - 1);
    std::iota(parent.begin(), parent.end(), NodeIndex{0});
    auto find = [&](NodeIndex v) {
        NodeIndex root = v;
        while (parent[root] != root) root = parent[root];
        while (parent[v] != root) v = std::exchange(parent[v], root);
        return root;
    };
    for (std::size_t k = 0; k < merges.size(); ++k) {
        const NodeIndex a = find(merges[k].x), b = find(merges[k].y);
        if (a == b) throw InternalError("matrix linkage: a merge joins a cluster with itself");
        const auto node = static_cast<NodeIndex>(n + k);
        tree.nodes[node] = {std::min(a, b), std::max(a, b), merges[k].height};
        parent[a] = parent[b] = node;
    }
    return tree;
}

/// Throws InputError when a Lance-Williams update left no finite candidate (a NaN or an
/// overflow from dissimilarities that are not Euclidean where the method needs them).
inline void check_candidate(const ScanBest& best, const char* method) {
    if (best.id == no_cluster)
        throw InputError(std::string(method) +
                         " linkage: every remaining dissimilarity is NaN or infinite (the input distances are not "
                         "Euclidean, or too large, for this method)");
}

} // namespace detail
} // namespace agglo
