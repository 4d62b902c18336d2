#pragma once
// Running a command's work in a oneTBB arena of the thread count the user asked for.

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include <cstddef>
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
