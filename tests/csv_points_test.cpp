// The CSV point reader: rows, headers and line ends it accepts, and every error naming file,
// line and column (malformed files at large: stability_csv_test.cpp).

#include "input_error.hpp"

#include <agglo/core/error.hpp>
#include <agglo/io/csv_points.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace {

agglo::PointTable read_text(const std::string& text) {
    std::istringstream input(text);
    return agglo::read_csv_points(input, "points.csv");
}

/// The message read_text throws for `text`.
std::string csv_error(const std::string& text) {
    return agglo::test::input_error([&] { return read_text(text); });
}

} // namespace

TEST_CASE("csv points: plain rows, header, spaces, CRLF, trailing blank lines") {
    const agglo::PointTable plain = read_text("1,2,3\n4,5,6\n");
    CHECK(plain.dimension == 3);
    CHECK(plain.rows() == 2);
    CHECK(plain.values == std::vector<double>{1, 2, 3, 4, 5, 6});

    const agglo::PointTable with_header = read_text("x, y\r\n 0.5 ,-2e3\r\n+7,\t8 \r\n\r\n\n");
    CHECK(with_header.dimension == 2);
    CHECK(with_header.values == std::vector<double>{0.5, -2000, 7, 8});

    const agglo::PointTable no_final_newline = read_text("1.25");
    CHECK(no_final_newline.dimension == 1);
    CHECK(no_final_newline.values == std::vector<double>{1.25});

    // Shortest round-trip text reads back exactly (from_chars, no locale).
    CHECK(read_text("0.1,2.2250738585072014e-308\n").values == std::vector<double>{0.1, 2.2250738585072014e-308});
}

TEST_CASE("csv points: every error names file, line and column") {
    agglo::test::check_errors(
        {
            {"1,2,3\n4,5,6\n7,abc,9\n", "points.csv:3:2: 'abc' is not a number"},
            {"x,y,z\n1,2,3\n1,2\n", "points.csv:3: expected 3 columns (as in the header), found 2"},
            {"1,2\n1,2,3\n", "points.csv:2: expected 2 columns, found 3"},
            {"1,2\n3,nan\n", "points.csv:2:2: 'nan' is NaN, coordinates must be finite"},
            {"1,2\n-inf,2\n", "points.csv:2:1: '-inf' is infinite, coordinates must be finite"},
            {"nan,1\n", "points.csv:1:1: 'nan' is NaN, coordinates must be finite"},
            {"1,2\n1e999,2\n", "points.csv:2:1: '1e999' is out of the range of a double"},
            {"1,,2\n", "points.csv:1:2: empty field, expected a number"},
            {"1,2\n3,4,\n", "points.csv:2: expected 2 columns, found 3"},
            {"1,2\n1 2,3\n", "points.csv:2:1: '1 2' is not a number"},
            {"", "points.csv: empty file, expected one point per line"},
            {"\n\n", "points.csv: no data rows"},
            {"x,y\n", "points.csv: no data rows after the header"},
            {"1,2\n\n3,4\n", "points.csv:2: blank line inside the data (blank lines may only end the file)"},
            // Only line 1 can be a header: text later is an error, the header check does not move.
            {"1,2\nx,y\n", "points.csv:2:1: 'x' is not a number"},
        },
        csv_error);
    // Hexadecimal is not a decimal number: this line 1 is text, hence a header.
    CHECK(read_text("0x10,1\n2,3\n").values == std::vector<double>{2, 3});

    // Any number of columns: a line's length is the only bound.
    std::string wide;
    for (int i = 0; i < 1000; ++i) wide += (i ? ",1" : "0");
    const agglo::PointTable table = read_text(wide + "\n" + wide + "\n");
    CHECK(table.dimension == 1000);
    CHECK(table.rows() == 2);
    CHECK(table.values[0] == 0);
    CHECK(table.values[1000] == 0);
    CHECK(table.values[1999] == 1);
    CHECK(csv_error(wide + "\n" + wide.substr(2) + "\n") == "points.csv:2: expected 1000 columns, found 999");
}

TEST_CASE("csv points: a file that cannot be opened is named") {
    using agglo::test::input_error;
    CHECK(input_error([] { return agglo::read_csv_points(std::filesystem::path("/nonexistent/agglo/points.csv")); }) ==
          "/nonexistent/agglo/points.csv: cannot open: No such file or directory");
    CHECK(input_error([] { return agglo::read_csv_points(std::filesystem::path("/")); }) ==
          "/: cannot read: is a directory");
}
