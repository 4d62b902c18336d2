#pragma once
// FLANN's hierarchical k-means tree behind a plain interface, so that FLANN's headers stay in
// one translation unit of the engine and its users need neither them nor FLANN's flags.

#include <agglo/config.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#if !AGGLO_HAS_FLANN
#error "agglo was configured with AGGLO_WITH_FLANN=OFF: FLANN's k-means tree and FlannChainBuilder are not in it"
#endif

namespace agglo::detail {

/// FLANN's hierarchical k-means tree (Muja and Lowe, VISAPP 2009) over rows of doubles, kept by
/// pointer, in squared Euclidean distance: k-nearest queries that examine about `checks` points
/// (0: exact), removal and insertion. Deterministic: Gonzales centres draw std::rand, which each
/// step that draws seeds from the tree's own sequence under a process-wide lock (CONTRIBUTING.md,
/// "Dependencies, and why"). Build O(n log n) times the k-means iterations, a query O(checks +
/// depth). One thread at a time per tree (scratch buffers); distinct trees concurrently.
class FlannKMeansTree {
public:
    FlannKMeansTree(const double* rows, std::size_t count, std::size_t dimension, std::uint32_t branching,
                    std::uint32_t seed);
    ~FlannKMeansTree();
    FlannKMeansTree(FlannKMeansTree&&) noexcept;
    FlannKMeansTree& operator=(FlannKMeansTree&&) noexcept;

    /// Adds `row` (kept by pointer) under the next id.
    void insert(const double* row);
    /// Removes the row with this id from every later answer.
    void remove(std::size_t id);
    /// Fills `ids` and `squared_distances` with the (up to) k live rows nearest to `query`, nearest
    /// first, examining about `checks` points (0: every point, the exact answer), FLANN's
    /// squared distances as FLANN computes them.
    void nearest(const double* query, std::size_t k, std::uint32_t checks, std::vector<std::size_t>& ids,
                 std::vector<double>& squared_distances) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

} // namespace agglo::detail
