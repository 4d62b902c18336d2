#pragma once
// The dissimilarity matrix that the matrix linkage builders update in place, in either of two
// layouts (DESIGN.md, "The matrix in a square or in a triangle"), and its Lance-Williams store.

#include <agglo/core/cluster_tree.hpp>
#include <agglo/core/condensed_matrix.hpp>
#include <agglo/core/error.hpp>
#include <agglo/core/parallel.hpp>
#include <agglo/core/point_table.hpp>
#include <agglo/linkage/detail/linkage_core.hpp>
#include <agglo/linkage/detail/matrix_scan.hpp>
#include <agglo/linkage/lance_williams.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace agglo::detail {

/// An uninitialised buffer of doubles for a matrix, 2 MiB-aligned and, on Linux, backed by
/// transparent huge pages where the kernel offers them on request (a fresh buffer otherwise
/// costs a page fault per 4 KiB). The largest buffer released is kept for the next build (a
/// mutex guards it), its pages lazily freed (MADV_FREE: the kernel takes them back under memory
/// pressure, and a later build that finds them still there writes over them without a page
/// fault): up to a quarter of the memory where the kernel takes that advice, up to 64 MiB
/// where it does not. Fresh pages are a cost that repeated calls would otherwise pay every time,
/// a third of a call in the runs measured (DESIGN.md, "The matrix in a square or in a
/// triangle").
class MatrixBuffer {
public:
    /// `count` doubles; MemoryError naming `what`, before allocating, where they would not
    /// fit in the machine's memory.
    MatrixBuffer(std::size_t count, const std::string& what) : values_(allocate(count, what)) {}
    [[nodiscard]] double* data() { return values_.get(); }
    [[nodiscard]] const double* data() const { return values_.get(); }

    /// Frees the kept buffer, if any; returns its size in bytes.
    static std::size_t release_kept() {
        const std::lock_guard lock(cache().mutex);
        std::free(std::exchange(cache().buffer, nullptr));
        return std::exchange(cache().bytes, 0);
    }

private:
    struct Release {
        std::size_t bytes = 0;
        void operator()(double* p) const { release(p, bytes); }
    };
    using Buffer = std::unique_ptr<double[], Release>;
    struct Cache {
        std::mutex mutex;
        double* buffer = nullptr;
        std::size_t bytes = 0;
        ~Cache() { std::free(buffer); }
    };
    static Cache& cache() {
        static Cache kept;
        return kept;
    }
    /// Whether a released buffer of `bytes` at p may be kept: its pages lazily freed, or small.
    static bool keepable(double* p, std::size_t bytes) {
        constexpr std::size_t small = std::size_t(64) << 20;
#ifdef MADV_FREE
        const std::uint64_t memory = physical_memory_bytes();
        if (memory != 0 && bytes <= memory / 4 && madvise(p, bytes, MADV_FREE) == 0) return true;
#endif
        (void)p;
        return bytes <= small;
    }
    static void release(double* p, std::size_t bytes) {
        if (keepable(p, bytes)) {
            const std::lock_guard lock(cache().mutex);
            if (cache().bytes <= bytes) {
                std::swap(cache().buffer, p);
                std::swap(cache().bytes, bytes);
            }
        }
        std::free(p);
    }
    static Buffer allocate(std::size_t count, const std::string& what) {
        check_fits_in_memory(count, sizeof(double), what,
                             "Single, ward, centroid and median linkage of observation vectors need no matrix");
        constexpr std::size_t huge_page = std::size_t(1) << 21;
        const std::size_t bytes =
            (std::max<std::size_t>(count, 1) * sizeof(double) + huge_page - 1) / huge_page * huge_page;
        {
            const std::lock_guard lock(cache().mutex);
            if (cache().buffer && cache().bytes >= bytes)
                return Buffer(std::exchange(cache().buffer, nullptr), Release{std::exchange(cache().bytes, 0)});
        }
        auto* p = static_cast<double*>(std::aligned_alloc(huge_page, bytes));
        if (!p) throw std::bad_alloc();
#ifdef MADV_HUGEPAGE
        (void)madvise(p, bytes, MADV_HUGEPAGE); // a hint: without it the buffer works the same
#endif
        return Buffer(p, Release{bytes});
    }
    Buffer values_;
};

