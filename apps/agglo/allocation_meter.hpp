#pragma once
// Heap bytes a build takes at its peak, for `agglo time`: the replaced operator new and delete
// of allocation_hooks.cpp count while a meter is running. Only the agglo executable links the
// hooks; elsewhere (the unit tests) installed() is false and nothing is counted.

#include <atomic>
#include <cstddef>

namespace agglo::app {

namespace allocation_detail {
// Written by the hooks, one relaxed atomic update per allocation while `counting` is set.
inline constinit std::atomic<bool> installed{false};
inline constinit std::atomic<bool> counting{false};
inline constinit std::atomic<std::ptrdiff_t> net_bytes{0};
inline constinit std::atomic<std::ptrdiff_t> peak_bytes{0};
} // namespace allocation_detail

/// Measures the most heap bytes (malloc_usable_size of each block taken through operator new,
/// less those freed) held at once between its construction and peak(), on every thread. One
/// at a time; not for timed runs (each allocation then costs two atomic updates).
class AllocationMeter {
public:
    AllocationMeter() {
        allocation_detail::net_bytes.store(0, std::memory_order_relaxed);
        allocation_detail::peak_bytes.store(0, std::memory_order_relaxed);
        allocation_detail::counting.store(true, std::memory_order_seq_cst);
    }
    ~AllocationMeter() { allocation_detail::counting.store(false, std::memory_order_seq_cst); }
    AllocationMeter(const AllocationMeter&) = delete;
    AllocationMeter& operator=(const AllocationMeter&) = delete;

    /// False when this program does not link the hooks: peak() is then 0, not a measurement.
    [[nodiscard]] static bool installed() { return allocation_detail::installed.load(std::memory_order_relaxed); }
    [[nodiscard]] std::size_t peak() const {
        const std::ptrdiff_t peak = allocation_detail::peak_bytes.load(std::memory_order_relaxed);
        return peak > 0 ? static_cast<std::size_t>(peak) : 0;
    }
};

} // namespace agglo::app
