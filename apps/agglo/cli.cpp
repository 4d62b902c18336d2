#include "cli.hpp"

#include <agglo/core/error.hpp>

#include <algorithm>
#include <charconv>
#include <cstdio>

namespace agglo::cli {

namespace {

/// "WHAT (see 'agglo build --help')": the problem, then where the valid usage is described.
InputError usage_error(std::string_view command, const std::string& what) {
    return InputError(what + " (see '" + std::string(command) + " --help')");
}

bool is_help(std::string_view word) { return word == "-h" || word == "--help"; }

} // namespace

std::optional<std::string> Arguments::value(std::string_view option) const {
    const auto found = values.find(option);
    if (found == values.end()) return std::nullopt;
    return found->second;
}

Arguments parse(std::string_view command, std::span<const std::string> args, std::span<const OptionSpec> options,
                std::span<const std::string_view> positional_names) {
    Arguments result;
    const auto end_of_options = std::find(args.begin(), args.end(), "--");
    if (std::any_of(args.begin(), end_of_options, [](const std::string& word) { return is_help(word); })) {
        result.help = true;
        return result;
    }
    for (auto word = args.begin(); word != args.end(); ++word) {
        if (word == end_of_options) {
            result.positionals.insert(result.positionals.end(), word + 1, args.end());
            break;
        }
        if (!word->starts_with("-") || *word == "-") {
            result.positionals.push_back(*word);
            continue;
        }
        const std::size_t equals = word->find('=');
        const std::string name = word->substr(0, equals);
        const auto spec =
            std::find_if(options.begin(), options.end(), [&](const OptionSpec& option) { return option.name == name; });
        if (spec == options.end()) throw usage_error(command, "unknown option '" + name + "'");
        if (result.values.contains(name) || result.flags.contains(name))
            throw usage_error(command, "option '" + name + "' given twice");
        if (spec->value_name.empty()) {
            if (equals != std::string::npos) throw usage_error(command, "option '" + name + "' takes no value");
            result.flags.insert(name);
            continue;
        }
        if (equals != std::string::npos) {
            result.values[name] = word->substr(equals + 1);
        } else if (word + 1 == args.end() || word + 1 == end_of_options || (word + 1)->starts_with("--")) {
            throw usage_error(command, "option '" + name + "' needs a value (" + std::string(spec->value_name) + ")");
        } else {
            result.values[name] = *++word;
        }
        if (result.values[name].empty())
            throw usage_error(command,
                              "option '" + name + "' needs a non-empty value (" + std::string(spec->value_name) + ")");
    }
    const bool variadic = !positional_names.empty() && positional_names.back().ends_with("...");
    const std::size_t required = positional_names.size() - (variadic ? 1 : 0);
    if (result.positionals.size() < required)
        throw usage_error(command, "missing argument " + std::string(positional_names[result.positionals.size()]));
    if (!variadic && result.positionals.size() > positional_names.size())
        throw usage_error(command, "unexpected argument '" + result.positionals[positional_names.size()] + "'");
    return result;
}

std::string required_value(std::string_view command, const Arguments& arguments, std::string_view option) {
    if (auto value = arguments.value(option)) return *value;
    throw usage_error(command, "missing required option " + std::string(option));
}

namespace {

/// `text` as an integer in [1, max], or nothing.
std::optional<int> parse_positive(std::string_view text, int max) {
    int value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || error != std::errc{} || end != text.data() + text.size() || value < 1 || value > max)
        return std::nullopt;
    return value;
}

} // namespace

int positive_int(std::string_view option, std::string_view text, int max) {
    if (const auto value = parse_positive(text, max)) return *value;
    throw InputError("option " + std::string(option) + ": '" + std::string(text) + "' is not an integer from 1 to " +
                     std::to_string(max));
}

double number_in(std::string_view option, std::string_view text, double low, double high) {
    double value = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || error != std::errc{} || end != text.data() + text.size() || !(value >= low && value <= high)) {
        char range[64];
        std::snprintf(range, sizeof range, "%g to %g", low, high);
        throw InputError("option " + std::string(option) + ": '" + std::string(text) + "' is not a number from " +
                         range);
    }
    return value;
}

std::vector<OptionSpec> options_of(std::initializer_list<std::span<const OptionSpec>> groups) {
    std::vector<OptionSpec> options;
    for (const std::span<const OptionSpec> group : groups) options.insert(options.end(), group.begin(), group.end());
    return options;
}

std::string option_help(std::span<const OptionSpec> options) {
    constexpr std::size_t help_column = 19, width = 100;
    std::string text;
    std::string_view group;
    for (const OptionSpec& option : options) {
        if (option.group != group) {
            group = option.group;
            if (!text.empty()) text += '\n';
            text.append(group).append(":\n");
        }
        std::string line(2, ' ');
        line.append(option.name);
        if (!option.value_name.empty()) line.append(1, ' ').append(option.value_name);
        line.append(line.size() + 2 <= help_column ? help_column - line.size() : 2, ' ');
        std::size_t begin = 0;
        const std::string_view help = option.help;
        while (begin < help.size()) {
            std::size_t end = help.find(' ', begin);
            if (end == std::string_view::npos) end = help.size();
            const std::string_view word = help.substr(begin, end - begin);
            if (line.size() > help_column && line.size() + word.size() >= width) {
                text.append(line).append(1, '\n');
                line.assign(help_column, ' ');
            } else if (line.size() > help_column && line.back() != ' ') {
                line += ' ';
            }
            line += word;
            begin = end + 1;
        }
        text.append(line).append(1, '\n');
    }
    return text;
}

std::vector<std::string_view> split_list(std::string_view text) {
    std::vector<std::string_view> items;
    for (std::size_t begin = 0;;) {
        const std::size_t comma = std::min(text.find(',', begin), text.size());
        items.push_back(text.substr(begin, comma - begin));
        if (comma == text.size()) return items;
        begin = comma + 1;
    }
}

std::vector<int> positive_int_list(std::string_view option, std::string_view text, int max) {
    std::vector<int> values;
    for (const std::string_view item : split_list(text)) {
        const auto value = parse_positive(item, max);
        if (!value)
            throw InputError("option " + std::string(option) + ": '" + std::string(text) + "': '" + std::string(item) +
                             "' is not an integer from 1 to " + std::to_string(max));
        values.push_back(*value);
    }
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    return values;
}

} // namespace agglo::cli
