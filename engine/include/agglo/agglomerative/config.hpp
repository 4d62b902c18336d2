#pragma once
// What the builders that search a k-d tree are told.

#include <agglo/core/build_stats.hpp>
#include <agglo/spatial/kd_tree.hpp>

namespace agglo {

/// Settings of every builder that searches a k-d tree: HeapBuilder and LocallyOrderedBuilder
/// take it as their Config, ParallelLocallyOrderedBuilder's Config extends it.
///
/// Every builder's Config is a struct at namespace scope that the builder names as
/// `Builder::Config`, not a nested struct: clang 14 rejects a nested struct with default member
/// initializers as the `= {}` default argument of its enclosing class's functions.
struct KdBuilderConfig {
    KdTreeConfig index{};        ///< leaf size and rebuild policy of the k-d tree
    BuildStats* stats = nullptr; ///< where to add work counters; null to skip
};

} // namespace agglo
