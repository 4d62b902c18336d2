#pragma once
// The small command-line layer every agglo subcommand shares (no external CLI library): each
// command is one table of options, from which parsing, --help and the error messages come.

#include <agglo/core/error.hpp>

#include <algorithm>
#include <cstddef>
#include <initializer_list>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace agglo::cli {

/// One entry of a command's table: an option, `name` with its dashes ("--builder"), or a
/// positional argument, `name` without them ("SCENE"; "SCENE..." for any number from there on).
/// A non-empty `value_name` means the option takes a value ("--builder heap" or
/// "--builder=heap"), else it is a flag. `help` is its description (wrapped at 100 columns, a
/// '\n' starts a new line), `group` the heading it is listed under, `default_value` what
/// Arguments::get gives when the option is not given (the help says "(default ...)"),
/// `choices` what the usage line shows instead of the value name ("area|volume"), and
/// `required` an option parse refuses to do without.
struct OptionSpec {
    std::string_view name;
    std::string_view value_name;
    std::string_view help = {};
    std::string_view group = {};
    std::string_view default_value = {};
    std::string_view choices = {};
    bool required = false;

    [[nodiscard]] bool positional() const { return !name.starts_with("-"); }
};

/// What a subcommand was given. Options appear at most once; `help` is set when -h or --help
/// appeared anywhere, in which case nothing else was checked.
struct Arguments {
    std::vector<std::string> positionals;
    std::map<std::string, std::string, std::less<>> values;
    std::set<std::string, std::less<>> flags;
    std::map<std::string, std::string, std::less<>> defaults; ///< the table's default values
    bool help = false;

    [[nodiscard]] std::optional<std::string> value(std::string_view option) const;
    [[nodiscard]] bool flag(std::string_view option) const { return flags.contains(option); }
    /// The value given, else the table's default value, else "".
    [[nodiscard]] std::string get(std::string_view option) const;
};

/// A command of the `agglo` app as data: its table of positionals and options, from which
/// parse, the usage text of --help and the error messages come, and the function that runs it.
struct Command {
    std::string_view name;           ///< the word after "agglo" ("build")
    std::string description;         ///< the paragraphs between the usage line and the options
    std::string_view summary;        ///< its line in 'agglo --help'
    std::vector<OptionSpec> options; ///< positionals and options, in the order the help lists them
    std::string notes;               ///< paragraphs after the options (may be empty)
    std::string examples;            ///< example lines, "  agglo ...", the last without its newline
    int (*run)(const Arguments&);    ///< the command, given what parse checked
};

/// Parses `args`, the words after the command's name, against its table: the positionals it
/// names ("--" ends the options; a last name ending in "..." takes any number from there on)
/// and its options. Throws InputError, pointing at "agglo NAME --help", for an unknown option, a
/// missing value, a repeated option, a missing required option, a missing or an unexpected
/// positional argument.
[[nodiscard]] Arguments parse(const Command& command, std::span<const std::string> args);

/// The command's positionals as its usage line writes them: "SCENE", "[SCENE...]", "fetch|list".
[[nodiscard]] std::string positional_synopsis(const Command& command);

/// The --help text: the usage line (every option, wrapped), the description, the options by
/// group with their help, the notes and the examples.
[[nodiscard]] std::string usage(const Command& command);

/// Parses `args` and runs the command, or prints its usage for -h or --help.
int run(const Command& command, std::span<const std::string> args);

/// The option groups of a command, one after another, as one table for parse.
[[nodiscard]] std::vector<OptionSpec> options_of(std::initializer_list<std::span<const OptionSpec>> groups);

/// The help lines of `options`: a "GROUP:" heading wherever the group changes, then per entry
/// "  --name VALUE" and its help (with its default, or "(required)"), wrapped at 100 columns.
[[nodiscard]] std::string option_help(std::span<const OptionSpec> options);

/// `text` as an integer in [1, max], or an InputError naming the option and the bad value.
[[nodiscard]] int positive_int(std::string_view option, std::string_view text, int max);

/// `text` as a number in [low, high], or an InputError naming the option and the bad value.
[[nodiscard]] double number_in(std::string_view option, std::string_view text, double low, double high);

/// The comma-separated items of `text`, empty ones included ("a,,b" -> a, "", b).
[[nodiscard]] std::vector<std::string_view> split_list(std::string_view text);

/// `text` as a comma-separated list of integers in [1, max] ("1,2,4"), sorted, each once; an
/// InputError naming the option, the list and the bad item otherwise.
[[nodiscard]] std::vector<int> positive_int_list(std::string_view option, std::string_view text, int max);

/// `parse()`, its InputError prefixed with the option: "option --tree: unknown tree 'x' (...)".
template <class Parse>
[[nodiscard]] auto naming_option(std::string_view option, Parse&& parse) -> decltype(parse()) {
    try {
        return parse();
    } catch (const InputError& error) {
        throw InputError("option " + std::string(option) + ": " + error.what());
    }
}

/// The comma-separated items of `text`, each parsed by `parse(item)` and given once; an
/// InputError naming the option for an empty item or one listed twice.
template <class T, class Parse>
[[nodiscard]] std::vector<T> parse_list(std::string_view option, std::string_view text, Parse&& parse) {
    std::vector<T> values;
    for (const std::string_view item : split_list(text)) {
        if (item.empty())
            throw InputError("option " + std::string(option) + ": '" + std::string(text) + "' has an empty item");
        const T value = parse(item);
        if (std::find(values.begin(), values.end(), value) != values.end())
            throw InputError("option " + std::string(option) + ": '" + std::string(item) + "' is listed twice");
        values.push_back(value);
    }
    return values;
}

/// The most threads a command's arena may have (--threads).
inline constexpr int max_threads = 1024;

/// --threads N (1 to 1024): the threads of the arena a command runs in.
[[nodiscard]] inline int thread_count(const Arguments& arguments) {
    return positive_int("--threads", arguments.get("--threads"), max_threads);
}

} // namespace agglo::cli
