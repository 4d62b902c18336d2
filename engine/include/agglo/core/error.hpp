#pragma once
// Errors raised by the engine. Bad input is reported, never clamped or skipped.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace agglo {

/// Thrown when caller-supplied input cannot be clustered (empty set, NaN, Inf, inverted box,
/// wrong dimension). The message names the element index and the offending field.
class InputError : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

/// Thrown when an internal invariant fails (for example a nearest-neighbour chain longer than
/// the number of active clusters). Seeing one is a bug in agglo, not in the caller's data.
class InternalError : public std::logic_error {
public:
    using std::logic_error::logic_error;
};

/// "element 17: lower.y is NaN" -- the single format every policy uses for bad elements.
[[nodiscard]] inline InputError element_error(std::size_t index, const std::string& what) {
    return InputError("element " + std::to_string(index) + ": " + what);
}

} // namespace agglo
