#pragma once
// The few parallel patterns agglo uses. Every parallel loop in the engine goes through here.

#include <agglo/core/random.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#ifndef AGGLO_PARALLEL_STD_THREADS
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>
#endif

namespace agglo::parallel {

/// How a parallel region is scheduled. The default is the normal, fastest schedule. A non-zero
/// perturbation seed makes every chunk first yield, or (one chunk in eight) sleep a
/// pseudo-random 0-50 microseconds, so the determinism tests can run the same input under many
/// different interleavings.
struct Schedule {
    std::size_t grain = 1024;       ///< elements per chunk handed to one task
    std::uint64_t perturb_seed = 0; ///< 0: no perturbation; otherwise the seed of the sleeps
};

namespace detail {
inline void perturb(const Schedule& schedule, std::size_t chunk_begin) {
    if (schedule.perturb_seed == 0) return;
    const std::uint64_t z = SplitMix64::mix(schedule.perturb_seed + SplitMix64::increment * (chunk_begin + 1));
    if (z % 8 != 0) std::this_thread::yield();
    else std::this_thread::sleep_for(std::chrono::microseconds(z % 50));
}
} // namespace detail

#ifdef AGGLO_PARALLEL_STD_THREADS
// Race-check backend: the same patterns on plain std::thread workers, so ThreadSanitizer (which
// reports false races inside Debian's uninstrumented TBB) sees every synchronisation.

/// Number of std::thread workers a parallel loop uses in this backend.
inline std::atomic<unsigned>& std_thread_count() {
    static std::atomic<unsigned> count{4};
    return count;
}

template <class Body>
void for_chunks(std::size_t begin, std::size_t end, const Schedule& schedule, Body&& body) {
    if (begin >= end) return;
    const std::size_t grain = std::max<std::size_t>(1, schedule.grain);
    std::atomic<std::size_t> next{begin};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&] {
        for (;;) {
            const std::size_t b = next.fetch_add(grain);
            if (b >= end) return;
            try {
                detail::perturb(schedule, b);
                body(b, std::min(end, b + grain));
            } catch (...) {
                std::lock_guard lock(error_mutex);
                if (!error) error = std::current_exception();
            }
        }
    };
    std::vector<std::thread> threads;
    for (unsigned t = 1; t < std_thread_count(); ++t) threads.emplace_back(worker);
    worker();
    for (std::thread& t : threads) t.join();
    if (error) std::rethrow_exception(error);
}

/// Threads a parallel loop may use here: the worker count of this backend.
inline std::size_t concurrency() { return std_thread_count(); }

template <class F, class G>
void invoke(F&& f, G&& g) {
    std::exception_ptr error;
    std::thread other([&] {
        try {
            f();
        } catch (...) {
            error = std::current_exception();
        }
    });
    g();
    other.join();
    if (error) std::rethrow_exception(error);
}

template <class It, class Less>
void sort(It first, It last, Less less) {
    std::sort(first, last, less);
}

#else

/// Runs body(chunk_begin, chunk_end) over [begin, end) in chunks of about schedule.grain, in
/// the calling thread's task arena; exceptions propagate to the caller.
template <class Body>
void for_chunks(std::size_t begin, std::size_t end, const Schedule& schedule, Body&& body) {
    if (begin >= end) return;
    const std::size_t grain = std::max<std::size_t>(1, schedule.grain);
    if (end - begin <= grain && schedule.perturb_seed == 0) {
        body(begin, end);
        return;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(begin, end, grain),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          detail::perturb(schedule, r.begin());
                          body(r.begin(), r.end());
                      });
}

