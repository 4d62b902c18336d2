#include <agglo/io/csv_points.hpp>

#include <agglo/core/error.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>
#include <system_error>
#include <vector>

namespace agglo {

namespace {

/// What is wrong with a field, if anything. A `not_a_number` field on line 1 makes it a header;
/// elsewhere every kind is an error.
enum class FieldProblem { none, empty, not_a_number, out_of_range, not_finite };

/// The fields of one line, parsed; at most one value per byte of a line, so a hostile line
/// allocates no more than max_line_bytes doubles.
struct ParsedRow {
    std::vector<double> values;
    std::size_t columns = 0;
    std::size_t bad_column = 0; ///< 1-based column of the first bad field, 0 when all are good
    FieldProblem problem = FieldProblem::none;
    std::string message;         ///< what is wrong with that field
    bool has_non_number = false; ///< some field is text: on line 1, the row is a header
};

std::string_view trim(std::string_view text) {
    const std::size_t first = text.find_first_not_of(" \t");
    if (first == std::string_view::npos) return {};
    return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

/// Parses one trimmed field as a finite double into `value`. A leading '+' is accepted
/// (from_chars alone refuses it); hexadecimal and locale-specific forms are not.
FieldProblem parse_field(std::string_view field, double& value) {
    if (field.empty()) return FieldProblem::empty;
    std::string_view digits = field;
    if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-') digits.remove_prefix(1);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (end != digits.data() + digits.size() || ec == std::errc::invalid_argument) return FieldProblem::not_a_number;
    if (ec == std::errc::result_out_of_range) return FieldProblem::out_of_range;
    if (!std::isfinite(value)) return FieldProblem::not_finite;
    return FieldProblem::none;
}

/// The field as a message quotes it: at most 40 characters, control and non-ASCII bytes as
/// \xNN, so a message stays one short printable line whatever the file holds.
std::string quote(std::string_view field) {
    constexpr std::size_t shown = 40;
    std::string quoted(1, '\''); // appended, not "'" + string: GCC 12 -Wrestrict false positive
    for (std::size_t i = 0; i < field.size() && i < shown; ++i) {
        const auto byte = static_cast<unsigned char>(field[i]);
        if (byte >= 0x20 && byte < 0x7f) {
            quoted.push_back(field[i]);
        } else {
            constexpr const char* hex = "0123456789abcdef";
            quoted += "\\x";
            quoted.push_back(hex[byte >> 4]);
            quoted.push_back(hex[byte & 15]);
        }
    }
    if (field.size() > shown) quoted += "...";
    quoted.push_back('\'');
    return quoted;
}

/// The message for a bad field, quoting it.
std::string describe(FieldProblem problem, std::string_view field, double value) {
    const std::string quoted = quote(field);
    switch (problem) {
    case FieldProblem::empty: return "empty field, expected a number";
    case FieldProblem::not_a_number: return quoted + " is not a number";
    case FieldProblem::out_of_range: return quoted + " is out of the range of a double";
    case FieldProblem::not_finite:
        return quoted + (std::isnan(value) ? " is NaN" : " is infinite") + ", coordinates must be finite";
    case FieldProblem::none: break;
    }
    return {};
}

/// Where a message points: "NAME:LINE:COLUMN: ", "NAME:LINE: " or "NAME: ".
std::string location(const std::string& name, std::size_t line = 0, std::size_t column = 0) {
    std::string where = name;
    if (line != 0) where += ":" + std::to_string(line);
    if (column != 0) where += ":" + std::to_string(column);
    return where + ": ";
}

/// Splits `line` at commas and parses each field into `row` (its buffer reused from line to
/// line); the first bad field is recorded, not thrown, so that line 1 can still turn out to be
/// a header.
void parse_row(std::string_view line, ParsedRow& row) {
    row.values.clear();
    row.columns = 0;
    row.bad_column = 0;
    row.problem = FieldProblem::none;
    row.has_non_number = false;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = line.find(',', start);
        const std::string_view field =
            trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start));
        double value = 0;
        const FieldProblem problem = parse_field(field, value);
        row.values.push_back(value);
        ++row.columns;
        row.has_non_number |= problem == FieldProblem::not_a_number;
        if (problem != FieldProblem::none && row.bad_column == 0) {
            row.bad_column = row.columns;
            row.problem = problem;
            row.message = describe(problem, field, value);
        }
        if (comma == std::string_view::npos) break;
        start = comma + 1;
    }
}

