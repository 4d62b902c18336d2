#pragma once
// Reading point sets from CSV files: the input of `agglo cluster`.

#include <agglo/core/point_table.hpp>

#include <cstddef>
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

namespace agglo {

/// Limits of the reader, so that a hostile or corrupt file fails with a message instead of an
/// absurd allocation: a line is read into a buffer of at most `max_line_bytes` (it is never
/// held whole), and the table grows to at most `max_values` coordinates (8 bytes each).
struct CsvLimits {
    std::size_t max_line_bytes = std::size_t(1) << 16; ///< 64 KiB per line
    std::size_t max_values = std::size_t(1) << 28;     ///< 2 GiB of coordinates in all
};

/// Reads one point per line: comma-separated decimal numbers (spaces and tabs around fields
/// and CRLF line ends are accepted, parsed with std::from_chars, so no locale applies). Line 1
/// is a header, and skipped, when one of its fields is not a number; a header fixes the column
/// count. Blank lines may only end the file. Every row must have the same number of columns,
/// any number (a line's length bounds it). Throws InputError as "NAME:LINE:COLUMN: problem" (or "NAME:LINE:"
/// for whole-row problems, "NAME:" for the file): a field that is not a number, NaN or
/// infinity, a value out of double range, an empty field, a wrong column count, a blank line
/// inside the data, no data rows, a read error, a line longer than limits.max_line_bytes, more
/// than limits.max_values coordinates. Quoted fields in messages are cut to 40 characters and
/// control bytes are escaped (\xNN), so a message is always one printable line. Memory grows
/// only with what was read, within the limits.
[[nodiscard]] PointTable read_csv_points(std::istream& input, const std::string& display_name,
                                         const CsvLimits& limits = {});

/// Opens `path` and reads it as above, naming the file by `path` in every message; a file that
/// cannot be opened or is a directory is an InputError naming it.
[[nodiscard]] PointTable read_csv_points(const std::filesystem::path& path, const CsvLimits& limits = {});

} // namespace agglo
