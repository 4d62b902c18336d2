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

std::string Arguments::get(std::string_view option) const {
    if (auto given = value(option)) return *given;
    const auto found = defaults.find(option);
    return found == defaults.end() ? std::string() : found->second;
}

namespace {

/// "agglo build": how the errors name a command.
std::string full_name(const Command& command) { return "agglo " + std::string(command.name); }

/// Checks the positionals against the names the table gives them.
void check_positionals(const Command& command, const std::vector<std::string>& positionals) {
    std::vector<std::string_view> names;
    for (const OptionSpec& spec : command.options)
        if (spec.positional()) names.push_back(spec.name);
    const bool variadic = !names.empty() && names.back().ends_with("...");
    const std::size_t required = names.size() - (variadic ? 1 : 0);
    if (positionals.size() < required)
        throw usage_error(full_name(command), "missing argument " + std::string(names[positionals.size()]));
    if (!variadic && positionals.size() > names.size())
        throw usage_error(full_name(command), "unexpected argument '" + positionals[names.size()] + "'");
}

/// One option word (and its value, the next word unless given after '='), into `result`;
/// returns the last word it used.
template <class Word>
Word take_option(const Command& command, Word word, Word end_of_options, Word end, Arguments& result) {
    const std::string where = full_name(command);
    const std::size_t equals = word->find('=');
    const std::string name = word->substr(0, equals);
    const auto spec = std::find_if(command.options.begin(), command.options.end(), [&](const OptionSpec& option) {
        return !option.positional() && option.name == name;
    });
    if (spec == command.options.end()) throw usage_error(where, "unknown option '" + name + "'");
    if (result.values.contains(name) || result.flags.contains(name))
        throw usage_error(where, "option '" + name + "' given twice");
    if (spec->value_name.empty()) {
        if (equals != std::string::npos) throw usage_error(where, "option '" + name + "' takes no value");
        result.flags.insert(name);
        return word;
    }
    const std::string value_name(spec->value_name);
    if (equals != std::string::npos) {
        result.values[name] = word->substr(equals + 1);
    } else if (word + 1 == end || word + 1 == end_of_options || (word + 1)->starts_with("--")) {
        throw usage_error(where, "option '" + name + "' needs a value (" + value_name + ")");
    } else {
        result.values[name] = *++word;
    }
    if (result.values[name].empty())
        throw usage_error(where, "option '" + name + "' needs a non-empty value (" + value_name + ")");
    return word;
}

/// "[--builder a|b]", "[--radius R]", "[--json]", or "--out FILE" for a required option.
std::string synopsis_of(const OptionSpec& spec) {
    std::string text(spec.name);
    if (!spec.value_name.empty()) text.append(" ").append(spec.choices.empty() ? spec.value_name : spec.choices);
    return spec.required ? text : "[" + text + "]";
}

} // namespace

Arguments parse(const Command& command, std::span<const std::string> args) {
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
        if (!word->starts_with("-") || *word == "-") result.positionals.push_back(*word);
        else word = take_option(command, word, end_of_options, args.end(), result);
    }
    check_positionals(command, result.positionals);
    for (const OptionSpec& spec : command.options) {
        if (spec.required && !result.values.contains(spec.name))
            throw usage_error(full_name(command), "missing required option " + std::string(spec.name));
        if (!spec.default_value.empty()) result.defaults.emplace(spec.name, spec.default_value);
    }
    return result;
}

std::string positional_synopsis(const Command& command) {
    std::string text;
    for (const OptionSpec& spec : command.options) {
        if (!spec.positional()) continue;
        if (!text.empty()) text += ' ';
        if (!spec.choices.empty()) text.append(spec.choices);
        else if (spec.name.ends_with("...")) text.append("[").append(spec.name).append("]");
        else text.append(spec.name);
    }
    return text;
}

std::string usage(const Command& command) {
    constexpr std::size_t width = 100;
    std::string line = "Usage: " + full_name(command) + " " + positional_synopsis(command);
    const std::string indent(full_name(command).size() + 8, ' ');
    std::string text;
    for (const OptionSpec& spec : command.options) {
        if (spec.positional()) continue;
        const std::string item = synopsis_of(spec);
        if (line.size() + 1 + item.size() > width) {
            text.append(line).append(1, '\n');
            line = indent + item;
        } else {
            line.append(1, ' ').append(item);
        }
    }
    text.append(line).append("\n\n").append(command.description).append("\n");
    text.append(option_help(command.options));
    text.append("  -h, --help       print this help\n");
    if (!command.notes.empty()) text.append("\n").append(command.notes);
    if (!command.examples.empty()) text.append("\nExamples:\n").append(command.examples).append("\n");
    return text;
}

int run(const Command& command, std::span<const std::string> args) {
    const Arguments arguments = parse(command, args);
    if (arguments.help) {
        std::fputs(usage(command).c_str(), stdout);
        return 0;
    }
    return command.run(arguments);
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

namespace {

/// `help` wrapped into `text` after `line` (the option's own start), at the help column; a '\n'
/// in `help` starts a new line.
void wrap_help(std::string& text, std::string line, std::string_view help) {
    constexpr std::size_t help_column = 19, width = 100;
    std::size_t begin = 0;
    while (begin < help.size()) {
        std::size_t end = help.find_first_of(" \n", begin);
        if (end == std::string_view::npos) end = help.size();
        const std::string_view word = help.substr(begin, end - begin);
        if (line.size() > help_column && line.size() + word.size() >= width) {
            text.append(line).append(1, '\n');
            line.assign(help_column, ' ');
        } else if (line.size() > help_column && line.back() != ' ') {
            line += ' ';
        }
        line.append(word);
        if (end < help.size() && help[end] == '\n') {
            text.append(line).append(1, '\n');
            line.assign(help_column, ' ');
        }
        begin = end + 1;
    }
    text.append(line).append(1, '\n');
}

} // namespace

std::string option_help(std::span<const OptionSpec> options) {
    constexpr std::size_t help_column = 19;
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
        std::string help(option.help);
        if (!option.default_value.empty()) help.append(" (default ").append(option.default_value).append(")");
        if (option.required) help.append(" (required)");
        wrap_help(text, std::move(line), help);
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