/// The dissimilarities in a full symmetric n x n square, rows contiguous: every scan reads a
/// row in order, at twice the condensed matrix's memory.
class SquareMatrix {
public:
    /// fill_right(i, p) writes d(i, j) for j > i at p[j - i - 1]; rows in parallel, then the
    /// lower triangle from the upper one, in tiles so that both stay in cache.
    template <class FillRight>
    SquareMatrix(std::size_t n, const parallel::Schedule& schedule, FillRight&& fill_right)
            : n_(n), values_(n * n, "the " + std::to_string(n) + " x " + std::to_string(n) + " distance matrix") {
        double* v = values_.data();
        parallel::for_chunks(0, n_, parallel::Schedule{16, schedule.perturb_seed},
                             [&](std::size_t first, std::size_t last) {
                                 for (std::size_t i = first; i < last; ++i) {
                                     v[i * n_ + i] = 0;
                                     if (i + 1 < n_) fill_right(i, &v[i * n_ + i + 1]);
                                 }
                             });
        constexpr std::size_t tile = 64;
        parallel::for_chunks(0, (n_ + tile - 1) / tile, parallel::Schedule{1, schedule.perturb_seed},
                             [&](std::size_t first, std::size_t last) {
                                 for (std::size_t ti = first; ti < last; ++ti)
                                     for (std::size_t tj = 0; tj <= ti; ++tj)
                                         for (std::size_t i = ti * tile; i < std::min(n_, (ti + 1) * tile); ++i)
                                             for (std::size_t j = tj * tile; j < std::min(i, (tj + 1) * tile); ++j)
                                                 v[i * n_ + j] = v[j * n_ + i];
                             });
    }

    [[nodiscard]] double operator()(std::size_t i, std::size_t j) const { return values_.data()[i * n_ + j]; }
    /// d(x, i) at [i].
    [[nodiscard]] const double* row(std::size_t x) const { return values_.data() + x * n_; }
    /// A callable i -> d(x, i), for scans.
    [[nodiscard]] auto from(std::size_t x) const {
        return [row = row(x)](std::uint32_t i) { return row[i]; };
    }
    /// Rows are read in order: a merge rewrites each entry in one pass.
    static constexpr bool gathers = false;
    /// d(kept, i) = f(d(removed, i), d(kept, i)).
    template <class F>
    void rewrite(std::size_t removed, std::size_t kept, std::size_t i, F&& f) {
        double* v = values_.data();
        v[i * n_ + kept] = v[kept * n_ + i] = f(v[removed * n_ + i], v[kept * n_ + i]);
    }

private:
    std::size_t n_;
    MatrixBuffer values_;
};

/// The dissimilarities in pdist's condensed triangle, each pair once: the memory of SciPy's and
/// fastcluster's matrix, but d(x, i) for i < x lies in column x of the triangle, one cache line
/// per entry.
class TriangleMatrix {
public:
    /// fill_right(i, p) writes d(i, j) for j > i at p[j - i - 1]; rows in parallel.
    template <class FillRight>
    TriangleMatrix(std::size_t n, const parallel::Schedule& schedule, FillRight&& fill_right)
            : values_(condensed_size(n), "the condensed distance matrix of " + std::to_string(n) + " observations"),
              row_(n) {
        for (std::size_t i = 0; i < n; ++i)
            row_[i] = std::ptrdiff_t(condensed_index(n, i, i + 1)) - std::ptrdiff_t(i) - 1;
        parallel::for_chunks(0, n - 1, parallel::Schedule{16, schedule.perturb_seed},
                             [&](std::size_t first, std::size_t last) {
                                 for (std::size_t i = first; i < last; ++i) fill_right(i, at(i, i + 1));
                             });
    }

