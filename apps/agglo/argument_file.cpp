#include "argument_file.hpp"

#include <agglo/core/error.hpp>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace agglo::app {

std::vector<float> parse_number_list(std::string_view text, const std::string& what) {
    std::vector<float> values;
    for (std::size_t start = 0;;) {
        const std::size_t comma = text.find(',', start);
        const std::string_view part = text.substr(start, comma == std::string_view::npos ? comma : comma - start);
        float value = 0;
        const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), value);
        if (part.empty() || error != std::errc{} || end != part.data() + part.size() || !std::isfinite(value))
            throw InputError(what + "'" + std::string(part) + "' is not a finite number");
        values.push_back(value);
        if (comma == std::string_view::npos) return values;
        start = comma + 1;
    }
}

std::vector<ArgumentLine> argument_file_lines(const std::string& path, std::size_t max_bytes) {
    std::FILE* file = std::fopen(path.c_str(), "rb");
    if (!file) throw InputError(path + ": cannot open: " + std::strerror(errno));
    std::string content;
    std::array<char, 4096> chunk{};
    for (std::size_t got; (got = std::fread(chunk.data(), 1, chunk.size(), file)) > 0 && content.size() <= max_bytes;)
        content.append(chunk.data(), got);
    std::fclose(file);
    if (content.size() > max_bytes)
        throw InputError(path + ": more than " + std::to_string(max_bytes) + " bytes, too long for an option file");
    std::vector<ArgumentLine> lines;
    std::size_t line_number = 0;
    for (std::size_t begin = 0; begin < content.size();) {
        const std::size_t end = std::min(content.find('\n', begin), content.size());
        std::string line = content.substr(begin, end - begin);
        begin = end + 1;
        ++line_number;
        line = line.substr(0, line.find('#'));
        std::erase_if(line, [](char c) { return c == ' ' || c == '\t' || c == '\r'; });
        if (!line.empty()) lines.push_back({line_number, std::move(line)});
    }
    return lines;
}

} // namespace agglo::app
