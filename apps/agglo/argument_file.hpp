#pragma once
// What option values made of numbers share: a comma-separated list of finite numbers, and the
// @FILE form that holds such values one per line.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace agglo::app {

/// "1,2.5,-3" as its numbers. Throws InputError "`what`'PART' is not a finite number" for an
/// empty, malformed or non-finite part.
[[nodiscard]] std::vector<float> parse_number_list(std::string_view text, const std::string& what);

/// A line of an option file with what it holds, for error messages that name it.
struct ArgumentLine {
    std::size_t number = 0; ///< 1-based line number in the file
    std::string text;       ///< the line without its '#' comment and without blanks
};

/// The lines of `path` that hold something once '#' comments and blanks (spaces, tabs, CR) are
/// removed. Throws InputError naming the file when it cannot be opened or exceeds `max_bytes`.
[[nodiscard]] std::vector<ArgumentLine> argument_file_lines(const std::string& path, std::size_t max_bytes = 1 << 16);

} // namespace agglo::app
