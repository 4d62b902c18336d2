#pragma once
// The one progress bar of the agglo commands, on stderr.

#include <cstddef>
#include <string_view>

namespace agglo::app {

/// True when stderr is a terminal: the commands draw their bar only then (or when asked), so
/// piped and redirected output never holds one.
[[nodiscard]] bool stderr_is_terminal();

/// A one-line bar redrawn in place on stderr: "LABEL [#######.............]  35% NOTE"; the
/// line ends when done == total.
void draw_progress(std::string_view label, std::size_t done, std::size_t total, std::string_view note = {});

} // namespace agglo::app
