#pragma once

#include <agglo/linkage/detail/matrix_store.hpp>

namespace agglo {

/// Nearest-neighbour chains over a dissimilarity matrix with a Lance-Williams update (Murtagh
/// 1983; Muellner 2011, Fig. 5; SciPy's complete, average, weighted and Ward linkage). Exact for
/// reducible updates (checked at compile time), with SciPy's ties: its rows are SciPy's bit for
/// bit (DESIGN.md, "SciPy's linkage, tie for tie"). O(n^2) time; the matrix held once as a
/// square or a triangle (MatrixBuilderConfig::layout). Scans and updates run in parallel in the
/// caller's task arena, the same answer for every thread count and layout; reentrant.
struct MatrixNnChainBuilder : detail::LanceWilliamsBuilder<detail::MatrixAlgorithm::nn_chain> {};

} // namespace agglo
