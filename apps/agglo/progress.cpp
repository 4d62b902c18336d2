#include "progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace agglo::app {

bool stderr_is_terminal() { return isatty(fileno(stderr)) != 0; }

void draw_progress(std::string_view label, std::size_t done, std::size_t total, std::string_view note) {
    constexpr std::size_t width = 40;
    const std::size_t filled = total == 0 ? width : done * width / total;
    std::string bar(filled, '#');
    bar.append(width - filled, '.');
    // \033[K clears what a longer note left on the line.
    std::fprintf(stderr, "\r%.*s [%s] %3zu%% %.*s\033[K%s", static_cast<int>(label.size()), label.data(), bar.c_str(),
                 total == 0 ? 100 : done * 100 / total, static_cast<int>(note.size()), note.data(),
                 done == total ? "\n" : "");
    std::fflush(stderr);
}

} // namespace agglo::app