/// What read_line found.
enum class LineRead { line, end, too_long };

/// Reads one line into `buffer` (capacity max_line_bytes + 1, never more) and points `text` at
/// it, without the '\n'. A line that does not fit is reported, not read: nothing unbounded is
/// ever allocated for one line. Embedded NUL bytes stay in the line (and fail as a number).
LineRead read_line(std::istream& input, std::string& buffer, std::string_view& text) {
    input.getline(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto count = static_cast<std::size_t>(input.gcount());
    if (input.fail()) {
        if (input.bad()) return LineRead::end; // read errors are reported by the caller
        if (count == 0 && input.eof()) return LineRead::end;
        if (!input.eof()) return LineRead::too_long; // buffer full, no '\n' yet
        input.clear(input.rdstate() & ~std::ios::failbit);
    }
    // With a '\n' extracted, gcount counts it; at the end of the file there is none.
    text = std::string_view(buffer.data(), input.eof() ? count : count - 1);
    return LineRead::line;
}

} // namespace

PointTable read_csv_points(std::istream& input, const std::string& name, const CsvLimits& limits) {
    PointTable table;
    std::string buffer(limits.max_line_bytes + 1, '\0');
    std::size_t line_number = 0;
    std::size_t first_blank_line = 0; // 0: no blank line seen since the last row
    bool header_seen = false;
    std::string_view text;
    ParsedRow row;
    for (;;) {
        const LineRead read = read_line(input, buffer, text);
        if (read == LineRead::end) break;
        ++line_number;
        if (read == LineRead::too_long)
            throw InputError(location(name, line_number) + "line longer than " + std::to_string(limits.max_line_bytes) +
                             " bytes (at most " + std::to_string(limits.max_line_bytes) + " are supported)");
        if (line_number == 1 && text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3); // UTF-8 BOM
        if (text.ends_with('\r')) text.remove_suffix(1);
        if (trim(text).empty()) {
            if (first_blank_line == 0) first_blank_line = line_number;
            continue;
        }
        if (first_blank_line != 0)
            throw InputError(location(name, first_blank_line) +
                             "blank line inside the data (blank lines may only end the file)");
        parse_row(text, row);
        if (line_number == 1 && row.has_non_number) {
            header_seen = true; // line 1 with a field that is not a number: column names
            table.dimension = row.columns;
            continue;
        }
        if (table.dimension == 0) table.dimension = row.columns;
        if (row.columns != table.dimension)
            throw InputError(location(name, line_number) + "expected " + std::to_string(table.dimension) + " columns" +
                             (header_seen ? " (as in the header)" : "") + ", found " + std::to_string(row.columns));
        if (row.bad_column != 0) throw InputError(location(name, line_number, row.bad_column) + row.message);
        if (table.values.size() + row.columns > limits.max_values)
            throw InputError(location(name, line_number) + "more than " + std::to_string(limits.max_values) +
                             " coordinates in all (at most " + std::to_string(limits.max_values) + " are supported)");
        table.values.insert(table.values.end(), row.values.begin(), row.values.begin() + std::ptrdiff_t(row.columns));
    }
    if (input.bad()) throw InputError(location(name, line_number + 1) + "read error");
    if (line_number == 0) throw InputError(location(name) + "empty file, expected one point per line");
    if (table.values.empty())
        throw InputError(location(name) + "no data rows" + (header_seen ? " after the header" : ""));
    return table;
}

PointTable read_csv_points(const std::filesystem::path& path, const CsvLimits& limits) {
    const std::string name = path.string();
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw InputError(location(name) + "cannot read: is a directory");
    std::ifstream file(path, std::ios::binary);
    if (!file) {
        const int error = errno;
        throw InputError(location(name) +
                         "cannot open: " + (error != 0 ? std::generic_category().message(error) : "unknown reason"));
    }
    return read_csv_points(file, name, limits);
}

} // namespace agglo
