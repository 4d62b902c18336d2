#pragma once

#include <agglo/linkage/detail/matrix_store.hpp>

namespace agglo {

/// The generic agglomerative algorithm over a dissimilarity matrix (Muellner 2011, Fig. 3;
/// SciPy's centroid and median linkage): candidate neighbours with lower bounds in a heap,
/// re-scanned only when stale. Any Lance-Williams update; exact, in SciPy's merge order and ties,
/// inversions included (DESIGN.md, "SciPy's linkage, tie for tie"). O(n^2) to O(n^3) time,
/// typically near O(n^2); the matrix held once as a square or a triangle. Scans and updates run
/// in parallel in the caller's task arena, the same answer for every thread count; reentrant.
struct MatrixGenericBuilder : detail::LanceWilliamsBuilder<detail::MatrixAlgorithm::generic> {};

} // namespace agglo
