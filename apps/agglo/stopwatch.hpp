#pragma once
// The one wall-clock lap of the agglo commands.

#include <chrono>

namespace agglo::app {

/// Seconds of wall time (the steady clock) since `start`.
[[nodiscard]] inline double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

} // namespace agglo::app
