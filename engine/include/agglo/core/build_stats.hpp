#pragma once

#include <cstdint>

namespace agglo {

/// Work counters a builder fills in when its Config names a BuildStats; machine-independent
/// measures of how much searching a build did (used by perf/ and the hang guards in tests).
struct BuildStats {
    std::uint64_t merges = 0;               ///< internal nodes created
    std::uint64_t best_match_queries = 0;   ///< k-d tree (or brute-force) best-match searches
    std::uint64_t nodes_visited = 0;        ///< k-d tree nodes opened by those searches
    std::uint64_t distance_evaluations = 0; ///< calls of d(A, B)
    std::uint64_t chain_steps = 0;          ///< pushes onto a nearest-neighbour chain
    std::uint64_t merge_decided = 0;        ///< chain answers a merge decided without a query
    std::uint64_t heap_pops = 0;            ///< entries taken from the priority queue
    std::uint64_t rebuilds = 0;             ///< k-d tree rebuilds after shrinking
    std::uint64_t phases = 0;               ///< phases of the parallel builder (cut, chains, gather)
    std::uint64_t rounds = 0; ///< rounds of PLOC or of ChainRoundsBuilder (search in parallel, merge every mutual pair)

    BuildStats& operator+=(const BuildStats& o) {
        merges += o.merges;
        best_match_queries += o.best_match_queries;
        nodes_visited += o.nodes_visited;
        distance_evaluations += o.distance_evaluations;
        chain_steps += o.chain_steps;
        merge_decided += o.merge_decided;
        heap_pops += o.heap_pops;
        rebuilds += o.rebuilds;
        phases += o.phases;
        rounds += o.rounds;
        return *this;
    }
};

} // namespace agglo
