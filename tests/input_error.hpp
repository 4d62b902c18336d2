#pragma once
// Checking the messages of InputErrors: what every bad-input test compares.

#include <agglo/core/error.hpp>

#include <doctest/doctest.h>

#include <initializer_list>
#include <string>

namespace agglo::test {

/// The message of the InputError `f` throws (fails the test when it throws none).
template <class F>
std::string input_error(F&& f) {
    try {
        (void)f();
    } catch (const InputError& error) {
        return error.what();
    }
    FAIL("no InputError");
    return {};
}

/// True when `part` occurs in `text`.
inline bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// One bad input and the message it must give.
struct ExpectedError {
    std::string input;
    std::string message;
};

/// `error_of(input)` is the expected message for every case of `cases`.
template <class F>
void check_errors(std::initializer_list<ExpectedError> cases, F&& error_of) {
    for (const ExpectedError& expected : cases) {
        CAPTURE(expected.input);
        CHECK(error_of(expected.input) == expected.message);
    }
}

} // namespace agglo::test
