#pragma once
// Shared pieces of the matrix linkage builders (agglomerative/matrix_*.hpp): the list of
// active clusters, the first-index minimum scan, and the tree from SciPy-ordered merges.

#include <agglo/core/build_stats.hpp>
#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/dissimilarity/lance_williams.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <mutex>
#include <new>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace agglo {

/// Settings of the matrix linkage builders (MatrixMstBuilder, MatrixNnChainBuilder,
/// MatrixGenericBuilder).
struct MatrixBuilderConfig {
    parallel::Schedule schedule{4096}; ///< clusters per task in each scan and update; larger scans split
    BuildStats* stats = nullptr;       ///< where to add work counters; null to skip
};

namespace detail {

inline constexpr std::uint32_t no_cluster = std::numeric_limits<std::uint32_t>::max();

/// The clusters still active, in increasing index order (the order SciPy scans them in, which
/// decides ties). Removal marks a slot dead; the list is compacted, keeping the order, once
/// half of it is dead, so a scan costs O(active) amortised.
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
    /// The slot of an alive cluster: the clusters above it are in the slots after it.
    [[nodiscard]] std::size_t slot_of(std::uint32_t id) const { return slot_[id]; }
    [[nodiscard]] std::uint32_t first() const {
        for (const std::uint32_t id : ids_)
            if (id != no_cluster) return id;
        return no_cluster;
    }
    void remove(std::uint32_t id) {
        alive_[id] = 0;
        ids_[slot_[id]] = no_cluster;
        if (++dead_ * 2 <= ids_.size()) return;
        std::size_t kept = 0;
        for (const std::uint32_t alive_id : ids_) {
            if (alive_id == no_cluster) continue;
            slot_[alive_id] = static_cast<std::uint32_t>(kept);
            ids_[kept++] = alive_id;
        }
        ids_.resize(kept);
        dead_ = 0;
    }

private:
    std::vector<std::uint32_t> ids_;  // increasing, with no_cluster holes
    std::vector<std::uint32_t> slot_; // where each alive id is in ids_
    std::vector<std::uint8_t> alive_;
    std::size_t dead_ = 0;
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

/// value(i) for the active clusters in slots [first, last) but `excluded`, in slot order, handed
/// to take(ids, values, count): `batch` at a time through the batch form where Value has one,
/// exact below bound() (read before each batch), at least bound() otherwise.
template <class Value, class Bound, class Take>
void evaluate_active(const ActiveList& active, std::size_t first, std::size_t last, std::uint32_t excluded,
                     const Value& value, Bound&& bound, Take&& take) {
    if constexpr (BatchValue<Value>) {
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

/// The dissimilarities of a condensed matrix copied into a full symmetric n x n matrix, rows
/// contiguous: a cluster's nearest-neighbour scan reads its row in order instead of a column
/// of the triangle (one cache line per entry), at twice the condensed memory. The buffer is
/// left uninitialised until filled (no zeroing pass over n^2 entries).
class SymmetricRows {
public:
    /// From a condensed matrix: each row of the triangle copied to the right of the diagonal.
    SymmetricRows(CondensedView matrix, const parallel::Schedule& schedule)
            : SymmetricRows(matrix.observations, schedule, [&](std::size_t i, double* right) {
                  const double* source = matrix.values.data() + condensed_index(matrix.observations, i, i + 1);
                  std::copy(source, source + (matrix.observations - 1 - i), right);
              }) {}

    /// Euclidean distances between the rows of `points`, each computed once as pdist does (no
    /// condensed matrix in between). InputError naming the first pair whose distance overflows,
    /// found from the first row the parallel fill saw one in.
    static SymmetricRows euclidean(const PointTable& points, const parallel::Schedule& schedule) {
        const std::size_t n = points.rows(), dim = points.dimension;
        std::atomic<std::size_t> first_overflow{n};
        SymmetricRows rows(n, schedule, [&](std::size_t i, double* right) {
            const double* x = &points.values[i * dim];
            bool finite = true;
            for (std::size_t j = i + 1; j < n; ++j) {
                right[j - i - 1] = pdist_euclidean(x, &points.values[j * dim], dim);
                finite &= std::isfinite(right[j - i - 1]);
            }
            for (std::size_t seen = first_overflow.load(); !finite && i < seen;)
                if (first_overflow.compare_exchange_weak(seen, i)) break;
        });
        if (const std::size_t i = first_overflow.load(); i < n)
            for (std::size_t j = i + 1; j < n; ++j)
                if (!std::isfinite(rows(i, j)))
                    throw InputError("the distance between observations " + std::to_string(i) + " and " +
                                     std::to_string(j) + " overflows (coordinates too large)");
        return rows;
    }

    [[nodiscard]] const double* row(std::size_t i) const { return &values_[i * n_]; }
    [[nodiscard]] double operator()(std::size_t i, std::size_t j) const { return values_[i * n_ + j]; }
    void set(std::size_t i, std::size_t j, double v) { values_[i * n_ + j] = values_[j * n_ + i] = v; }

private:
    /// fill_right(i, p) writes d(i, j) for j > i at p[j - i - 1]; rows in parallel, then the
    /// lower triangle from the upper one, in tiles so that both stay in cache.
    template <class FillRight>
    SymmetricRows(std::size_t n, const parallel::Schedule& schedule, FillRight&& fill_right)
            : n_(n), values_(allocate(n)) {
        parallel::for_chunks(0, n_, parallel::Schedule{16, schedule.perturb_seed},
                             [&](std::size_t first, std::size_t last) {
                                 for (std::size_t i = first; i < last; ++i) {
                                     values_[i * n_ + i] = 0;
                                     if (i + 1 < n_) fill_right(i, &values_[i * n_ + i + 1]);
                                 }
                             });
        constexpr std::size_t tile = 64;
        parallel::for_chunks(0, (n_ + tile - 1) / tile, parallel::Schedule{1, schedule.perturb_seed},
                             [&](std::size_t first, std::size_t last) {
                                 for (std::size_t ti = first; ti < last; ++ti)
                                     for (std::size_t tj = 0; tj <= ti; ++tj)
                                         for (std::size_t i = ti * tile; i < std::min(n_, (ti + 1) * tile); ++i)
                                             for (std::size_t j = tj * tile; j < std::min(i, (tj + 1) * tile); ++j)
                                                 values_[i * n_ + j] = values_[j * n_ + i];
                             });
    }

    /// Hands a buffer back to the one-buffer cache of square_buffer_cache().
    struct Release {
        std::size_t bytes = 0;
        void operator()(double* p) const { release(p, bytes); }
    };
    using Buffer = std::unique_ptr<double[], Release>;

    /// The last square buffer released, up to 64 MiB, kept for the next build (a mutex guards
    /// it): a fresh buffer costs a page fault per page and, early in a process, the kernel's
    /// huge-page compaction, which on a VM took longer than a 1000-point build itself (8.8 ms
    /// instead of 3.0 for complete linkage). Larger buffers go back to the system at once.
    struct Cache {
        static constexpr std::size_t max_bytes = std::size_t(64) << 20;
        std::mutex mutex;
        double* buffer = nullptr;
        std::size_t bytes = 0;
        ~Cache() { std::free(buffer); }
    };
    static Cache& square_buffer_cache() {
        static Cache cache;
        return cache;
    }
    static void release(double* p, std::size_t bytes) {
        if (bytes <= Cache::max_bytes) {
            Cache& cache = square_buffer_cache();
            const std::lock_guard lock(cache.mutex);
            if (cache.bytes <= bytes) {
                std::swap(cache.buffer, p);
                std::swap(cache.bytes, bytes);
            }
        }
        std::free(p);
    }

    /// n^2 doubles, uninitialised, 2 MiB-aligned and, on Linux, backed by transparent huge pages
    /// where the kernel offers them on request: a fresh n^2 buffer otherwise costs a page fault
    /// per 4 KiB. The cached buffer where it is large enough. MemoryError, before allocating,
    /// where they would not fit in the machine's memory.
    static Buffer allocate(std::size_t n) {
        check_fits_in_memory(n, n * sizeof(double),
                             "the " + std::to_string(n) + " x " + std::to_string(n) + " distance matrix",
                             "Single, ward, centroid and median linkage of observation vectors need no matrix");
        constexpr std::size_t huge_page = std::size_t(1) << 21;
        const std::size_t bytes = (n * n * sizeof(double) + huge_page - 1) / huge_page * huge_page;
        if (bytes <= Cache::max_bytes) {
            Cache& cache = square_buffer_cache();
            const std::lock_guard lock(cache.mutex);
            if (cache.buffer && cache.bytes >= bytes)
                return Buffer(std::exchange(cache.buffer, nullptr), Release{std::exchange(cache.bytes, 0)});
        }
        auto* p = static_cast<double*>(std::aligned_alloc(huge_page, bytes));
        if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
        (void)madvise(p, bytes, MADV_HUGEPAGE); // a hint: without it the buffer works the same
#endif
        return Buffer(p, Release{bytes});
    }
    std::size_t n_;
    Buffer values_;
};

/// The matrix as a store of detail/linkage_core.hpp: a merge rewrites the kept cluster's row
/// and column by the Lance-Williams update U, in parallel over the active clusters.
template <lance_williams::Update U>
class LanceWilliamsRows {
public:
    LanceWilliamsRows(SymmetricRows rows, std::size_t n, const parallel::Schedule& schedule)
            : d_(std::move(rows)), size_(n, 1), schedule_(schedule) {}

    [[nodiscard]] double operator()(std::uint32_t i, std::uint32_t j) const { return d_(i, j); }
    [[nodiscard]] auto from(std::uint32_t x) const {
        return [row = d_.row(x)](std::uint32_t i) { return row[i]; };
    }
    void merge(std::uint32_t removed, std::uint32_t kept, double d_merged, const ActiveList& active) {
        const std::int64_t n_removed = size_[removed], n_kept = size_[kept];
        size_[removed] = 0;
        size_[kept] = n_removed + n_kept;
        const double *row_removed = d_.row(removed), *row_kept = d_.row(kept);
        for_active(active, schedule_, [&](std::uint32_t i) {
            if (i != kept)
                d_.set(kept, i, U::update(row_removed[i], row_kept[i], d_merged, n_removed, n_kept, size_[i]));
        });
    }
    [[nodiscard]] const double* distances_to(std::uint32_t kept, const ActiveList&) const { return d_.row(kept); }
    [[nodiscard]] static const char* name() { return U::name; }

private:
    SymmetricRows d_;
    std::vector<std::int64_t> size_;
    parallel::Schedule schedule_;
};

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
