#pragma once
// Running a command's work in a oneTBB arena of the thread count the user asked for.

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/partitioner.h>
#include <oneapi/tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <thread>
#include <utility>

namespace agglo::app {

/// A oneTBB task arena of `threads` threads, with TBB's global limit raised to match, so that
/// more threads than cores (oversubscription runs) are honoured. The engine never starts threads:
/// the builders and the renderer run in whatever arena `run` is called from.
class ThreadArena {
public:
    explicit ThreadArena(int threads)
            : limit_(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads)), arena_(threads) {
    }

    /// Starts the arena's worker threads and returns the seconds it took. oneTBB creates them at
    /// the arena's first parallel work, so a program that builds once would pay their start in
    /// its first build; a renderer starts its arena when it starts up, and so do the commands.
    /// Each of one task per thread waits, 20 ms at most, until all have begun: every worker has
    /// then joined, or the machine is too busy to wait for (oversubscribed arenas).
    double start() {
        const auto begin = std::chrono::steady_clock::now();
        arena_.initialize();
        const int threads = arena_.max_concurrency();
        arena_.execute([threads] {
            std::atomic<int> begun{0};
            tbb::parallel_for(
                0, threads,
                [&](int) {
                    begun.fetch_add(1);
                    const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(20);
                    while (begun.load() < threads && std::chrono::steady_clock::now() < give_up)
                        std::this_thread::yield();
                },
                tbb::static_partitioner{});
        });
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    }

    /// f() inside the arena; returns what f returns.
    template <class F>
    decltype(auto) run(F&& f) {
        return arena_.execute(std::forward<F>(f));
    }

private:
    tbb::global_control limit_;
    tbb::task_arena arena_;
};

} // namespace agglo::app