/// Threads a parallel loop may use here: the calling thread's task arena, capped by
/// tbb::global_control's max_allowed_parallelism.
inline std::size_t concurrency() {
    const auto arena = static_cast<std::size_t>(std::max(1, tbb::this_task_arena::max_concurrency()));
    return std::min(arena, tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

/// Runs f and g, possibly in parallel, in the calling thread's task arena.
template <class F, class G>
void invoke(F&& f, G&& g) {
    tbb::parallel_invoke(std::forward<F>(f), std::forward<G>(g));
}

/// Parallel sort; the result is fully determined when `less` is a strict total order.
template <class It, class Less>
void sort(It first, It last, Less less) {
    tbb::parallel_sort(first, last, less);
}

#endif

/// parallel::invoke under `schedule`'s perturbation (none by default): f and then g first yield
/// or sleep as the for_chunks chunks starting at `key` and `key + 1` would, so the determinism
/// tests can reorder recursive tasks too.
template <class F, class G>
void invoke(const Schedule& schedule, std::size_t key, F&& f, G&& g) {
    invoke(
        [&] {
            detail::perturb(schedule, key);
            f();
        },
        [&] {
            detail::perturb(schedule, key + 1);
            g();
        });
}

/// Deterministic reduction over [begin, end): the range is cut into fixed chunks of
/// schedule.grain elements (a function of the range and the grain alone), body(first, last,
/// partial) folds each chunk into its own partial, starting from `identity`, in parallel, and
/// join(total, partial) then folds the partials into `identity` in chunk order, on the calling
/// thread. The result is therefore the same bits for every thread count and schedule, even for
/// joins that are not associative in floating point. O(chunks) extra memory.
template <class T, class Body, class Join>
[[nodiscard]] T reduce(std::size_t begin, std::size_t end, const Schedule& schedule, const T& identity, Body&& body,
                       Join&& join) {
    T total = identity;
    if (begin >= end) return total;
    const std::size_t grain = std::max<std::size_t>(1, schedule.grain);
    if (end - begin <= grain) { // one chunk, folded as below but with no partials to allocate
        T partial = identity;
        body(begin, end, partial);
        join(total, partial);
        return total;
    }
    const std::size_t chunks = (end - begin + grain - 1) / grain;
    std::vector<T> partials(chunks, identity);
    for_chunks(0, chunks, Schedule{1, schedule.perturb_seed}, [&](std::size_t first, std::size_t last) {
        for (std::size_t c = first; c < last; ++c)
            body(begin + c * grain, std::min(end, begin + (c + 1) * grain), partials[c]);
    });
    for (const T& partial : partials) join(total, partial);
    return total;
}

/// Exclusive prefix sums: out[i] = count(0) + ... + count(i - 1) for i < n; returns the sum of
/// all n. Two parallel passes over fixed chunks of schedule.grain (chunk sums, then each chunk
/// from its offset); integer sums are exact, so every schedule gives the same result. `count`
/// must be a pure function of i; the sums must fit in T.
template <class T, class Count>
T exclusive_scan(std::size_t n, const Schedule& schedule, std::vector<T>& out, Count&& count) {
    out.resize(n);
    if (n == 0) return T{};
    const std::size_t grain = std::max<std::size_t>(1, schedule.grain);
    const std::size_t chunks = (n + grain - 1) / grain;
    std::vector<T> offsets(chunks + 1, T{});
    for_chunks(0, chunks, Schedule{1, schedule.perturb_seed}, [&](std::size_t first, std::size_t last) {
        for (std::size_t c = first; c < last; ++c) {
            T sum{};
            for (std::size_t i = c * grain, end = std::min(n, (c + 1) * grain); i < end; ++i) sum += count(i);
            offsets[c + 1] = sum;
        }
    });
    for (std::size_t c = 0; c < chunks; ++c) offsets[c + 1] += offsets[c];
    for_chunks(0, chunks, Schedule{1, schedule.perturb_seed}, [&](std::size_t first, std::size_t last) {
        for (std::size_t c = first; c < last; ++c) {
            T sum = offsets[c];
            for (std::size_t i = c * grain, end = std::min(n, (c + 1) * grain); i < end; ++i) {
                out[i] = sum;
                sum += count(i);
            }
        }
    });
    return offsets[chunks];
}

} // namespace agglo::parallel