    [[nodiscard]] double operator()(std::size_t i, std::size_t j) const { return i < j ? *at(i, j) : *at(j, i); }
    /// i -> d(x, i), for scans, also `batch` at a time (detail::BatchValue): column x of the
    /// triangle defeats the hardware's prefetcher, so a batch asks for all its lines first.
    struct From {
        static constexpr std::size_t batch = 64;
        const double* values;
        const std::ptrdiff_t* row;
        std::size_t x;
        [[nodiscard]] const double* at(std::uint32_t i) const {
            return i > x ? values + row[x] + std::ptrdiff_t(i) : values + row[i] + std::ptrdiff_t(x);
        }
        [[nodiscard]] double operator()(std::uint32_t i) const { return *at(i); }
        void operator()(const std::uint32_t* ids, double* out, double) const {
            for (std::size_t j = 0; j < batch; ++j) __builtin_prefetch(at(ids[j]));
            for (std::size_t j = 0; j < batch; ++j) out[j] = *at(ids[j]);
        }
    };
    [[nodiscard]] From from(std::size_t x) const { return {values_.data(), row_.data(), x}; }
    /// Columns are read one cache line per entry, each load waiting on memory: a merge reads a
    /// block of entries before it computes any, so that many loads are in flight at once.
    static constexpr bool gathers = true;
    void set(std::size_t i, std::size_t j, double v) { *(i < j ? at(i, j) : at(j, i)) = v; }

private:
    /// d(i, j) for i < j: row_[i] + j in the triangle.
    [[nodiscard]] double* at(std::size_t i, std::size_t j) { return values_.data() + row_[i] + std::ptrdiff_t(j); }
    [[nodiscard]] const double* at(std::size_t i, std::size_t j) const {
        return values_.data() + row_[i] + std::ptrdiff_t(j);
    }
    MatrixBuffer values_;
    std::vector<std::ptrdiff_t> row_;
};

/// A condensed matrix copied into `Matrix`.
template <class Matrix>
[[nodiscard]] Matrix copy_matrix(CondensedView matrix, const parallel::Schedule& schedule) {
    const std::size_t n = matrix.observations;
    return Matrix(n, schedule, [&](std::size_t i, double* right) {
        const double* source = matrix.values.data() + condensed_index(n, i, i + 1);
        std::copy(source, source + (n - 1 - i), right);
    });
}

/// Euclidean distances between the rows of `points` in `Matrix`, each computed once as pdist
/// does (no condensed matrix in between), eight rows' sums side by side (add_squared_distances:
/// each in pdist's order, so the same bits, without one chain of dependent additions per pair).
/// InputError naming the first pair whose distance overflows, found from the first row the
/// parallel fill saw one in.
template <class Matrix, RowsOfPoints Points>
[[nodiscard]] Matrix euclidean_matrix(const Points& points, const parallel::Schedule& schedule) {
    const std::size_t n = points.rows(), dim = points.dimension;
    std::atomic<std::size_t> first_overflow{n};
    Matrix matrix(n, schedule, [&](std::size_t i, double* right) {
        const auto* x = points.row(i);
        bool finite = true;
        constexpr std::size_t lanes = 8;
        std::size_t j = i + 1;
        for (; j + lanes <= n; j += lanes) {
            const std::remove_cvref_t<decltype(*x)>* rows[lanes];
            for (std::size_t l = 0; l < lanes; ++l) rows[l] = points.row(j + l);
            double sum[lanes] = {};
            add_squared_distances(x, rows, 0, dim, sum);
            for (std::size_t l = 0; l < lanes; ++l) {
                right[j + l - i - 1] = std::sqrt(sum[l]);
                finite &= std::isfinite(right[j + l - i - 1]);
            }
        }
        for (; j < n; ++j) {
            right[j - i - 1] = pdist_euclidean(x, points.row(j), dim);
            finite &= std::isfinite(right[j - i - 1]);
        }
        for (std::size_t seen = first_overflow.load(); !finite && i < seen;)
            if (first_overflow.compare_exchange_weak(seen, i)) break;
    });
    if (const std::size_t i = first_overflow.load(); i < n)
        for (std::size_t j = i + 1; j < n; ++j)
            if (!std::isfinite(matrix(i, j)))
                throw InputError("the distance between observations " + std::to_string(i) + " and " +
                                 std::to_string(j) + " overflows (coordinates too large)");
    return matrix;
}

