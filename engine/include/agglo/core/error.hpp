#pragma once
// Errors raised by the engine. Bad input is reported, never clamped or skipped.

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>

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

/// Thrown before an allocation larger than the machine's physical memory, in place of the
/// kernel's out-of-memory kill or a swapping machine: the message says what needed how much.
/// A std::bad_alloc, so callers that handle allocation failure handle it too.
class MemoryError : public std::bad_alloc {
public:
    explicit MemoryError(const std::string& message) : message_(message) {}
    [[nodiscard]] const char* what() const noexcept override { return message_.what(); }

private:
    std::runtime_error message_; // holds the text with a copy that cannot throw, as exceptions need
};

/// Bytes of physical memory of this machine; 0 where the system does not say.
[[nodiscard]] std::uint64_t physical_memory_bytes();

/// Throws MemoryError unless `count` values of `value_size` bytes fit in physical memory:
/// "WHAT needs 74.5 GiB; this machine has 23.4 GiB of memory. ADVICE". The product may not
/// overflow either.
void check_fits_in_memory(std::size_t count, std::size_t value_size, std::string_view what,
                          std::string_view advice = {});

/// Most elements a builder takes: node indices are 32-bit and a tree has 2N - 1 nodes.
inline constexpr std::size_t max_elements = std::size_t(1) << 31;

/// Throws InputError for an empty input or one beyond max_elements: the one size check of
/// every builder.
inline void check_element_count(std::size_t n) {
    if (n == 0) throw InputError("empty input: N = 0, at least one element is needed");
    if (n > max_elements) throw InputError("too many elements: " + std::to_string(n) + " (at most 2^31 are supported)");
}

/// "element 17: lower.y is NaN" -- the single format every policy uses for bad elements.
[[nodiscard]] inline InputError element_error(std::size_t index, const std::string& what) {
    return InputError("element " + std::to_string(index) + ": " + what);
}

/// Throws "element 17: FIELD is NaN" (or "is infinite") unless v is finite: the one non-finite
/// check of every policy. field() names the field and runs only on failure, so good input
/// builds no string.
template <class T, class Field>
void check_finite(T v, std::size_t index, Field&& field) {
    if (!std::isfinite(v))
        throw element_error(index, std::string(field()) + " is " + (std::isnan(v) ? "NaN" : "infinite"));
}

/// "element 2: upper.y = 1e+160 is out of range for the area metric (|coordinate| must be at
/// most 2^508 = 8.379879956214123e+152, so that every union's area is finite)": the one format
/// of the coordinate-range checks of box and point policies. Numbers in their shortest exact
/// text, so the message shows how far beyond the limit the value is.
[[nodiscard]] inline InputError coordinate_range_error(std::size_t index, const std::string& field, double value,
                                                       int max_exponent, const std::string& metric,
                                                       const std::string& finite_quantity) {
    const auto shortest = [](double v) {
        char text[32];
        return std::string(text, std::to_chars(text, text + sizeof text, v).ptr);
    };
    return element_error(index, field + " = " + shortest(value) + " is out of range for the " + metric +
                                    " metric (|coordinate| must be at most 2^" + std::to_string(max_exponent) + " = " +
                                    shortest(std::ldexp(1.0, max_exponent)) + ", so that every " + finite_quantity +
                                    " is finite)");
}

} // namespace agglo
