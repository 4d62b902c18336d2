// Malformed CSV point files: every problem is an InputError "NAME:LINE[:COLUMN]: ..."
// on one printable line, and no input -- endless lines, endless files, binary junk -- makes the
// reader allocate more than its limits (agglo::CsvLimits).

#include "input_error.hpp"

#include <agglo/core/error.hpp>
#include <agglo/io/csv_points.hpp>

#include <doctest/doctest.h>

#include <sstream>
#include <streambuf>
#include <string>

using namespace agglo;

namespace {

std::string error_of(const std::string& text, const CsvLimits& limits = {}) {
    std::istringstream in(text);
    try {
        const PointTable t = read_csv_points(in, "points.csv", limits);
        return "accepted " + std::to_string(t.rows()) + "x" + std::to_string(t.dimension);
    } catch (const InputError& e) {
        return e.what();
    }
}

/// An endless stream repeating `pattern`, counting the bytes handed out: a file of any size
/// without holding it.
class EndlessBuffer : public std::streambuf {
public:
    explicit EndlessBuffer(std::string pattern) : pattern_(std::move(pattern)) {}
    std::size_t served = 0;

protected:
    int_type underflow() override {
        chunk_.clear();
        while (chunk_.size() < 4096) chunk_ += pattern_;
        served += chunk_.size();
        setg(chunk_.data(), chunk_.data(), chunk_.data() + chunk_.size());
        return traits_type::to_int_type(chunk_[0]);
    }

private:
    std::string pattern_;
    std::string chunk_;
};

} // namespace

TEST_CASE("stability csv: truncated rows, wrong column counts, NaN and text name line and column") {
    agglo::test::check_errors(
        {
            {"1,2\n3,", "points.csv:2:2: empty field, expected a number"},
            {"1,2\n3\n", "points.csv:2: expected 2 columns, found 1"},
            {"x,y\n1,2\n3,4,5\n", "points.csv:3: expected 2 columns (as in the header), found 3"},
            {"1,2\n3,nan\n", "points.csv:2:2: 'nan' is NaN, coordinates must be finite"},
            {"1,2\n-inf,3\n", "points.csv:2:1: '-inf' is infinite, coordinates must be finite"},
            {"1,2\n3,4x\n", "points.csv:2:2: '4x' is not a number"},
            {"1,2\n3,1e999\n", "points.csv:2:2: '1e999' is out of the range of a double"},
            {"1,2\n3,0x1p3\n", "points.csv:2:2: '0x1p3' is not a number"},
            {"1,2\n\n3,4\n", "points.csv:2: blank line inside the data (blank lines may only end the file)"},
            {"", "points.csv: empty file, expected one point per line"},
            {"x,y\n", "points.csv: no data rows after the header"},
        },
        [](const std::string& text) { return error_of(text); });
    // Denormal and extreme but finite values are data, not errors.
    CHECK(error_of("4.9e-324,1.7976931348623157e308\n-2.2e-308,0\n") == "accepted 2x2");
}

TEST_CASE("stability csv: quoted fields are cut to 40 characters and control bytes escaped") {
    CHECK(error_of(std::string("1,2\n3,4\0\n", 9)) == "points.csv:2:2: '4\\x00' is not a number");
    CHECK(error_of("1,2\n3,\x01\xff\n") == "points.csv:2:2: '\\x01\\xff' is not a number");
    const std::string junk(5000, 'z');
    const std::string message = error_of("1,2\n3," + junk + "\n");
    CHECK(message == "points.csv:2:2: '" + std::string(40, 'z') + "...' is not a number");
    CHECK(message.find('\n') == std::string::npos);
}

TEST_CASE("stability csv: a line longer than the limit is an error, never read whole") {
    CsvLimits limits;
    limits.max_line_bytes = 16;
    CHECK(error_of("1,2\n1234567890,12345\n", limits) == "accepted 2x2"); // exactly 16 bytes + '\n'
    CHECK(error_of("1,2\n1234567890,123456\n", limits) ==
          "points.csv:2: line longer than 16 bytes (at most 16 are supported)");
    CHECK(error_of("1234567890,123456", limits) ==
          "points.csv:1: line longer than 16 bytes (at most 16 are supported)");
    // An endless line with the default 64 KiB limit: stops after about 64 KiB.
    EndlessBuffer endless("1");
    std::istream in(&endless);
    CHECK_THROWS_WITH_AS((void)read_csv_points(in, "endless.csv"),
                         "endless.csv:1: line longer than 65536 bytes (at most 65536 are supported)", InputError);
    CHECK(endless.served < (std::size_t(1) << 16) + 8192);
}

TEST_CASE("stability csv: an enormous file stops at the coordinate limit") {
    CsvLimits limits;
    limits.max_values = 1000;
    EndlessBuffer endless("1.5,2\n");
    std::istream in(&endless);
    CHECK_THROWS_WITH_AS((void)read_csv_points(in, "huge.csv", limits),
                         "huge.csv:501: more than 1000 coordinates in all (at most 1000 are supported)", InputError);
    CHECK(endless.served < 16384);
    std::string rows;
    for (int i = 0; i < 500; ++i) rows += "1,2\n";
    CHECK(error_of(rows, limits) == "accepted 500x2");
    CHECK(error_of(rows + "3,4\n", limits) ==
          "points.csv:501: more than 1000 coordinates in all (at most 1000 are supported)");
}

TEST_CASE("stability csv: binary junk is an InputError, not a crash") {
    std::string junk;
    for (int i = 0; i < 4096; ++i) junk.push_back(static_cast<char>((i * 7919) & 0xff));
    const std::string message = error_of(junk);
    CHECK(message.starts_with("points.csv:"));
    CHECK(message.find('\n') == std::string::npos);
}