/// The matrix as a store of detail/linkage_core.hpp: a merge rewrites the kept cluster's row
/// and column by the Lance-Williams update U, in parallel over the active clusters.
template <lance_williams::Update U, class Matrix>
class LanceWilliamsStore {
public:
    LanceWilliamsStore(Matrix matrix, std::size_t n, const parallel::Schedule& schedule)
            : d_(std::move(matrix)), size_(n, 1), to_kept_(Matrix::gathers ? n : 0), schedule_(schedule) {}

    [[nodiscard]] double operator()(std::uint32_t i, std::uint32_t j) const { return d_(i, j); }
    [[nodiscard]] auto from(std::uint32_t x) const { return d_.from(x); }
    void merge(std::uint32_t removed, std::uint32_t kept, double d_merged, const ActiveList& active) {
        const std::int64_t n_removed = size_[removed], n_kept = size_[kept];
        size_[removed] = 0;
        size_[kept] = n_removed + n_kept;
        const auto update = [&](std::uint32_t i, double d_removed, double d_kept) {
            return U::update(d_removed, d_kept, d_merged, n_removed, n_kept, size_[i]);
        };
        if constexpr (Matrix::gathers) {
            merge_by_blocks(removed, kept, active, update);
        } else {
            for_active(active, schedule_, [&](std::uint32_t i) {
                if (i == kept) return;
                d_.rewrite(removed, kept, i, [&](double a, double b) { return update(i, a, b); });
            });
        }
    }
    /// d(kept, z) at [z] for the active z, as the last merge left them.
    [[nodiscard]] const double* distances_to(std::uint32_t kept, const ActiveList&) const {
        if constexpr (Matrix::gathers) return to_kept_.data();
        else return d_.row(kept);
    }
    [[nodiscard]] static const char* name() { return U::name; }

private:
    /// The merge in blocks of active clusters: the block's two distances each, then the
    /// updates, then the writes. Square roots and divisions between the loads would leave
    /// fewer of them in flight (DESIGN.md, "The matrix in a square or in a triangle").
    template <class Update>
    void merge_by_blocks(std::uint32_t removed, std::uint32_t kept, const ActiveList& active, const Update& update) {
        const auto to_removed = d_.from(removed), to_kept = d_.from(kept);
        parallel::for_chunks(0, active.slots(), schedule_, [&](std::size_t first, std::size_t last) {
            constexpr std::size_t block = 256;
            std::uint32_t ids[block];
            double a[block], b[block];
            for (std::size_t p = first; p < last;) {
                std::size_t held = 0;
                for (; p < last && held < block; ++p)
                    if (const std::uint32_t i = active.at(p); i != no_cluster && i != kept) ids[held++] = i;
                for (std::size_t j = 0; j < held; ++j) a[j] = to_removed(ids[j]);
                for (std::size_t j = 0; j < held; ++j) b[j] = to_kept(ids[j]);
                for (std::size_t j = 0; j < held; ++j) b[j] = update(ids[j], a[j], b[j]);
                for (std::size_t j = 0; j < held; ++j) {
                    d_.set(kept, ids[j], b[j]);
                    to_kept_[ids[j]] = b[j];
                }
            }
        });
    }

    Matrix d_;
    std::vector<std::int64_t> size_;
    std::vector<double> to_kept_; // d(kept, z) of the last merge; the square's kept row holds them itself
    parallel::Schedule schedule_;
};

/// Whether `config` puts the matrix of n observations in the square.
[[nodiscard]] inline bool square_layout(std::size_t n, const MatrixBuilderConfig& config) {
    using Layout = MatrixBuilderConfig::Layout;
    if (config.layout != Layout::automatic) return config.layout == Layout::square;
    std::uint64_t limit = config.square_limit_bytes;
    if (const std::uint64_t memory = physical_memory_bytes(); memory != 0) limit = std::min(limit, memory / 4);
    return n <= limit / sizeof(double) / std::max<std::size_t>(n, 1);
}

/// algorithm(store, n) over the LanceWilliamsStore<U> of `input` (a CondensedView of at least 1
/// observation, or rows of points whose Euclidean distances it computes) in the layout
/// `config` picks: the one entry of the builders that update the matrix.
template <lance_williams::Update U, class Input, class Algorithm>
[[nodiscard]] ClusterTree lance_williams_tree(const Input& input, const MatrixBuilderConfig& config,
                                              Algorithm&& algorithm) {
    constexpr bool points = RowsOfPoints<Input>;
    const std::size_t n = [&] {
        if constexpr (points) return input.rows();
        else return input.observations;
    }();
    check_element_count(n);
    if (n == 1) return ClusterTree{{ClusterNode{}}};
    const auto run = [&]<class Matrix>(std::type_identity<Matrix>) {
        LanceWilliamsStore<U, Matrix> store(
            [&] {
                if constexpr (points) return euclidean_matrix<Matrix>(input, config.schedule);
                else return copy_matrix<Matrix>(input, config.schedule);
            }(),
            n, config.schedule);
        return algorithm(store, n);
    };
    if (square_layout(n, config)) return run(std::type_identity<SquareMatrix>{});
    return run(std::type_identity<TriangleMatrix>{});
}

/// The algorithm a LanceWilliamsBuilder runs over its store.
enum class MatrixAlgorithm {
    nn_chain, ///< nearest-neighbour chains (nn_chain_merges): reducible updates only
    generic,  ///< Muellner's generic algorithm (generic_tree): any update
};

/// The two entries of MatrixNnChainBuilder and MatrixGenericBuilder: the algorithm over the
/// LanceWilliamsStore of a condensed matrix, or of points' Euclidean distances.
template <MatrixAlgorithm A>
struct LanceWilliamsBuilder {
    using Config = MatrixBuilderConfig;

    /// From a condensed matrix of at least 1 observation (validate_condensed first).
    template <lance_williams::Update U>
    [[nodiscard]] static ClusterTree build(CondensedView matrix, U = {}, const Config& config = {}) {
        return lance_williams_tree<U>(matrix, config, run<U>(config));
    }

    /// From the rows of `points` (a PointTable or PointRows; at least 1, finite) under the
    /// Euclidean distance, each computed once as pdist does, straight into the matrix.
    template <lance_williams::Update U, RowsOfPoints Points>
    [[nodiscard]] static ClusterTree build_euclidean(const Points& points, U = {}, const Config& config = {}) {
        return lance_williams_tree<U>(points, config, run<U>(config));
    }

private:
    template <lance_williams::Update U>
    static auto run(const Config& config) {
        static_assert(A != MatrixAlgorithm::nn_chain || U::reducible,
                      "nearest-neighbour chains are exact for reducible linkages only");
        return [&config](auto& store, std::size_t n) {
            if constexpr (A == MatrixAlgorithm::nn_chain)
                return tree_of_sorted_merges(n, nn_chain_merges(store, n, config));
            else return generic_tree(store, n, config);
        };
    }
};

} // namespace agglo::detail
